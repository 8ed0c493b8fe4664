"""Compare two results folders of the same scenario, metric by metric.

Every metric is a cost: lower is better (tracking integrals, errors, effort, chattering,
energy, power, saturation, and ``run.diverged``, the fraction of samples that diverged).
Values are means over the samples that did not diverge. With the tolerance

    tol = rtol * |baseline| + atol + scale_tol * scale(metric),

where scale(metric) is the largest |baseline value| of that metric over every case and
controller, a metric is worse when ``candidate > baseline + tol``, better when ``candidate <
baseline - tol``, otherwise the same. The scaled term keeps a metric that is pure round-off in
one case (a yaw ISE of 1e-11 where the yaw reference is constant) from being judged on noise,
while the same metric in a case where it matters keeps the relative tolerance. A metric that
becomes NaN (every sample diverged) is worse, one that stops being NaN is better. Rows only in
the candidate are ``new``, only in the baseline ``missing``; neither counts as a regression.

Two folders are of the same scenario when their parsed scenarios are equal (both manifests'
scenario texts validated again and hashed, :func:`mfcbench.scenario.parsed_hash`): a comment or
a reordering does not block a comparison. When a text cannot be parsed again (a file of an older
vocabulary, or one built from ``extends``), the recorded hashes are compared instead.
"""

from __future__ import annotations

import gzip
import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import pandas as pd

from ..run.results import METRIC_COLUMNS, ResultsError, RunDir, atomic_write
from .data import ReportData, fmt_num, load

__all__ = [
    "CompareError",
    "Comparison",
    "ComparisonRow",
    "compare_runs",
    "format_comparison",
    "write_baseline",
]

Status = Literal["better", "worse", "same", "new", "missing"]
_SKIP = ("run.diverged_at_s",)


class CompareError(ValueError):
    """The folders cannot be compared (incomplete folder, other scenario): exit code 2."""

    exit_code = 2


@dataclass(frozen=True)
class ComparisonRow:
    case: str
    controller: str
    metric: str
    baseline: float
    candidate: float
    change: float
    relative_change: float
    status: Status


@dataclass
class Comparison:
    """Rows of a comparison and the tolerances used."""

    rows: list[ComparisonRow]
    rtol: float
    atol: float
    baseline: str = ""
    candidate: str = ""
    scenario: str = ""
    scale_tol: float = 0.0
    scales: dict[str, float] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.counts = {
            s: sum(r.status == s for r in self.rows)
            for s in ("worse", "better", "same", "new", "missing")
        }

    @property
    def worse(self) -> list[ComparisonRow]:
        return [r for r in self.rows if r.status == "worse"]

    @property
    def exit_code(self) -> int:
        """0 when nothing got worse, 1 on any regression."""
        return 1 if self.worse else 0

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame(
            [r.__dict__ for r in self.rows], columns=list(ComparisonRow.__dataclass_fields__)
        )


def _load(run_dir: RunDir, role: str) -> ReportData:
    if not run_dir.path.is_dir():
        raise CompareError(f"{role} {run_dir.path}: no such results folder")
    try:
        return load(run_dir)  # manifest and metrics checked for shape
    except ResultsError as exc:
        raise CompareError(f"{role}: {exc}") from None


def _scenario_identity(data: ReportData) -> tuple[str, str]:
    """("parsed" or "text", hash) of the scenario a folder was run from."""
    from ..scenario import ScenarioError, loads_scenario, parsed_hash

    s = data.scenario
    text = s.get("text")
    if isinstance(text, str) and not s.get("sources"):
        try:
            return "parsed", parsed_hash(loads_scenario(text, str(s.get("file", "<manifest>"))))
        except (ScenarioError, ValueError, TypeError, RecursionError):
            pass
    return "text", str(s["sha256"])


def write_baseline(run_dir: RunDir, out: Path) -> Path:
    """Write ``out/manifest.json`` and ``out/metrics.csv.gz``: what :func:`compare_runs` reads
    of a baseline. A comparison uses the mean over the samples of every (case, controller,
    channel, metric) (``_means``), so the baseline keeps those means, one row each, as sample 0
    (NaN where every sample is NaN): a 100-sample study's baseline is a hundredth of its
    metrics table and compares exactly as the table would; with one sample it is that table.
    Gzip without a name or time, so the same metrics give the same bytes."""
    data = _load(run_dir, "results")
    keys = ["case", "controller", "channel", "metric"]
    means = data.metrics.groupby(keys, sort=False)["value"].mean().reset_index()
    means.insert(2, "sample", 0)
    text = means[METRIC_COLUMNS].to_csv(index=False, float_format="%.17g", lineterminator="\n")
    out.mkdir(parents=True, exist_ok=True)
    with atomic_write(out / "metrics.csv.gz", "wb") as fh:
        fh.write(gzip.compress(text.encode("utf-8"), compresslevel=9, mtime=0))
    (out / "metrics.csv").unlink(missing_ok=True)
    shutil.copyfile(run_dir.path / "manifest.json", out / "manifest.json")
    return out / "metrics.csv.gz"


def metric_scales(means: dict[tuple[str, str, str], float]) -> dict[str, float]:
    """Largest finite |value| of each metric over every case and controller (0 when none)."""
    scales: dict[str, float] = {}
    for (_, _, metric), v in means.items():
        if math.isfinite(v):
            scales[metric] = max(scales.get(metric, 0.0), abs(v))
        else:
            scales.setdefault(metric, 0.0)
    return scales


def _means(data: ReportData) -> dict[tuple[str, str, str], float]:
    m = data.metrics
    m = m.assign(name=m["channel"] + "." + m["metric"])
    m = m[~m["name"].isin(_SKIP)]
    out: dict[tuple[str, str, str], float] = {}
    names = list(dict.fromkeys(m["name"]))
    g = m.groupby(["case", "controller", "name"], sort=False)["value"].mean()
    for case in data.cases:
        for ctrl in data.controllers:
            for name in names:
                key = (case, ctrl, name)
                if key in g.index:
                    out[key] = float(g[key])
    return out


def _status(b: float, c: float, rtol: float, atol: float) -> Status:
    """``atol`` here is the metric's whole absolute tolerance (atol + scale_tol * scale)."""
    if math.isnan(b) and math.isnan(c):
        return "same"
    if math.isnan(c):
        return "worse"
    if math.isnan(b):
        return "better"
    if c > b + rtol * abs(b) + atol:
        return "worse"
    if c < b - rtol * abs(b) - atol:
        return "better"
    return "same"


def compare_runs(
    baseline: RunDir | str | Path,
    candidate: RunDir | str | Path,
    rtol: float = 0.05,
    atol: float = 1e-12,
    scale_tol: float = 1e-3,
) -> Comparison:
    """Compare every (case, controller, metric) mean of ``candidate`` against ``baseline``.

    Raises :class:`CompareError` when a folder is incomplete or the scenarios differ."""
    baseline = baseline if isinstance(baseline, RunDir) else RunDir(Path(baseline))
    candidate = candidate if isinstance(candidate, RunDir) else RunDir(Path(candidate))
    base, cand = _load(baseline, "baseline"), _load(candidate, "candidate")
    kb, hb = _scenario_identity(base)
    kc, hc = _scenario_identity(cand)
    if kb != kc:  # one parsed, one not: fall back to the recorded text hashes
        hb, hc = str(base.scenario["sha256"]), str(cand.scenario["sha256"])
    if hb != hc:
        raise CompareError(
            f"scenario differs: baseline {hb[:12]} "
            f"({base.scenario.get('file', '?')}), candidate {hc[:12]} "
            f"({cand.scenario.get('file', '?')})"
        )
    b, c = _means(base), _means(cand)
    scales = metric_scales(b)
    rows = []
    nan = math.nan
    for key in [*b, *(k for k in c if k not in b)]:
        case, ctrl, metric = key
        if key not in c:
            rows.append(ComparisonRow(case, ctrl, metric, b[key], nan, nan, nan, "missing"))
            continue
        if key not in b:
            rows.append(ComparisonRow(case, ctrl, metric, nan, c[key], nan, nan, "new"))
            continue
        bv, cv = b[key], c[key]
        change = cv - bv
        if math.isnan(change):
            rel = nan
        elif bv != 0.0:
            rel = change / abs(bv)
        else:
            rel = 0.0 if change == 0.0 else math.copysign(math.inf, change)
        tol = atol + scale_tol * scales.get(metric, 0.0)
        rows.append(
            ComparisonRow(case, ctrl, metric, bv, cv, change, rel, _status(bv, cv, rtol, tol))
        )
    return Comparison(
        rows,
        rtol,
        atol,
        str(baseline.path),
        str(candidate.path),
        str(base.scenario.get("name", "")),
        scale_tol=scale_tol,
        scales=scales,
    )


_MARK = {
    "worse": "▲ WORSE",
    "better": "▼ better",
    "same": "same",
    "new": "new",
    "missing": "missing",
}


def _pct(v: float) -> str:
    if math.isnan(v):
        return "n/a"
    if math.isinf(v):
        return "+inf %" if v > 0 else "-inf %"
    return f"{100 * v:+.2f} %"


def _md(v: Any) -> str:
    return str(v).replace("|", "\\|").replace("\n", " ")


def _json(v: float) -> float | None:
    return v if math.isfinite(v) else None


def format_comparison(c: Comparison, fmt: Literal["md", "json"] = "md") -> str:
    """Markdown (regressions first, then every row; worse rows marked "▲ WORSE") or JSON."""
    if fmt == "json":
        doc = {
            "baseline": c.baseline,
            "candidate": c.candidate,
            "scenario": c.scenario,
            "rtol": c.rtol,
            "atol": c.atol,
            "scale_tol": c.scale_tol,
            "scales": {k: _json(v) for k, v in c.scales.items()},
            "exit_code": c.exit_code,
            "counts": c.counts,
            "rows": [
                {
                    "case": r.case,
                    "controller": r.controller,
                    "metric": r.metric,
                    "baseline": _json(r.baseline),
                    "candidate": _json(r.candidate),
                    "change": _json(r.change),
                    "relative_change": _json(r.relative_change),
                    "status": r.status,
                }
                for r in c.rows
            ],
        }
        return json.dumps(doc, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    if fmt != "md":
        raise ValueError(f"unknown comparison format {fmt!r} (md or json)")
    header = (
        "| case | controller | metric | baseline | candidate | change | rel. change "
        "| status |\n|---|---|---|---:|---:|---:|---:|---|"
    )

    def table(rows: list[ComparisonRow]) -> list[str]:
        lines = [header]
        for r in rows:
            status = f"**{_MARK[r.status]}**" if r.status == "worse" else _MARK[r.status]
            lines.append(
                f"| {_md(r.case)} | {_md(r.controller)} | {r.metric} | {fmt_num(r.baseline, 6)} "
                f"| {fmt_num(r.candidate, 6)} | {fmt_num(r.change, 4)} "
                f"| {_pct(r.relative_change)} | {status} |"
            )
        return lines

    counts = ", ".join(f"{n} {s}" for s, n in c.counts.items())
    verdict = f"**REGRESSION**: {len(c.worse)} metric(s) worse" if c.worse else "No regression"
    out = [
        f"# Comparison: {_md(c.scenario)}",
        "",
        f"- baseline: `{c.baseline}`",
        f"- candidate: `{c.candidate}`",
        f"- tolerance: rtol {c.rtol:g}, atol {c.atol:g}, plus {c.scale_tol:g} x each metric's "
        "largest baseline value (every metric is a cost: lower is better)",
        f"- {verdict} ({counts})",
        "",
    ]
    if c.worse:
        out += ["## Regressions", "", *table(c.worse), ""]
    out += ["## All metrics", "", *table(c.rows), ""]
    return "\n".join(out)
