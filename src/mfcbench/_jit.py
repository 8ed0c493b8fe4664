"""One place that decides how kernels are compiled.

Every kernel is a numba ``njit`` function over plain float64 arrays, cached on disk
(``cache=True``). Set ``NUMBA_DISABLE_JIT=1`` to run the very same code as pure Python, for
debugging with pdb or print (tests compare both paths to 1e-12).

Every kernel compiles with the options in ``OPTIONS``: numba's own nopython pipeline with
one pass swapped, the IR-level inliner (``pipeline_class``, :mod:`mfcbench._pipeline`: the
same inlined IR for a fraction of the compile time), and no C callback wrapper
(``no_cfunc_wrapper``: numba compiles one for every function by default, for passing it as a
first-class function value, which no kernel does; the plug-ins' cfuncs are compiled by
:mod:`mfcbench.control.registry` with its own options). The decorators below compile a
function for its compiled callers without numba's CPython wrapper either (:func:`_twins`),
and for calls from Python, with it, only when Python calls it.
"""

from __future__ import annotations

import hashlib
import os
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import numba
from numba.core import types
from numba.core.compiler import CompilerBase


def _pipeline() -> type[CompilerBase]:
    """:class:`mfcbench._pipeline.Compiler`, or numba's own pipeline with a numba that lacks
    the inliner helpers it builds on (numba 0.68's)."""
    try:
        from ._pipeline import Compiler as ours
    except ImportError:
        return numba.core.compiler.Compiler
    return ours


PIPELINE = _pipeline()

F = TypeVar("F", bound=Callable[..., Any])

#: numba options of every kernel: numpy's error model (no zero-division checks), no GIL, no
#: cfunc wrapper, numba's pipeline with the cheaper IR inliner of :mod:`mfcbench._pipeline`
OPTIONS: dict[str, Any] = {
    "error_model": "numpy",
    "nogil": True,
    "no_cfunc_wrapper": True,
    "pipeline_class": PIPELINE,
}
#: ``OPTIONS`` of a cached kernel without reference counting (:func:`leaf_kernel`), for the
#: kernels made by factories (closures over compile-time sizes) that numba.njit compiles
LEAF_OPTIONS: dict[str, Any] = {**OPTIONS, "cache": True, "_nrt": False}


def _one_compilation_per_type(dispatcher: Any) -> Any:
    """Make a compiled caller pass integer and boolean constants to ``dispatcher`` as plain
    int64 / bool: numba types a constant argument (``f(buf, 0)``, ``f(buf, S_IMU)``) as a
    literal, and without this it compiles (and caches, and loads) the callee once per distinct
    value, e.g. a ring-buffer read once per sensor. The callee then compiles once per argument
    type; the caller converts the constant (an exact conversion: the same numbers). LLVM still
    sees the constant once the callee is linked into its caller."""
    if isinstance(dispatcher, numba.core.dispatcher.Dispatcher):
        template = dispatcher.get_call_template

        def get_call_template(args: Any, kws: Any) -> Any:
            args = tuple(types.unliteral(a) for a in args)
            kws = {k: types.unliteral(v) for k, v in kws.items()}
            return template(args, kws)

        setattr(dispatcher, "get_call_template", get_call_template)  # noqa: B010
    return dispatcher


class _CompiledCallersCache(numba.core.caching.FunctionCache):
    """The on-disk cache of a function's code for compiled callers (no CPython wrapper): its
    own entries beside those of the function's Python-callable twin, in the same index."""

    def _index_key(self, sig: Any, codegen: Any) -> Any:
        return (*super()._index_key(sig, codegen), "no_cpython_wrapper")


class _PythonCallable(numba.core.registry.CPUDispatcher):
    """A dispatcher for calls from Python whose compiled callers call its twin instead
    (:func:`_twins`): numba types a compiled function that a kernel calls by its
    ``_numba_type_``."""

    @property
    def _numba_type_(self) -> Any:
        return types.Dispatcher(getattr(self, "_for_compiled_callers", self))


def _twins(func: Any, options: dict[str, Any]) -> Any:
    """``func`` compiled with ``options`` for calls from Python, and, for the kernels that call
    it, compiled again without numba's CPython wrapper (``no_cpython_wrapper``; compiled only
    when a kernel calls it). numba compiles, optimises and generates machine code for a wrapper
    that unboxes every argument from Python objects with every compiled function, and a kernel
    never calls it: without these wrappers the cold first call of the 6-controller study took
    1.5-2 s less compilation CPU (of 26-28 s, benchmarks/compile_profile.py, alternating
    runs). A function called both from Python and from kernels (tests, ``initial_state``'s
    ``euler_to_quat``) compiles twice."""
    python = numba.njit(**options)(func)
    if not isinstance(python, numba.core.registry.CPUDispatcher):  # NUMBA_DISABLE_JIT
        return python
    compiled = numba.njit(**{**options, "no_cpython_wrapper": True})(func)
    if options.get("cache"):
        setattr(compiled, "_cache", _CompiledCallersCache(func))  # noqa: B010
    python.__class__ = _PythonCallable
    setattr(python, "_for_compiled_callers", _one_compilation_per_type(compiled))  # noqa: B010
    return python


def kernel(func: F) -> F:
    """Compile ``func`` in nopython mode with the numpy error model (no zero-division checks)."""
    return _twins(func, {**OPTIONS, "cache": True})


def leaf_kernel(func: F) -> F:
    """``kernel`` without numba's reference counting (NRT) of array arguments, for kernels that
    allocate nothing (every stage kernel called once per simulation step). numba increments and
    decrements, with atomic operations, the reference count of each array that a compiled callee
    uses inside a branch, on every call: about 20 ns per array per call, more than the work of
    most stage kernels. Such a kernel may call other leaf kernels and be called from any kernel;
    it must not create arrays (np.empty, np.zeros, copies), which raises a typing error."""
    return _twins(func, LEAF_OPTIONS)


def inlined_kernel(func: F) -> F:
    """A ``leaf_kernel`` that LLVM inlines into each compiled caller (:mod:`mfcbench._pipeline`:
    LLVM's ``alwaysinline``): for the stages the loops call once per lane and controller
    sample (the cascade, the ideal estimate, the estimation errors, the disturbance row),
    whose calls pass every array as a struct on the stack: the cascade's twelve arrays were
    117 words, 4.6 % of the vectorised PID step (benchmarks/kernel_profile.py --annotate).
    numba types and lowers it once, as for any kernel; inlined at numba IR level instead
    (``inline="always"``), the caller's own typing and lowering grew superlinearly (the
    vectorised loop's compile +35 %).
    With numba's own pipeline (:func:`_pipeline`'s fallback) an ordinary ``leaf_kernel``."""
    try:
        from ._pipeline import LLVM_INLINE
    except ImportError:
        pass
    else:
        setattr(func, LLVM_INLINE, True)
    return leaf_kernel(func)


def piece(func: F) -> F:
    """A scalar piece of physics (scalars in, scalars out) that the scalar kernels and the
    vectorised batch kernel call, so that each equation is written once. An ordinary compiled
    call, compiled once: numba links the piece's code into each caller's module before LLVM
    optimises it, and LLVM inlines it there (a piece is small), so that inside a loop over
    vehicles it becomes straight-line code that LLVM can vectorise. (Inlining at numba IR level,
    ``inline="always"``, gives the same machine code, but numba types and lowers the piece again
    at every call site: most of the closed loop's compile time.) Cached: Python code calls
    some pieces too (``initial_state``'s ``euler_to_quat``), and would compile them in every
    process (about 0.5 s)."""
    return _twins(func, {**OPTIONS, "cache": True})


def nested_leaf(func: F) -> F:
    """A ``leaf_kernel`` compiled only as part of its callers (not cached on its own: the
    caller's cache entry holds its code), an ordinary call that LLVM inlines where that pays, as
    :func:`piece`: for the helpers of the vectorised loops (most of them closures over the
    compile-time rotor count and block size), which inlined at numba IR level would be typed
    and lowered again inside each caller."""
    return _twins(func, {**OPTIONS, "_nrt": False})


def inline_leaf(func: F) -> F:
    """A ``leaf_kernel`` inlined into every caller at numba IR level (``inline="always"``): for
    the small stage helpers called many times per controller sample (the channel law, the
    estimator windows), where the call itself (every array argument passed as a struct) costs
    more than the work. Not cached on its own: it is compiled as part of each caller, typed and
    lowered again at each call site (its untyped IR is built once per process,
    :mod:`mfcbench._pipeline`)."""
    return numba.njit(**{**OPTIONS, "inline": "always", "_nrt": False})(func)


def _stable_token(value: Any, depth: int = 0) -> bytes:
    """Bytes that name a closure variable the same way in every process: a compiled function by
    its module, name, bytecode and own closure (recursively), a number, string or tuple by its
    repr, anything else by numba's pickle."""
    if depth > 8:
        raise ValueError("closure nesting too deep for a stable cache key")
    py_func = getattr(value, "py_func", None)
    if isinstance(value, numba.core.dispatcher.Dispatcher) and py_func is not None:
        return _function_token(py_func, depth + 1)
    if value is None or isinstance(value, (bool, int, float, str)):
        return f"{type(value).__name__}:{value!r}".encode()
    if isinstance(value, tuple):
        return b"(" + b",".join(_stable_token(v, depth + 1) for v in value) + b")"
    from numba.core.serialize import dumps

    return bytes(dumps(value))


def _code_token(code: Any) -> bytes:
    """Bytecode and constants, nested code objects (comprehensions) by their own token: a code
    object's repr holds its address."""
    consts = [_code_token(c) if hasattr(c, "co_code") else repr(c).encode() for c in code.co_consts]
    return b"\1".join([code.co_code, *consts])


def _function_token(func: Any, depth: int = 0) -> bytes:
    parts = [f"{func.__module__}.{func.__qualname__}".encode(), _code_token(func.__code__)]
    for cell in func.__closure__ or ():
        parts.append(_stable_token(cell.cell_contents, depth))
    return b"\0".join(parts)


def closure_digest(py_func: Any) -> tuple[str]:
    """The part of a :func:`cache_closure` kernel's cache key that names the closure."""
    return (hashlib.sha256(_function_token(py_func)).hexdigest(),)


def cache_closure(dispatcher: F) -> F:
    """Let numba's on-disk cache find a kernel made by a factory (a closure) in the next process.

    numba keys a cached closure on the pickle of its closure variables, and a compiled function
    among them (a stage or the RK4 block made for the same rotor count) pickles with an id drawn
    anew in every process: each process missed the cache and compiled the kernel again (about
    25 s of CPU per vectorised-loop kernel). This keys it on what the variables are instead
    (:func:`_stable_token`: the closure's and every nested compiled function's bytecode and
    constants, numbers by value), which also notices an edit of a nested function's body.
    Its compilations (and cache loads) run under :func:`compile_lock`."""
    from numba.core.caching import FunctionCache

    class ClosureCache(FunctionCache):
        def _index_key(self, sig: Any, codegen: Any) -> Any:
            return (sig, codegen.magic_tuple(), closure_digest(self._py_func))

    disp: Any = dispatcher
    if isinstance(disp, numba.core.dispatcher.Dispatcher):
        cache: Any = getattr(disp, "_cache", None)
        if cache is not None and type(cache).__name__ != "NullCache":  # cache=True
            setattr(disp, "_cache", ClosureCache(disp.py_func))  # noqa: B010
        compile_types = disp.compile  # numba calls it for argument types it has no code for

        def compile_locked(sig: Any) -> Any:
            with compile_lock():
                return compile_types(sig)

        setattr(disp, "compile", compile_locked)  # noqa: B010
    return dispatcher


def _lock_path() -> Path:
    """The compile lock's file: in NUMBA_CACHE_DIR when set (numba's cache is there), else in
    this package's ``__pycache__`` (numba's cache of the package's kernels)."""
    root = os.environ.get("NUMBA_CACHE_DIR")
    folder = Path(root) if root else Path(__file__).parent / "__pycache__"
    folder.mkdir(parents=True, exist_ok=True)
    return folder / "mfcbench-compile.lock"


_HELD = threading.local()  # how deep this thread is inside compile_lock


@contextmanager
def compile_lock() -> Iterator[None]:
    """Hold the machine's kernel-compile lock (an exclusive ``flock``; other processes wait).
    numba's on-disk cache is not safe for processes that compile and save the same kernel at
    once: an index entry written by one can name a data file that another wrote for another
    variant, and a later process loads the wrong machine code (reported upstream:
    github.com/numba/numba/issues/4807 and /10128; a cache written here while other processes
    compiled from the same checkout held a kernel whose runs all diverged at the first step).
    Every :func:`cache_closure` kernel compiles (or loads) under it, and warm-ups hold it while
    they compile, one process after the other; a process that waited finds the kernels cached
    and loads them. Re-entrant within a thread (a warm-up's kernels compile inside its hold: a
    second ``flock`` of the same file would wait for this very process). Without ``fcntl`` (not
    POSIX) or a writable cache folder, no lock."""
    depth = getattr(_HELD, "depth", 0)
    if depth:
        _HELD.depth = depth + 1
        try:
            yield
        finally:
            _HELD.depth = depth
        return
    try:
        import fcntl

        handle = open(_lock_path(), "a+")  # held for the duration of the block
    except (ImportError, OSError):
        yield
        return
    with handle:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        _HELD.depth = 1
        try:
            yield
        finally:
            _HELD.depth = 0
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)
