"""Where the first run's compilation goes: numba's event API (``numba.core.event``) around a
cold first call of the 6-controller study (bench_study.py, 0.5 s), with an empty numba cache.

Prints the compilations (how many, of how many functions, how many with literal arguments),
the CPU time inside LLVM (``numba:llvm_lock``, outermost), and the functions with the largest
self time (their own compilation, nested callee compilations subtracted).

    python benchmarks/compile_profile.py [--top N] [--layout auto|staged|vector]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections import defaultdict
from typing import Any

HERE = os.path.dirname(os.path.abspath(__file__))

_CHILD = r"""
import json, sys, time
from numba.core import event

stack, recs = [], []


class Recorder(event.Listener):
    def on_start(self, ev):
        stack.append((ev.kind, ev.data, time.thread_time()))

    def on_end(self, ev):
        kind, data, c0 = stack.pop()
        name = ""
        if kind == "numba:compile":
            py = getattr(data.get("dispatcher"), "py_func", None)
            name = f"{getattr(py, '__module__', '?')}.{getattr(py, '__qualname__', '?')}"
            name += f"{data.get('args')}"
        recs.append((kind, name, c0, time.thread_time(), len(stack)))


for kind in ("numba:compile", "numba:llvm_lock"):
    event.register(kind, Recorder())
import bench_study
from mfcbench.sim.batch import simulate_runs

simulate_runs(bench_study.specs(0.5), threads=1, layout=sys.argv[1])
json.dump(recs, sys.stdout)
"""


def profile(layout: str = "auto") -> list[tuple[str, str, float, float, int]]:
    """The event records of a cold first call (``layout`` of simulate_runs), in a fresh
    interpreter with an empty cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "NUMBA_NUM_THREADS": "1"}
        env["PYTHONPATH"] = os.pathsep.join([HERE, env.get("PYTHONPATH", "")])
        out = subprocess.run(
            [sys.executable, "-c", _CHILD, layout],
            env=env,
            check=True,
            capture_output=True,
            text=True,
        )
    return [tuple(r) for r in json.loads(out.stdout)]  # type: ignore[misc]


def summary(recs: list[Any], top: int) -> str:
    comp = sorted((r for r in recs if r[0] == "numba:compile"), key=lambda r: (r[2], -r[3]))
    child = [0.0] * len(comp)
    open_: list[int] = []
    for i, r in enumerate(comp):  # nesting by interval: a callee compiles inside its caller
        while open_ and comp[open_[-1]][3] <= r[2]:
            open_.pop()
        if open_:
            child[open_[-1]] += r[3] - r[2]
        open_.append(i)
    total = sum(r[3] - r[2] for i, r in enumerate(comp)) - sum(child)
    own: dict[str, list[float]] = defaultdict(lambda: [0, 0.0])
    for i, r in enumerate(comp):
        key = r[1].split("(")[0]
        own[key][0] += 1
        own[key][1] += r[3] - r[2] - child[i]
    llvm, end = 0.0, -1.0
    for r in sorted((r for r in recs if r[0] == "numba:llvm_lock"), key=lambda r: r[2]):
        if r[2] >= end:
            llvm += r[3] - r[2]
            end = r[3]
    lines = [
        f"{len(comp)} compilations of {len(own)} functions, "
        f"{sum('Literal' in r[1] for r in comp)} with literal arguments",
        f"compilation CPU {total:.1f} s, of which LLVM {llvm:.1f} s ({100 * llvm / total:.0f} %)",
        "self CPU [s]  compilations  function",
    ]
    for name, (n, cpu) in sorted(own.items(), key=lambda kv: -kv[1][1])[:top]:
        lines.append(f"{cpu:8.2f}  {int(n):4d}  {name}")
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=20)
    parser.add_argument("--layout", choices=("auto", "staged", "vector"), default="auto")
    args = parser.parse_args()
    print(summary(profile(args.layout), args.top))
