"""Where a step of the vectorised closed loop goes: the share of each compiled function and of
each libm function in the kernel's CPU samples, and the libm calls per vehicle-step.

The batch of bench_vector_loop (``pid500``: the Crazyflie PID at 500 Hz with the controller at
every step, like for like with RotorPy; ``smc_mfc``: the paper's cascade at 200 Hz, 1 kHz
steps) is flown by its kernel alone in a fresh interpreter with an empty numba cache, so that
every function compiles in the process and can be named:

- shares: ``perf record`` (cpu-clock samples) of that process, which writes perf's map of the
  JIT code (/tmp/perf-<pid>.map: each compiled function's address and size). Only samples in
  the compiled code and in libm count: the compilation and Python's set-up are left out. Every
  stage that numba inlines into the loop counts as the loop itself.
- calls: a small shared library put in front of libm (LD_PRELOAD; built here with the C
  compiler) counts sin, cos, sincos, tan, atan2, asin, acos, atan and exp while the kernel runs.
  LLVM merges a sin and a cos of the same argument into one sincos.

With the share of libm known, ``free elementary functions`` is the kernel's time with it taken
away: the bound of any faster sine or arctangent called from the same code.

    python benchmarks/kernel_profile.py [--case pid500|smc_mfc] [--runs 1000] [--duration 4]

Needs Linux ``perf`` for the shares and ``cc`` for the call counts (each part is skipped, with
a word, when its tool is missing)."""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import string
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

_CHILD = r"""
import ctypes, gc, json, os, sys, time
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import numba
import bench_vector_loop as bv
from mfcbench.sim.batch import simulate_runs
from mfcbench.sim.vector_loop import vector_loop

case, runs, duration, repeats, counter = sys.argv[1:6]
batch = bv.specs(case, int(runs), float(duration))
steps = sum(s.n_steps for s in batch)
packed = []
simulate_runs(batch, threads=1, loop=lambda *a: packed.append(a))
vector_loop(*packed[0])  # compile
names = {}
for obj in gc.get_objects():
    if isinstance(obj, numba.core.dispatcher.Dispatcher):
        for cres in obj.overloads.values():
            lib = cres.library
            for f in lib._final_module.functions:
                if not f.is_declaration:
                    address = lib.get_pointer_to_function(f.name)
                    if address:
                        names[address] = f.name
starts = sorted(names)
with open(f"/tmp/perf-{os.getpid()}.map", "w") as fh:
    for a, b in zip(starts, starts[1:] + [starts[-1] + 0x10000]):
        fh.write(f"{a:x} {min(b - a, 0x100000):x} {names[a]}\n")
lib = ctypes.CDLL(counter) if counter != "-" else None
if lib is not None:
    lib.count_start()
best = float("inf")
for _ in range(int(repeats)):
    c0 = time.process_time()
    vector_loop(*packed[0])
    best = min(best, time.process_time() - c0)
out = {"steps": steps, "ns_per_step": 1e9 * best / steps}
if lib is not None:
    counts = (ctypes.c_ulong * len(FUNCS))()
    lib.count_stop(counts)
    out["calls"] = {f: counts[i] / (steps * int(repeats)) for i, f in enumerate(FUNCS)}
print(json.dumps(out))
"""

#: The libm functions counted: one double argument each, then atan2 and sincos.
FUNCS = ("sin", "cos", "tan", "asin", "acos", "atan", "exp", "atan2", "sincos")
_ONE_ARG = FUNCS[:-2]

_SHIM = string.Template(
    r"""
#define _GNU_SOURCE
#include <dlfcn.h>
#define N_FUNCS $n
static unsigned long n[N_FUNCS];
static int on;
#define ONE(i, f) double f(double x) { static double (*r)(double); \
  if (!r) r = (double (*)(double))dlsym(RTLD_NEXT, #f); n[i] += on; return r(x); }
$one
double atan2(double y, double x) { static double (*r)(double, double);
  if (!r) r = (double (*)(double, double))dlsym(RTLD_NEXT, "atan2"); n[$atan2] += on;
  return r(y, x); }
void sincos(double x, double *s, double *c) { static void (*r)(double, double *, double *);
  if (!r) r = (void (*)(double, double *, double *))dlsym(RTLD_NEXT, "sincos");
  n[$sincos] += on; r(x, s, c); }
void count_start(void) { for (int i = 0; i < N_FUNCS; i++) n[i] = 0; on = 1; }
void count_stop(unsigned long *out) { on = 0; for (int i = 0; i < N_FUNCS; i++) out[i] = n[i]; }
"""
).substitute(
    n=len(FUNCS),
    one=" ".join(f"ONE({i}, {f})" for i, f in enumerate(_ONE_ARG)),
    atan2=FUNCS.index("atan2"),
    sincos=FUNCS.index("sincos"),
)


def _demangle(symbol: str) -> str:
    """numba's Itanium-style names (``_ZN8mfcbench3sim...``) as dotted Python names."""
    if not symbol.startswith("_ZN"):
        return symbol
    rest, parts = symbol[3:], []
    while rest[:1].isdigit():
        digits = re.match(r"\d+", rest)
        assert digits is not None
        size = int(digits.group())
        rest = rest[len(digits.group()) :]
        parts.append(rest[:size])
        rest = rest[size:]
    return ".".join(parts).replace("_3clocals_3e", "<locals>")


def _child(args: argparse.Namespace, counter: str, repeats: int) -> list[str]:
    code = f"HERE = {HERE!r}\nFUNCS = {FUNCS!r}\n" + _CHILD
    return [sys.executable, "-c", code, args.case, str(args.runs), str(args.duration),
            str(repeats), counter]  # fmt: skip


def _env(cache: str) -> dict[str, str]:
    return {**os.environ, "NUMBA_CACHE_DIR": cache, "NUMBA_NUM_THREADS": "1"}


def shares(args: argparse.Namespace, tmp: str) -> tuple[list[tuple[float, str]], float] | None:
    """(share of the kernel's samples, function) of compiled code and libm, largest first, and
    the kernel's best ns per vehicle-step of that run."""
    if shutil.which("perf") is None:
        print("perf not found: no shares")
        return None
    data = os.path.join(tmp, "perf.data")
    cmd = ["perf", "record", "-q", "-F", "999", "-o", data, "--"]
    run = subprocess.run(cmd + _child(args, "-", 3), env=_env(os.path.join(tmp, "c1")),
                         check=True, capture_output=True, text=True)  # fmt: skip
    ns = json.loads(run.stdout.strip().splitlines()[-1])["ns_per_step"]
    report = subprocess.run(
        ["perf", "report", "-i", data, "--no-children", "--sort", "dso,symbol", "-F",
         "sample,dso,symbol"],
        check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    rows: dict[str, int] = {}
    for line in report.splitlines():
        if line.startswith("#") or "[.]" not in line:
            continue
        head, symbol = line.split("[.]", 1)
        fields = head.split()
        dso = " ".join(fields[1:])
        if not (dso.startswith("[JIT]") or dso.startswith("libm")):
            continue
        name = _demangle(symbol.strip().split()[0])
        if dso.startswith("libm"):
            name = "libm " + name.lstrip("_").replace("ieee754_", "")
        rows[name] = rows.get(name, 0) + int(fields[0])
    total = sum(rows.values())
    return sorted(((n / total, name) for name, n in rows.items()), reverse=True), ns


def calls(args: argparse.Namespace, tmp: str) -> dict[str, float] | None:
    """libm calls per vehicle-step while the kernel runs."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        print("no C compiler: no call counts")
        return None
    src, lib = os.path.join(tmp, "count.c"), os.path.join(tmp, "libcount.so")
    with open(src, "w") as fh:
        fh.write(_SHIM)
    subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", lib, src, "-ldl"], check=True)
    env = {**_env(os.path.join(tmp, "c2")), "LD_PRELOAD": lib}
    out = subprocess.run(_child(args, lib, 1), env=env, check=True, capture_output=True,
                         text=True).stdout  # fmt: skip
    counts: dict[str, float] = json.loads(out.strip().splitlines()[-1])["calls"]
    return counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", choices=("pid500", "smc_mfc"), default="pid500")
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--duration", type=float, default=4.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        counted = calls(args, tmp)
        found = shares(args, tmp)
    print(f"case {args.case}: {args.runs} runs of {args.duration:g} s, kernel alone, one thread")
    libm = 0.0
    if found is not None:
        rows, ns = found
        print(f"kernel {ns:.0f} ns per vehicle-step (best of 3, under perf)")
        print("share of the kernel's samples  function")
        for share, name in rows:
            if share >= 0.002:
                print(f"{100 * share:6.1f} %  {name}")
        libm = sum(s for s, name in rows if name.startswith("libm "))
        print(f"libm in all: {100 * libm:.1f} %; with free elementary functions: "
              f"{ns * (1 - libm):.0f} ns per vehicle-step")  # fmt: skip
    if counted is not None:
        per_step = {f: n for f, n in counted.items() if n > 0}
        print("libm calls per vehicle-step: " + ", ".join(f"{f} {n:.2f}" for f, n in
              per_step.items()) + f"; {sum(per_step.values()):.2f} in all")  # fmt: skip


if __name__ == "__main__":
    main()
