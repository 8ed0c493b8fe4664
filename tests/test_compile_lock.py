"""The kernel-compile lock: processes compile (or load) a kernel one after another, so that
numba's on-disk cache never has two writers of the same kernel at once."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numba
import pytest

from mfcbench import _jit

_HOLDER = textwrap.dedent(
    """
    import sys, time
    from mfcbench._jit import compile_lock
    with compile_lock():
        print(f"in {time.time():.6f}", flush=True)
        time.sleep(float(sys.argv[1]))
        print(f"out {time.time():.6f}", flush=True)
    """
)


def _holder(tmp: Path, hold_s: float) -> subprocess.Popen[str]:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp))
    return subprocess.Popen(
        [sys.executable, "-c", _HOLDER, str(hold_s)], env=env, stdout=subprocess.PIPE, text=True
    )


def test_a_second_process_waits_for_the_first_to_release_the_lock(tmp_path: Path) -> None:
    first = _holder(tmp_path, 1.5)
    assert first.stdout is not None
    line = first.stdout.readline()  # the first holds the lock from here
    assert line.startswith("in ")
    second = _holder(tmp_path, 0.0)
    out_first, _ = first.communicate(timeout=60)
    out_second, _ = second.communicate(timeout=60)
    assert first.returncode == 0 and second.returncode == 0
    released = float(out_first.split("out ")[1])
    entered = float(out_second.split("in ")[1].split()[0])
    assert entered >= released
    assert (tmp_path / "mfcbench-compile.lock").exists()


def test_a_cached_closure_compiles_under_the_lock_once_per_process_and_types(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    taken: list[float] = []
    real = _jit.compile_lock

    def recording():  # type: ignore[no-untyped-def]
        taken.append(time.time())
        return real()

    monkeypatch.setattr(_jit, "compile_lock", recording)

    @numba.njit
    def twice(x):  # type: ignore[no-untyped-def]
        return 2 * x

    twice = _jit.cache_closure(twice)
    assert twice(3) == 6
    assert twice(4) == 8  # int64 again: already compiled, no lock
    assert len(taken) == 1
    assert (numba.int64,) in twice.overloads
    assert twice(1.5) == 3.0  # a new type: compiled under the lock
    assert len(taken) == 2


def test_the_lock_is_reentrant_within_a_thread(tmp_path: Path) -> None:
    """A warm-up holds the lock while its kernels compile under it: a second flock of the same
    file by this process would wait for itself."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    code = (
        "from mfcbench._jit import compile_lock\n"
        "with compile_lock():\n"
        "    with compile_lock():\n"
        "        print('inner')\n"
        "    print('outer')\n"
        "with compile_lock():\n"
        "    print('again')\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["inner", "outer", "again"]
