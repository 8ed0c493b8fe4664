"""Where the first run's compilation goes: numba's event API (``numba.core.event``) around a
cold first call of the 6-controller study (bench_study.py, 0.5 s), with an empty numba cache.

Prints the compilations (how many, of how many functions, how many with literal arguments),
the CPU time inside LLVM (``numba:llvm_lock``, outermost), and the functions with the largest
self time (their own compilation, nested callee compilations subtracted); with ``--passes``,
the numba passes with the largest self time (``numba:run_pass`` events, nested passes and
compilations subtracted; LLVM inside a pass counted apart as ``<pass>:LLVM``; the passes of
an inlined callee's untyped pipeline as ``<outer pass>/<pass>``), in total and for the
functions of ``--function`` (default: the two largest).

    python benchmarks/compile_profile.py [--top N] [--layout auto|staged|vector]
        [--passes] [--function NAME ...]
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


class Passes(event.Listener):  # self CPU per (function, pass): a stack of open events
    def __init__(self):
        self.open, self.self_cpu = [], {}

    def on_start(self, ev):
        func, outer = "?", None
        for kind, label, f, _, _ in reversed(self.open):
            if kind == "numba:compile":
                func = f
                break
            if kind == "numba:run_pass" and outer is None:
                outer = label
        if ev.kind == "numba:compile":
            py = getattr(ev.data.get("dispatcher"), "py_func", None)
            func, label = getattr(py, "__qualname__", "?"), "(outside passes)"
        elif ev.kind == "numba:run_pass":
            label = ev.data["name"].split(" [")[0]
            label = label if outer is None else outer.split("/")[0] + "/" + label
        else:
            label = (outer or "-").split("/")[0] + ":LLVM"
        self.open.append([ev.kind, label, func, time.thread_time(), 0.0])

    def on_end(self, ev):
        kind, label, func, c0, nested = self.open.pop()
        spent = time.thread_time() - c0
        key = f"{func}|{label}"
        self.self_cpu[key] = self.self_cpu.get(key, 0.0) + spent - nested
        if self.open:
            self.open[-1][4] += spent


passes = Passes()
for kind in ("numba:compile", "numba:llvm_lock"):
    event.register(kind, Recorder())
for kind in ("numba:compile", "numba:run_pass", "numba:llvm_lock"):
    event.register(kind, passes)
import bench_study
from mfcbench.sim.batch import simulate_runs

simulate_runs(bench_study.specs(0.5), threads=1, layout=sys.argv[1])
json.dump({"recs": recs, "passes": passes.self_cpu}, sys.stdout)
"""


def profile(layout: str = "auto") -> dict[str, Any]:
    """The event records of a cold first call (``layout`` of simulate_runs), in a fresh
    interpreter with an empty cache: ``recs`` (kind, name, CPU start, CPU end, depth) and
    ``passes`` ("function|pass" -> self CPU [s])."""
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
    data: dict[str, Any] = json.loads(out.stdout)
    return data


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


def pass_summary(self_cpu: dict[str, float], top: int, functions: list[str]) -> str:
    """The passes with the largest self CPU, in total and for each of ``functions``."""
    total: dict[str, float] = defaultdict(float)
    per_func: dict[str, float] = defaultdict(float)
    for key, cpu in self_cpu.items():
        func, label = key.split("|", 1)
        total[label] += cpu
        per_func[func] += cpu
    if not functions:
        functions = [f for f, _ in sorted(per_func.items(), key=lambda kv: -kv[1])[:2]]

    def largest(cpu_of: dict[str, float]) -> list[str]:
        return [f"{c:8.2f}  {p}" for p, c in sorted(cpu_of.items(), key=lambda kv: -kv[1])[:top]]

    lines = [f"self CPU [s] per pass, all compilations ({sum(total.values()):.1f} s)"]
    lines += largest(total)
    for name in functions:
        mine = {
            k.split("|", 1)[1]: v for k, v in self_cpu.items() if k.split("|")[0].endswith(name)
        }
        lines.append(f"self CPU [s] per pass, {name} ({sum(mine.values()):.1f} s)")
        lines += largest(mine)
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--top", type=int, default=20)
    parser.add_argument("--layout", choices=("auto", "staged", "vector"), default="auto")
    parser.add_argument("--passes", action="store_true", help="self CPU per numba pass")
    parser.add_argument("--function", nargs="*", default=[], help="passes of these functions")
    args = parser.parse_args()
    data = profile(args.layout)
    print(summary([tuple(r) for r in data["recs"]], args.top))
    if args.passes:
        print(pass_summary(data["passes"], args.top, args.function))
