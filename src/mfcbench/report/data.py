"""Everything a report reads from a results folder, loaded once, in a stable order."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..run.results import ResultsError, RunDir
from .style import DIVERGED_COLOR, ControllerStyle, controller_styles

__all__ = ["DIVERGED_COLOR", "ReportData", "controller_colors", "fmt_num", "load"]


def controller_colors(controllers: list[str]) -> dict[str, str]:
    """One fixed colour per controller, by its position in the manifest."""
    return {c: st.color for c, st in controller_styles(controllers).items()}


def fmt_num(v: float | None, digits: int = 4) -> str:
    """Compact number for tables ("n/a" for missing values)."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:.{digits}g}"


@dataclass
class ReportData:
    """Manifest, metrics and run list of one results folder."""

    run_dir: RunDir
    manifest: dict[str, Any]
    metrics: pd.DataFrame
    runs: pd.DataFrame
    cases: list[str]
    controllers: list[str]
    colors: dict[str, str] = field(default_factory=dict)
    styles: dict[str, ControllerStyle] = field(default_factory=dict)
    _histories: dict[str, pd.DataFrame] = field(default_factory=dict, repr=False)
    _index: dict[tuple[str, str, int], dict[str, Any]] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        for rec in self.runs.to_dict(orient="records"):
            key = (str(rec["case"]), str(rec["controller"]), int(rec["sample"]))
            self._index.setdefault(key, {str(k): v for k, v in rec.items()})

    @property
    def samples(self) -> int:
        return int(self.manifest.get("samples", 1) or 1)

    @property
    def scenario(self) -> dict[str, Any]:
        s: dict[str, Any] = self.manifest.get("scenario", {})
        return s

    def case_info(self, case: str) -> dict[str, Any]:
        info: dict[str, Any] = self.manifest.get("case_info", {}).get(case, {})
        return info

    def controllers_of(self, case: str) -> list[str]:
        """Controllers that have runs in ``case`` (manifest order)."""
        present = {k for c, k, _ in self._index if c == case}
        return [c for c in self.controllers if c in present]

    def run(self, case: str, controller: str, sample: int = 0) -> dict[str, Any] | None:
        """The manifest entry of one run (None when there is no such run)."""
        return self._index.get((case, controller, sample))

    def n_runs(self, case: str, controller: str) -> int:
        return sum(1 for c, k, _ in self._index if c == case and k == controller)

    def has_history(self, case: str, controller: str, sample: int = 0) -> bool:
        row = self.run(case, controller, sample)
        if row is None:
            return False
        return (self.run_dir.path / "histories" / f"{row['run_id']}.npz").exists()

    def history_controllers(self, case: str, sample: int = 0) -> list[str]:
        return [c for c in self.controllers_of(case) if self.has_history(case, c, sample)]

    def history(self, case: str, controller: str, sample: int = 0) -> pd.DataFrame:
        row = self.run(case, controller, sample)
        if row is None:
            raise KeyError(f"no run of {controller!r} in case {case!r}, sample {sample}")
        run_id = str(row["run_id"])
        if run_id not in self._histories:
            self._histories[run_id] = self.run_dir.history(run_id)
        return self._histories[run_id]

    def diverged_runs(self, case: str, controller: str) -> list[tuple[int, float | None]]:
        """(sample, diverged_at_s) of each diverged run of a case and controller."""
        out = []
        for (c, k, s), rec in self._index.items():
            if c == case and k == controller and bool(rec["diverged"]):
                at = rec["diverged_at_s"]
                t = None if at is None or (isinstance(at, float) and math.isnan(at)) else float(at)
                out.append((s, t))
        return sorted(out, key=lambda x: x[0])

    def diverged_note(self, case: str, controller: str) -> str:
        """ "DIVERGED at 3.21 s" (one sample) or "2 of 5 DIVERGED (at 1.2 s, 3.4 s)"; "" if none."""
        div = self.diverged_runs(case, controller)
        if not div:
            return ""
        times = ", ".join("?" if t is None else f"{t:.2f} s" for _, t in div)
        if self.n_runs(case, controller) == 1:
            return f"DIVERGED at {times}"
        return f"{len(div)} of {self.n_runs(case, controller)} DIVERGED (at {times})"

    @cached_property
    def run_values(self) -> pd.DataFrame:
        """One row per run (case, controller, sample), one column per ``channel.metric``."""
        m = self.metrics.copy()
        m["name"] = m["channel"] + "." + m["metric"]
        wide = m.pivot_table(
            index=["case", "controller", "sample"],
            columns="name",
            values="value",
            aggfunc="first",
            dropna=False,
            sort=False,
        )
        wide.columns.name = None
        return wide.reset_index()

    def values(self, case: str, controller: str, name: str) -> np.ndarray:
        """Per-sample values of one ``channel.metric`` (NaN for diverged samples)."""
        w = self.run_values
        sel = w[(w["case"] == case) & (w["controller"] == controller)].sort_values("sample")
        if name not in sel:
            return np.full(len(sel), np.nan)
        return sel[name].to_numpy(dtype=float)


def load(run_dir: RunDir | str | Path) -> ReportData:
    """Read a complete results folder (manifest order for cases and controllers).

    Raises ResultsError naming the file and the reason when the folder is incomplete, a file is
    not what mfcbench writes, or metrics.csv has rows of runs the manifest does not list."""
    rd = run_dir if isinstance(run_dir, RunDir) else RunDir(Path(run_dir))
    if not rd.complete():
        raise ResultsError(
            f"{rd.path}: not a complete results folder (needs manifest.json and metrics.csv "
            "or metrics.csv.gz)"
        )
    manifest = rd.manifest
    metrics = rd.metrics
    listed = {(str(r["case"]), str(r["controller"]), int(r["sample"])) for r in manifest["runs"]}
    keys = zip(metrics["case"], metrics["controller"], metrics["sample"], strict=True)
    for i, key in enumerate(keys):
        if key not in listed:
            raise ResultsError(
                f"{rd.metrics_path}: line {i + 2}: case {key[0]!r}, controller "
                f"{key[1]!r}, sample {key[2]} is no run of manifest.json"
            )
    runs = pd.DataFrame(
        manifest.get("runs", []),
        columns=[
            "run_id",
            "case",
            "controller",
            "sample",
            "seed",
            "diverged",
            "diverged_at_s",
            "history",
        ],
    )
    runs["case"] = runs["case"].astype(str)
    runs["controller"] = runs["controller"].astype(str)
    runs["diverged"] = runs["diverged"].astype(bool)
    cases = [str(c) for c in manifest.get("cases", [])]
    for c in list(runs["case"]) + list(metrics["case"]):
        if c not in cases:
            cases.append(c)
    controllers = [str(c["name"]) for c in manifest.get("controllers", [])]
    controllers = list(dict.fromkeys(controllers))
    for c in list(runs["controller"]) + list(metrics["controller"]):
        if c not in controllers:
            controllers.append(c)
    used = set(runs["controller"]) | set(metrics["controller"])
    controllers = [c for c in controllers if c in used]
    cases = [c for c in cases if c in set(runs["case"]) | set(metrics["case"])]
    data = ReportData(rd, manifest, metrics, runs, cases, controllers)
    data.styles = controller_styles(controllers)
    data.colors = {c: st.color for c, st in data.styles.items()}
    return data
