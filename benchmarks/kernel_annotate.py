"""Per-instruction view of the kernel profile (``kernel_profile.py --annotate``): where inside
the hot compiled functions the samples fall, which kinds of instructions they land on, and which
source lines those instructions come from.

- code: the child (kernel_profile's) writes every compiled library's object file (numba's
  cached object: the very code MCJIT loaded) and copies each function's machine code out of
  memory (``ctypes.string_at``); ``objdump -D -b binary --adjust-vma`` disassembles the copy at
  its run-time address, and every cpu-clock sample's IP (``perf script -F ip``) is given to the
  instruction that holds it.
- mix: each instruction falls in one class (:func:`klass`); the table weighs the classes by the
  samples on their instructions, per function and over all compiled code.
- source: the annotated run compiles with line tables only (numba's ``debuginfo`` with
  ``dbg_directives_only``, no bounds checks, no extended lifetimes: the DWARF line program and
  nothing that changes the code); the line table of the object that holds the function gives
  each instruction its file:line, after a check that the object's instructions are those in
  memory, and the plain build's copy is compared with it, instruction by instruction (a
  difference is printed). LLVM keeps only the innermost location of inlined code: a line of a
  callee does not say which call site it was inlined at.

Needs binutils (objdump) and, for the source lines, llvm-dwarfdump."""

from __future__ import annotations

import bisect
import json
import os
import re
import shutil
import subprocess
from collections import Counter, defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

#: The instruction classes of the mix, in the table's order.
CLASSES = (
    "fp ymm",
    "fp xmm",
    "fp sc",
    "dvsq pk",
    "dvsq sc",
    "shuf/bc",
    "gather",
    "load",
    "store",
    "reg mov",
    "int/bk",
    "jcc",
    "jmp",
    "call",
)

_FP = re.compile(
    r"v?(add|sub|mul|f(n?m(add|sub)|maddsub|msubadd)\d*|max|min|and|andn|or|xor|cmp\w*|round"
    r"|rcp\d*|rsqrt\d*|hadd|hsub|addsub|blendv|ucomi|comi|cvt\w*|range|getexp|getmant|scalef"
    r"|fixupimm|reduce)([ps])([sdh])"
)
_SHUF = re.compile(
    r"v?(perm\w*|shuf\w*|unpck\w*|broadcast\w*|pbroadcast\w*|insert\w*|extract\w*|movddup|movs[hl]dup"
    r"|pshuf\w*|punpck\w*|p?blend\w*|mov[hl]ps|mov[hl]pd|movhlps|movlhps|palignr|valign\w*"
    r"|pinsr\w|pextr\w|compress\w*|expand\w*)"
)


def klass(mnemonic: str, operands: str) -> str:
    """The class of one instruction (Intel syntax): packed FP by width, scalar FP, divide and
    square root apart (slow, not pipelined), shuffles and broadcasts, gathers, loads and stores
    (moves with a memory operand), register moves, integer and bookkeeping, branches, calls."""
    m = mnemonic
    if m.startswith(("vgather", "vpgather")):
        return "gather"
    dv = re.fullmatch(r"v?(div|sqrt)([ps])[sd]", m)
    if dv:
        return "dvsq pk" if dv.group(2) == "p" else "dvsq sc"
    fp = _FP.fullmatch(m)
    if fp and not m.startswith(("cmov", "ucomiss")):
        if fp.group(4) == "s" and not m.startswith(("vcvtps", "vcvtpd", "cvtp")):
            return "fp sc"
        return "fp ymm" if ("ymm" in operands or "zmm" in operands) else "fp xmm"
    if _SHUF.fullmatch(m):
        return "shuf/bc"
    if m.startswith(("mov", "vmov", "kmov")) and m not in ("movabs",):
        dst = operands.split(",", 1)[0]
        if "[" in dst:
            return "store"
        if "[" in operands:
            return "load"
        return "reg mov"
    if m == "jmp":
        return "jmp"
    if m.startswith("j"):
        return "jcc"
    if m.startswith(("call", "ret")):
        return "call"
    return "int/bk"


@dataclass
class Insn:
    address: int
    mnemonic: str
    operands: str
    klass: str
    samples: int = 0
    target: str = ""  # a call's callee: a compiled function's symbol or "libm <name>"
    where: str = "?"
    exact: bool = True  # the line table gives the line (not line 0, the line before taken)


@dataclass
class Function:
    name: str
    address: int
    size: int
    insns: list[Insn] = field(default_factory=list)
    samples: int = 0
    same_as_plain: bool | None = None
    mapped: bool = False


_INSN = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")


def _parse_disasm(text: str) -> list[tuple[int, str, str]]:
    """(address, mnemonic, operands) of objdump's Intel-syntax listing, symbol hints dropped."""
    out = []
    for line in text.splitlines():
        m = _INSN.match(line)
        if m:
            ops = re.sub(r"\s*<[^>]*>", "", m.group(3)).strip()
            mn = m.group(2)
            if mn in ("rex", "rex.W", "data16", "cs", "ds", "notrack", "bnd", "lock", "rep"):
                parts = ops.split(None, 1)  # a prefix: the instruction is the next word
                if parts:
                    mn, ops = parts[0], parts[1] if len(parts) > 1 else ""
            out.append((int(m.group(1), 16), mn, ops))
    return out


def _disasm_memory(path: str, address: int) -> list[tuple[int, str, str]]:
    cmd = ["objdump", "-D", "-z", "-b", "binary", "-m", "i386:x86-64", "-M", "intel",
           "--no-show-raw-insn", f"--adjust-vma={address:#x}", path]  # fmt: skip
    return _parse_disasm(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def _disasm_object(path: str) -> dict[str, list[tuple[int, str, str]]]:
    """Every function of an object file: name -> its instructions (section offsets)."""
    cmd = ["objdump", "-d", "-z", "-M", "intel", "--no-show-raw-insn", path]
    text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    out: dict[str, list[tuple[int, str, str]]] = {}
    name: str | None = None
    lines: list[str] = []
    for line in [*text.splitlines(), "0 <end>:"]:
        head = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
        if head:
            if name is not None:
                out[name] = _parse_disasm("\n".join(lines))
            name, lines = head.group(2), []
        else:
            lines.append(line)
    return out


def _line_table(path: str, src_index: dict[str, list[str]]) -> tuple[list[int], list[str]]:
    """The object's DWARF line rows, by address: (addresses, "file:line"), read with
    ``llvm-dwarfdump --debug-line``. A file of directory 0 lies in its compile unit's folder,
    which the line table does not name (the objects have no DW_AT_comp_dir): the folder of its
    first file, found by name among the sources."""
    cmd = ["llvm-dwarfdump", "--debug-line", path]
    text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    rows: list[tuple[int, str]] = []
    dirs: dict[int, str] = {}
    files: dict[int, list[str | int]] = {}
    paths: dict[int, str] = {}
    entry = 0
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("debug_line["):
            dirs, files, paths = {}, {}, {}
        elif m := re.match(r'include_directories\[\s*(\d+)\] = "(.*)"', s):
            dirs[int(m.group(1))] = m.group(2)
        elif m := re.match(r"file_names\[\s*(\d+)\]:", s):
            entry = int(m.group(1))
            files[entry] = ["", 0]
        elif m := re.match(r'name: "(.*)"', s):
            files[entry][0] = m.group(1)
        elif m := re.match(r"dir_index: (\d+)", s):
            files[entry][1] = int(m.group(1))
        elif m := re.match(r"0x([0-9a-f]+)\s+(\d+)\s+\d+\s+(\d+)\s", s):
            if "end_sequence" in s:
                continue
            k = int(m.group(3))
            if not paths and files:  # the table's files, now complete
                first = src_index.get(str(files[min(files)][0]), [])
                home = os.path.dirname(first[0]) if len(first) == 1 else ""
                for i, (name, d) in files.items():
                    name = str(name)
                    if d:
                        paths[i] = os.path.join(dirs.get(int(d), ""), name)
                    elif home and os.path.exists(os.path.join(home, name)):
                        paths[i] = os.path.join(home, name)
                    else:
                        found = src_index.get(name, [])
                        paths[i] = found[0] if len(found) == 1 else name
            rows.append((int(m.group(1), 16), f"{paths.get(k, '?')}:{m.group(2)}"))
    rows.sort()
    return [a for a, _ in rows], [w for _, w in rows]


def _source_index(roots: list[str]) -> dict[str, list[str]]:
    """File name -> the paths of the .py files of that name under roots."""
    seen: dict[str, list[str]] = defaultdict(list)
    for root in roots:
        for dirpath, _, files in os.walk(root):
            for f in files:
                if f.endswith(".py"):
                    seen[f].append(os.path.join(dirpath, f))
    return seen


def abi_free(name: str) -> str:
    """A numba symbol without its ABI tags (``B<n><tag>``: the overload number and the hash of
    the compile flags, which differ between the plain build and the line-table one)."""
    m = re.match(r"(.*?_ZN)(.*)$", name)
    if m is None:
        return name
    prefix, rest = m.groups()
    ids = []
    while rest and rest[0] != "E":
        tag = rest[0] == "B"
        digits = re.match(r"\d+", rest[1:] if tag else rest)
        if digits is None:
            break
        skip = int(tag) + len(digits.group())
        item, rest = rest[skip : skip + int(digits.group())], rest[skip + int(digits.group()) :]
        if not tag:
            ids.append(item)
    return prefix + ".".join(ids) + rest


def load(dump: str, plain: str | None, ips: list[int], src_roots: list[str]) -> list[Function]:
    """The functions the child dumped to ``dump`` that hold samples of ``ips``, the samples
    given to their instructions, each instruction with its source line where the line table of
    its object maps it; ``plain``: the plain build's dump, to compare the machine code with."""
    with open(os.path.join(dump, "index.json")) as fh:
        index = json.load(fh)
    funcs = sorted(index["functions"], key=lambda f: f["address"])
    callee = {f["address"]: f["name"] for f in funcs}
    callee.update({a: f"libm {name}" for name, a in index.get("extern", {}).items() if a})
    plain_index: dict[str, list[dict[str, Any]]] = defaultdict(list)
    if plain is not None:
        with open(os.path.join(plain, "index.json")) as fh:
            for f in json.load(fh)["functions"]:
                plain_index[abi_free(f["name"])].append(f)
    starts = [f["address"] for f in funcs]
    hits: dict[int, Counter[int]] = defaultdict(Counter)
    for ip in ips:
        i = bisect.bisect_right(starts, ip) - 1
        if i >= 0 and ip < starts[i] + funcs[i]["size"]:
            hits[i][ip] += 1
    src_index = _source_index(src_roots)
    objects: dict[int, dict[str, list[tuple[int, str, str]]]] = {}
    tables: dict[int, tuple[list[int], list[str]]] = {}
    out = []
    for i, f in enumerate(funcs):
        if not hits[i]:
            continue
        fn = Function(f["name"], f["address"], f["size"])
        code = _disasm_memory(os.path.join(dump, f"{f['address']:x}.bin"), f["address"])
        fn.insns = [Insn(a, m, o, klass(m, o)) for a, m, o in code]
        loaded: dict[str, int] = {}  # register -> the last address put in it (movabs)
        for x in fn.insns:
            if x.mnemonic == "movabs" and "," in x.operands:
                reg, imm = x.operands.split(",", 1)
                loaded[reg.strip()] = int(imm, 16) if imm.strip().startswith("0x") else 0
            elif x.mnemonic == "call":
                op = x.operands.split()[0] if x.operands else ""
                a = int(op, 16) if op.startswith("0x") else loaded.get(op, -1)
                x.target = callee.get(a, "")
        at = [x.address for x in fn.insns]
        for ip, n in hits[i].items():
            fn.insns[max(0, bisect.bisect_right(at, ip) - 1)].samples += n
        fn.samples = sum(hits[i].values())
        mnemonics = [x.mnemonic for x in fn.insns]
        k = f["object"]
        if k not in objects:
            objects[k] = _disasm_object(os.path.join(dump, f"lib{k}.o"))
        obj = objects[k].get(f["name"], [])
        obj = [x for x in obj if obj and x[0] < obj[0][0] + f["size"]]
        same = obj and [m for _, m, _ in obj] == mnemonics  # the object's code is in memory
        if same and shutil.which("llvm-dwarfdump"):
            if k not in tables:
                tables[k] = _line_table(os.path.join(dump, f"lib{k}.o"), src_index)
            addrs, where = tables[k]
            last = "?"
            for x, (a, _, _) in zip(fn.insns, obj, strict=True):
                j = bisect.bisect_right(addrs, a) - 1
                x.where = where[j] if j >= 0 else "?"
                if x.where.endswith(":0"):  # no line of its own: the last line before it
                    x.where, x.exact = last, False
                else:
                    last = x.where
            fn.mapped = True
        copies = plain_index.get(abi_free(f["name"]), [])
        if copies:
            fn.same_as_plain = any(
                [m for _, m, _ in _disasm_memory(os.path.join(plain or "", f"{c['address']:x}.bin"),
                                                 c["address"])] == mnemonics
                for c in copies
            )  # fmt: skip
        out.append(fn)
    return out


def _short(path_line: str) -> str:
    path, _, line = path_line.rpartition(":")
    for mark in ("/src/mfcbench/", "/site-packages/"):
        if mark in path:
            path = path.split(mark, 1)[1]
    return f"{path}:{line}"


_SOURCES: dict[str, list[str]] = {}


def _source(path_line: str) -> tuple[str, str, str]:
    """(enclosing def, section: the last ``# ---- name ---`` comment in it, the statement's
    text) of a file:line; a line 0 is code LLVM made or merged from several lines."""
    path, _, line = path_line.rpartition(":")
    if path not in _SOURCES:
        try:
            with open(path) as fh:
                _SOURCES[path] = fh.read().splitlines()
        except OSError:
            _SOURCES[path] = []
    text = _SOURCES[path]
    n = int(line) if line.isdigit() else 0
    if not 0 < n <= len(text):
        return ("(line 0)" if n == 0 and line == "0" else "?"), "", ""
    func = section = ""
    for k in range(n - 1, -1, -1):
        m = re.match(r"\s*def (\w+)", text[k])
        if m:
            func = m.group(1)
            break
        m = re.match(r"\s*# -{3,} (.+?)[ -]*$", text[k])
        if m and not section:
            section = re.split(r"[;:(]", m.group(1))[0].strip()[:40]
    first = n - 1  # the statement a continuation line belongs to
    while first > 0 and text[first - 1].rstrip().endswith(("(", ",", "[", "\\")):
        first -= 1
    stmt = text[first].strip() + (" ... " + text[n - 1].strip() if first != n - 1 else "")
    return func, section, stmt


def mix_table(funcs: list[Function], names: dict[str, str], total: int) -> list[str]:
    """The instruction mix, weighted by samples: % of each function's samples per class."""
    head = f"{'function':<20}{'share':>6}" + "".join(f"{c:>8}" for c in CLASSES) + "  mem-op"
    lines = [head]
    hot = sorted((f for f in funcs if f.samples / total >= 0.01), key=lambda f: -f.samples)
    rows = [(names.get(f.name, f.name), [f]) for f in hot]
    rows.append(("all compiled code", funcs))
    for label, group in rows:
        n = sum(f.samples for f in group)
        by = Counter()  # type: ignore[var-annotated]
        mem = 0
        for f in group:
            for x in f.insns:
                by[x.klass] += x.samples
                if "[" in x.operands and x.mnemonic not in ("lea", "nop"):
                    mem += x.samples
        cells = "".join(f"{100 * by[c] / max(n, 1):8.1f}" for c in CLASSES)
        mem_share = 100 * mem / max(n, 1)
        lines.append(f"{label[:20]:<20}{100 * n / total:5.1f}%{cells}  {mem_share:6.1f}")
    return lines


def _mix(xs: list[Insn]) -> str:
    kinds: Counter[str] = Counter()
    for x in xs:
        kinds[x.klass] += x.samples
    n = max(sum(kinds.values()), 1)
    return " ".join(f"{k} {100 * v / n:.0f}" for k, v in kinds.most_common(3))


def region_table(fn: Function, label: str, total: int, top: int) -> list[str]:
    """The function's samples by source line, largest first: share of the kernel, of the
    function, instructions sampled, % of those samples whose line is exact (the rest: line 0,
    given the line before), the classes that hold them, the line and its statement."""
    by: dict[str, list[Insn]] = defaultdict(list)
    for x in fn.insns:
        if x.samples:
            by[x.where].append(x)
    ranked = sorted(by.items(), key=lambda kv: -sum(x.samples for x in kv[1]))
    how = "source line" if fn.mapped else "source line: unknown (no matching object copy)"
    lines = [f"{label}: {100 * fn.samples / total:.1f} % of the kernel, by {how}"]
    lines.append(f"{'kernel':>7}{'func':>7}{'insns':>6}{'exact':>6}  {'classes':<32}"
                 f"{'where':<46}statement")  # fmt: skip
    for where, xs in ranked[:top]:
        n = sum(x.samples for x in xs)
        exact = sum(x.samples for x in xs if x.exact)
        func, _, text = _source(where)
        loc = _short(where) + (f" ({func})" if func else "")
        lines.append(f"{100 * n / total:6.1f}%{100 * n / fn.samples:6.1f}%{len(xs):6d}"
                     f"{100 * exact / n:5.0f}%  {_mix(xs)[:31]:<32}{loc[:45]:<46}"
                     f"{text[:80]}")  # fmt: skip
    return lines


def block_table(
    fn: Function, label: str, total: int, top: int, short: Callable[[str], str] = str
) -> list[str]:
    """The function's samples by basic block (split at jump targets and after jumps), largest
    first: offsets, instructions, the classes, whether it jumps back to itself (a loop), the
    functions it calls (``short`` names them) and the source lines of its instructions (exact
    lines, by instruction count): the callees say what a block is where the lines cannot."""
    xs = fn.insns
    leaders = {xs[0].address} if xs else set()
    for i, x in enumerate(xs):
        if x.klass in ("jcc", "jmp") or x.mnemonic.startswith("ret"):
            if i + 1 < len(xs):
                leaders.add(xs[i + 1].address)
            if x.operands.startswith("0x"):
                leaders.add(int(x.operands.split()[0], 16))
    blocks: list[list[Insn]] = []
    for x in xs:
        if x.address in leaders or not blocks:
            blocks.append([])
        blocks[-1].append(x)
    ranked = sorted(blocks, key=lambda b: -sum(x.samples for x in b))
    lines = [f"{label}: hot basic blocks"]
    lines.append(f"{'kernel':>7}{'func':>7}{'insns':>6}  {'offsets':<15}{'loop':<5}"
                 f"{'classes':<32}{'calls':<25}lines (exact, by instructions)")  # fmt: skip
    for b in ranked[:top]:
        n = sum(x.samples for x in b)
        if n == 0:
            break
        last = b[-1]
        loop = last.klass in ("jcc", "jmp") and last.operands.startswith(f"{b[0].address:#x}")
        where = Counter(_short(x.where) for x in b if x.exact and x.where != "?")
        at = ", ".join(f"{w} x{c}" for w, c in where.most_common(3)) or "(line 0 only)"
        span = f"+{b[0].address - fn.address:x}-{last.address - fn.address:x}"
        calls = ",".join(dict.fromkeys(short(x.target) for x in b if x.target))
        lines.append(f"{100 * n / total:6.1f}%{100 * n / fn.samples:6.1f}%{len(b):6d}  "
                     f"{span:<15}{'yes' if loop else '':<5}{_mix(b)[:31]:<32}{calls[:24]:<25}"
                     f"{at[:90]}")  # fmt: skip
    return lines


def by_def_table(fn: Function, label: str, total: int, top: int) -> list[str]:
    """The function's samples by the source function (def) of their lines: which stage."""
    by: Counter[str] = Counter()
    for x in fn.insns:
        if x.samples:
            path, _, _ = x.where.rpartition(":")
            func, section, _ = _source(x.where)
            name = f"{_short(path + ':0').rsplit(':', 1)[0]}::{func or '?'}"
            by[name + (f" [{section}]" if section else "")] += x.samples
    lines = [f"{label} by source function:"]
    for name, n in by.most_common(top):
        lines.append(f"{100 * n / total:6.1f}%{100 * n / fn.samples:6.1f}%  {name}")
    return lines
