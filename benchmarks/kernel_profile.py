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

``--annotate`` adds a third run, built with line tables and sampled faster, for the tables of
benchmarks/kernel_annotate.py: samples per instruction of the hot functions, their instruction
mix, and their source lines and basic blocks (``--runs 200 --duration 2`` is enough for it).

    python benchmarks/kernel_profile.py [--case pid500|smc_mfc] [--runs 1000] [--duration 4]
        [--annotate [--freq 4999] [--seconds 6] [--top 15] [--keep DIR]]

Needs Linux ``perf`` for the shares and ``cc`` for the call counts, binutils (and
llvm-dwarfdump for the source lines) for the annotation (each part is skipped, with a word,
when its tool is missing)."""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import string
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

_CHILD = r"""
import ctypes, gc, json, os, re, subprocess, sys, time
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import numba
from llvmlite import binding as llvm
from numba.core import cpu

case, runs, duration, repeats, counter, dump = sys.argv[1:7]
mode, _, ddir = dump.partition(":")
if mode == "lines":  # DWARF line tables only: no bounds checks, lifetimes as without debug
    _finalize = cpu.CPUTargetOptions.finalize
    def finalize(self, flags, options):
        flags.debuginfo, flags.dbg_directives_only = True, True
        for k in ("boundscheck", "dbg_extend_lifetimes"):
            if not flags.is_set(k):
                setattr(flags, k, False)
        _finalize(self, flags, options)
    cpu.CPUTargetOptions.finalize = finalize
    # numba locates every line in the compiled function's own file, also the lines of the
    # functions it inlined at numba IR level (inline="always"): those get their own file
    # through a DILexicalBlockFile scope
    from numba.core import debuginfo, lowering
    _lower_inst, _mark = lowering.Lower.lower_inst, debuginfo.DIBuilder.mark_location
    def lower_inst(self, inst):
        self.debuginfo._loc_file = self.loc.filename
        return _lower_inst(self, inst)
    def mark_location(self, builder, line):
        f = getattr(self, "_loc_file", None)
        if not f or f == self.filepath or not self.subprograms:
            return _mark(self, builder, line)
        m = self.module
        di_file = m.add_debug_info("DIFile", {"directory": os.path.dirname(f),
                                              "filename": os.path.basename(f)})
        scope = m.add_debug_info("DILexicalBlockFile", {"scope": self.subprograms[-1],
                                                        "file": di_file, "discriminator": 0})
        builder.debug_metadata = m.add_debug_info("DILocation", {"line": line, "column": 1,
                                                                 "scope": scope})
    lowering.Lower.lower_inst = lower_inst
    debuginfo.DIBuilder.mark_location = mark_location
import bench_vector_loop as bv
from mfcbench.sim.batch import simulate_runs
from mfcbench.sim.vector_loop import vector_loop

batch = bv.specs(case, int(runs), float(duration))
steps = sum(s.n_steps for s in batch)
packed = []
simulate_runs(batch, threads=1, loop=lambda *a: packed.append(a))
vector_loop(*packed[0])  # compile
names, libs, resolved = {}, [], []
for obj in gc.get_objects():
    if isinstance(obj, numba.core.dispatcher.Dispatcher):
        for cres in obj.overloads.values():
            lib = cres.library
            libs.append(lib)
            resolved.append({})
            for f in lib._final_module.functions:
                if not f.is_declaration:
                    address = lib.get_pointer_to_function(f.name)
                    if address:
                        names[address] = f.name
                        resolved[-1][f.name] = address
starts = sorted(names)
sizes = {a: min(b - a, 0x100000) for a, b in zip(starts, starts[1:] + [starts[-1] + 0x10000])}
if ddir:  # each library's object (the code MCJIT loaded) and every function copy in it
    os.makedirs(ddir, exist_ok=True)
    funcs = {}
    for i, lib in enumerate(libs):
        try:
            code = lib._get_compiled_object()
        except ValueError:  # not a caching library: the same module through the same machine
            code = lib._codegen._tm.emit_object(lib._final_module)
        path = os.path.join(ddir, f"lib{i}.o")
        with open(path, "wb") as fh:
            fh.write(code)
        table = subprocess.run(["objdump", "-t", path], capture_output=True, text=True,
                               check=True).stdout
        syms = []
        for line in table.splitlines():
            m = re.match(r"^([0-9a-f]+) (.{7}) (\S+)\t([0-9a-f]+) (.+)$", line)
            if m and "F" in m.group(2) and int(m.group(4), 16) > 0:
                syms.append((m.group(3), int(m.group(1), 16), int(m.group(4), 16), m.group(5)))
        # where each code section was loaded: from the functions the engine resolves to this
        # copy (the first bytes in memory are the object's; a linked-in copy of another
        # library's function resolves to that library's)
        text = {}
        for sec in llvm.ObjectFileRef.from_data(code).sections():
            if sec.is_text():
                text[sec.name().decode()] = sec.data()
        bases = {}
        for sec, value, size, name in syms:
            a, n = resolved[i].get(name), min(size, 12)
            if a and sec in text and ctypes.string_at(a, n) == text[sec][value : value + n]:
                bases.setdefault(sec, {}).setdefault(a - value, 0)
                bases[sec][a - value] += 1
        for sec, value, size, name in syms:
            if sec in bases:
                a = max(bases[sec], key=bases[sec].get) + value
                funcs.setdefault(a, (name, size, i))
    names = {a: f[0] for a, f in funcs.items()}
    starts = sorted(names)
    sizes = {a: funcs[a][1] for a in starts}
    index = []
    for a in starts:
        with open(os.path.join(ddir, f"{a:x}.bin"), "wb") as fh:
            fh.write(ctypes.string_at(a, sizes[a]))
        index.append({"name": names[a], "address": a, "size": sizes[a], "object": funcs[a][2]})
    libm = ctypes.CDLL("libm.so.6")  # the call targets outside the compiled code
    extern = {f: ctypes.cast(getattr(libm, f), ctypes.c_void_p).value
              for f in FUNCS + ("pow", "log", "sqrt", "fmod", "hypot")}
    with open(os.path.join(ddir, "index.json"), "w") as fh:
        json.dump({"functions": index, "extern": extern}, fh)
with open(f"/tmp/perf-{os.getpid()}.map", "w") as fh:
    for a in starts:
        if sizes[a]:
            fh.write(f"{a:x} {sizes[a]:x} {names[a]}\n")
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


def _child(args: argparse.Namespace, counter: str, repeats: int, dump: str = "-") -> list[str]:
    """The child's command; ``dump``: "-", or "plain:<dir>" / "lines:<dir>" (line tables) to
    write the compiled code there for the annotation."""
    code = f"HERE = {HERE!r}\nFUNCS = {FUNCS!r}\n" + _CHILD
    return [sys.executable, "-c", code, args.case, str(args.runs), str(args.duration),
            str(repeats), counter, dump]  # fmt: skip


def _env(cache: str) -> dict[str, str]:
    return {**os.environ, "NUMBA_CACHE_DIR": cache, "NUMBA_NUM_THREADS": "1"}


def shares(
    args: argparse.Namespace, tmp: str, dump: str = "-"
) -> tuple[list[tuple[float, str]], float, int] | None:
    """(share of the kernel's samples, function) of compiled code and libm, largest first, the
    kernel's best ns per vehicle-step of that run and its vehicle-steps."""
    if shutil.which("perf") is None:
        print("perf not found: no shares")
        return None
    data = os.path.join(tmp, "perf.data")
    cmd = ["perf", "record", "-q", "-F", "999", "-o", data, "--"]
    run = subprocess.run(cmd + _child(args, "-", 3, dump), env=_env(os.path.join(tmp, "c1")),
                         check=True, capture_output=True, text=True)  # fmt: skip
    out = json.loads(run.stdout.strip().splitlines()[-1])
    ns, steps = out["ns_per_step"], out["steps"]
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
    return sorted(((n / total, name) for name, n in rows.items()), reverse=True), ns, steps


def annotate(args: argparse.Namespace, tmp: str, ns: float, steps: int) -> list[str]:
    """The per-instruction tables (kernel_annotate) of a run with line tables, sampled at
    ``--freq`` for about ``--seconds`` of kernel time; the plain build's code from ``shares``."""
    if shutil.which("objdump") is None:
        return ["objdump (binutils) not found: no annotation"]
    repeats = max(3, math.ceil(args.seconds * 1e9 / (ns * steps)))
    data, dump = os.path.join(tmp, "perf-lines.data"), os.path.join(tmp, "lines")
    cmd = ["perf", "record", "-q", "-F", str(args.freq), "-o", data, "--"]
    run = subprocess.run(cmd + _child(args, "-", repeats, "lines:" + dump),
                         env=_env(os.path.join(tmp, "c3")), check=True, capture_output=True,
                         text=True)  # fmt: skip
    ns_lines = json.loads(run.stdout.strip().splitlines()[-1])["ns_per_step"]
    script = subprocess.run(["perf", "script", "-i", data, "-F", "ip,dso"], check=True,
                            capture_output=True, text=True).stdout  # fmt: skip
    ips, libm = [], 0
    for line in script.splitlines():
        parts = line.split(None, 1)
        if len(parts) == 2 and "libm" in parts[1]:
            libm += 1
        elif len(parts) == 2 and ("JIT" in parts[1] or "perf-" in parts[1]):
            ips.append(int(parts[0], 16))
    with open(os.path.join(tmp, "samples.json"), "w") as fh:
        json.dump({"ips": ips, "libm": libm, "ns": ns, "ns_lines": ns_lines,
                   "repeats": repeats}, fh)  # fmt: skip
    return annotate_tables(args, tmp)


def annotate_tables(args: argparse.Namespace, tmp: str) -> list[str]:
    """The tables of ``annotate`` from what its run left in ``tmp``."""
    import kernel_annotate as ka

    with open(os.path.join(tmp, "samples.json")) as fh:
        run = json.load(fh)
    ips, libm, ns, ns_lines, repeats = (run[k] for k in ("ips", "libm", "ns", "ns_lines",
                                                         "repeats"))  # fmt: skip
    dump = os.path.join(tmp, "lines")
    src = os.path.dirname(os.path.dirname(ka.__file__))
    roots = [os.path.join(src, "src"), os.path.dirname(os.path.dirname(numba_file()))]
    funcs = ka.load(dump, os.path.join(tmp, "plain"), ips, roots)
    inside = sum(f.samples for f in funcs)
    total = inside + libm

    def short(symbol: str) -> str:
        if symbol.startswith("libm "):
            return symbol
        name = _demangle(symbol.removeprefix("cfunc."))
        wrapper = " (cfunc)" if symbol.startswith("cfunc.") else ""
        wrapper = " (wrapper)" if name.startswith("cpython.") else wrapper
        return name.rsplit(".", 1)[-1] + wrapper

    names = {f.name: short(f.name) for f in funcs}
    same = [f for f in funcs if f.same_as_plain]
    differ = [names[f.name] for f in funcs if f.same_as_plain is False]
    out = [f"annotation: {total} samples at {args.freq} Hz, {repeats} repeats; line-table build "
           f"{ns_lines:.0f} ns per vehicle-step (plain {ns:.0f}); machine code identical to the "
           f"plain build's in {len(same)} of {len(funcs)} sampled functions"
           + (f" (differs: {', '.join(differ)})" if differ else ""),
           f"libm {100 * libm / max(total, 1):.1f} % of these samples; JIT samples outside "
           f"every known function (left out): {len(ips) - inside}",
           "", "instruction mix, % of each function's samples (mem-op: any memory "
           "operand)"]  # fmt: skip
    out += ka.mix_table(funcs, names, total)
    for f in sorted(funcs, key=lambda f: -f.samples):
        if f.samples / total >= args.region_share:
            out += ["", *ka.region_table(f, names[f.name], total, args.top)]
            out += ["", *ka.block_table(f, names[f.name], total, args.top, short)]
            out += ["", *ka.by_def_table(f, names[f.name], total, 10)]
    return out


def numba_file() -> str:
    """numba's package __init__ (its sources resolve the line tables' numba files)."""
    import numba

    return str(numba.__file__)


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
    parser.add_argument("--annotate", action="store_true",
                        help="per-instruction samples, their mix and source lines")  # fmt: skip
    parser.add_argument("--freq", type=int, default=4999, help="annotation's sampling Hz")
    parser.add_argument("--seconds", type=float, default=6.0, help="annotation's kernel time")
    parser.add_argument("--top", type=int, default=15, help="source lines per function")
    parser.add_argument("--region-share", type=float, default=0.03,
                        help="annotate the lines of functions above this share")  # fmt: skip
    parser.add_argument("--keep", metavar="DIR", help="work in DIR and keep it (perf data, "
                        "the dumped code; re-read by annotate_tables)")  # fmt: skip
    args = parser.parse_args()
    if args.keep and os.path.isdir(args.keep) and os.listdir(args.keep):
        parser.error(f"--keep {args.keep}: not empty (the runs need empty numba caches)")
    annotated: list[str] = []
    with tempfile.TemporaryDirectory() as scratch:
        tmp = args.keep or scratch
        os.makedirs(tmp, exist_ok=True)
        counted = calls(args, tmp)
        found = shares(args, tmp, "plain:" + os.path.join(tmp, "plain") if args.annotate else "-")
        if args.annotate and found is not None:
            annotated = annotate(args, tmp, found[1], found[2])
    print(f"case {args.case}: {args.runs} runs of {args.duration:g} s, kernel alone, one thread")
    libm = 0.0
    if found is not None:
        rows, ns, _ = found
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
    if annotated:
        print("\n" + "\n".join(annotated))


if __name__ == "__main__":
    main()
