"""numba's nopython compiler pipeline with a cheaper IR-level inliner and LLVM-level inlining
of marked kernels, for every kernel.

A function compiled with ``inline="always"`` (:func:`mfcbench._jit.inline_leaf`) is inlined
into its callers by numba's ``InlineInlinables`` pass, on the untyped IR, at every call site
(numba's documentation, "Notes on Inlining", and "Customizing the compiler" for the pipeline
this replaces it in). Per call site numba 0.68's pass

1. runs the untyped pipeline over the callee again: translates its bytecode and inlines the
   callee's own ``inline="always"`` callees, recursively, each again at each of their sites;
2. copies the callee's IR twice, block by block with ``copy.deepcopy`` and a fresh memo per
   block, so that every block copies the whole variable scope again (the copy grows with
   blocks x variables: ``trig.atan2``'s selects make many blocks), and keeps the second copy
   for a caller that the pass itself ignores.

That was about 4 s of CPU time (in ``copy.deepcopy``, a sixth of the 6-controller study's
cold compile, benchmarks/compile_profile.py). :class:`InlineInlinablesOnce` does the same
inlining with the callee's untyped IR built once per process (the same IR every time: the
pipeline is a function of the callee's code) and one copy per site with one memo for all
its blocks. The inlined IR is the same, statement for statement (fresh variable names), so
the machine code and the numbers are the same.

The lowering pass is numba's with one addition (:class:`NativeLoweringMarked`): a kernel
marked with :data:`LLVM_INLINE` (:func:`mfcbench._jit.inlined_kernel`) gets LLVM's
``alwaysinline`` attribute, so that LLVM inlines its compiled code into its callers (without
IEEE-relaxing flags inlining changes no result). Every other pass is numba's.
"""

from __future__ import annotations

import copy
from typing import Any

from numba.core import compiler, ir, ir_utils, lowering
from numba.core.compiler_machinery import PassManager, register_pass
from numba.core.inline_closurecall import (
    InlineWorker,
    _add_definitions,
    _created_inlined_var_name,
    _get_all_scopes,
    _get_callee_args,
    _replace_args_with,
    _replace_returns,
    callee_ir_validator,
)
from numba.core.ir_utils import (
    add_offset_to_labels,
    find_topo_order,
    guard,
    next_label,
    replace_vars,
    simplify_CFG,
)
from numba.core.typed_passes import NativeLowering
from numba.core.untyped_passes import InlineInlinables

__all__ = ["LLVM_INLINE", "Compiler", "InlineInlinablesOnce", "NativeLoweringMarked"]

#: attribute of a Python function whose compiled code LLVM inlines into every compiled caller
#: (:func:`mfcbench._jit.inlined_kernel`)
LLVM_INLINE = "_mfcbench_llvm_inline"

#: (callee, enable_ssa, flags) -> the callee's IR after the untyped pipeline (never mutated:
#: each site inlines a copy)
_UNTYPED: dict[tuple[Any, bool, Any], ir.FunctionIR] = {}


def _copy_blocks(func_ir: ir.FunctionIR) -> ir.FunctionIR:
    """A copy of ``func_ir`` whose blocks are deep copies made with one memo (numba copies each
    block with its own, and so copies the scope shared by all blocks once per block)."""
    out = func_ir.copy()
    memo: dict[int, Any] = {}
    out.blocks = {label: copy.deepcopy(block, memo) for label, block in func_ir.blocks.items()}
    return out


class _InlineOnceWorker(InlineWorker):
    """numba's InlineWorker with the callee's untyped IR cached and copied once per site."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._compiler_pipeline = untyped_pipeline  # the callee's own inlining: this pass too

    def run_untyped_passes(self, func: Any, enable_ssa: bool = False) -> ir.FunctionIR:
        key = (func, enable_ssa, self.flags)
        cached = _UNTYPED.get(key)
        if cached is None:
            cached = super().run_untyped_passes(func, enable_ssa)
            _UNTYPED[key] = cached
        out = cached.copy()  # the blocks are copied by inline_ir
        out.func_id = cached.func_id.derive()  # a fresh unique name: fresh inlined names
        return out

    def inline_ir(
        self,
        caller_ir: ir.FunctionIR,
        block: ir.Block,
        i: int,
        callee_ir: ir.FunctionIR,
        callee_freevars: Any,
        arg_typs: Any = None,
    ) -> Any:
        """numba 0.68's InlineWorker.inline_ir for untyped IR (its steps, in its order) with
        one copy of the callee: returns (callee IR as inlined, its blocks, the variable map,
        the caller's new blocks); numba's returns an unmutated second copy first."""
        if self._permit_update_type_and_call_maps:  # typed inlining: numba's own
            return super().inline_ir(caller_ir, block, i, callee_ir, callee_freevars, arg_typs)
        callee_ir = _copy_blocks(callee_ir)
        if self.validator is not None:
            self.validator(callee_ir)
        scope = block.scope
        instr = block.body[i]
        call_expr = instr.value
        # 1. relabel the callee's blocks past the caller's
        max_label = max(ir_utils._the_max_label.next(), max(caller_ir.blocks.keys()))
        callee_blocks = add_offset_to_labels(callee_ir.blocks, max_label + 1)
        callee_blocks = simplify_CFG(callee_blocks)
        callee_ir.blocks = callee_blocks
        min_label = min(callee_blocks.keys())
        ir_utils._the_max_label.update(max(callee_blocks.keys()))
        # 2. the callee's locals renamed into new locals of the caller's scope
        (callee_scope,) = _get_all_scopes(callee_blocks)
        var_dict = {}
        for var in tuple(callee_scope.localvars._con.values()):
            if var.name not in callee_freevars:
                inlined_name = _created_inlined_var_name(callee_ir.func_id.unique_name, var.name)
                new_var = scope.redefine(inlined_name, loc=var.loc)
                callee_scope.redefine(inlined_name, loc=var.loc)
                var_dict[var.name] = new_var
        replace_vars(callee_blocks, var_dict)
        # 3. formal parameters replaced by the actual arguments
        args = _get_callee_args(call_expr, callee_ir.func_id.func, instr.loc, caller_ir)
        _replace_args_with(callee_blocks, args)
        # 4. (typed inlining only) 5. the caller's block split at the call
        new_blocks = []
        new_block = ir.Block(scope, block.loc)
        new_block.body = block.body[i + 1 :]
        new_label = next_label()
        caller_ir.blocks[new_label] = new_block
        new_blocks.append((new_label, new_block))
        block.body = block.body[:i]
        block.body.append(ir.Jump(min_label, instr.loc))
        # 6. returns become assignments to the call's target and jumps past the call
        topo_order = find_topo_order(callee_blocks)
        _replace_returns(callee_blocks, instr.target, new_label)
        if (
            instr.target.name in caller_ir._definitions
            and call_expr in caller_ir._definitions[instr.target.name]
        ):
            caller_ir._definitions[instr.target.name].remove(call_expr)
        # 7. the callee's blocks into the caller, their definitions added
        for label in topo_order:
            blk = callee_blocks[label]
            blk.scope = scope
            _add_definitions(caller_ir, blk)
            caller_ir.blocks[label] = blk
            new_blocks.append((label, blk))
        return callee_ir, callee_blocks, var_dict, new_blocks


@register_pass(mutates_CFG=True, analysis_only=False)
class InlineInlinablesOnce(InlineInlinables):
    """numba's InlineInlinables with :class:`_InlineOnceWorker` (its run_pass otherwise)."""

    _name = "inline_inlinables_once"

    def run_pass(self, state: Any) -> bool:
        from numba.core import postproc
        from numba.core.analysis import compute_cfg_from_blocks

        worker = _InlineOnceWorker(
            state.typingctx,
            state.targetctx,
            state.locals,
            state.pipeline,
            state.flags,
            validator=callee_ir_validator,
        )
        modified = False
        work_list = list(state.func_ir.blocks.items())
        while work_list:
            _, block = work_list.pop()
            for i, instr in enumerate(block.body):
                if isinstance(instr, ir.Assign):
                    expr = instr.value
                    if isinstance(expr, ir.Expr) and expr.op == "call":
                        if guard(self._do_work, state, work_list, block, i, expr, worker):
                            modified = True
                            break  # the block was split
        if modified:
            cfg = compute_cfg_from_blocks(state.func_ir.blocks)
            for dead in cfg.dead_nodes():
                del state.func_ir.blocks[dead]
            postproc.PostProcessor(state.func_ir).run()
            state.func_ir.blocks = simplify_CFG(state.func_ir.blocks)
        return True


class _MarkedLower(lowering.Lower):
    """numba's lowering, which marks the function ``alwaysinline`` (an LLVM function attribute)
    when its Python function carries :data:`LLVM_INLINE`. numba links a callee's module into
    each caller's before LLVM optimises the caller, and LLVM's inliner then inlines it there:
    the callee is typed and lowered once, and its call (each array argument a struct of
    pointer, sizes and strides, pushed on the stack) disappears. The mark is in the module that
    numba caches for linking, so a caller compiled later against the cached callee inlines it
    too."""

    def post_lower(self) -> None:
        super().post_lower()
        if getattr(self.func_ir.func_id.func, LLVM_INLINE, False):
            self.function.attributes.add("alwaysinline")


@register_pass(mutates_CFG=True, analysis_only=False)
class NativeLoweringMarked(NativeLowering):
    """numba's native lowering with :class:`_MarkedLower`."""

    _name = "native_lowering"

    @property
    def lowering_class(self) -> type[lowering.Lower]:
        return _MarkedLower


_SWAPS = {InlineInlinables: InlineInlinablesOnce, NativeLowering: NativeLoweringMarked}


def _swap_inliner(pm: PassManager) -> PassManager:
    pm.passes = [(_SWAPS.get(p, p), d) for p, d in pm.passes]
    pm.finalize()
    return pm


def untyped_pipeline(state: Any, name: str = "untyped") -> PassManager:
    """numba's untyped pipeline (what an inlined callee goes through) with this inliner."""
    return _swap_inliner(compiler.DefaultPassBuilder.define_untyped_pipeline(state, name))


class Compiler(compiler.CompilerBase):
    """numba's nopython pipeline with :class:`InlineInlinablesOnce` and
    :class:`NativeLoweringMarked` (``pipeline_class`` of every kernel, :mod:`mfcbench._jit`)."""

    def define_pipelines(self) -> list[PassManager]:
        return [_swap_inliner(compiler.DefaultPassBuilder.define_nopython_pipeline(self.state))]
