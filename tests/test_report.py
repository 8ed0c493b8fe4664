"""Reports of a results folder: tables, comparison, HTML (real headless Chromium), PDF."""

from __future__ import annotations

import gzip
import json
import math
import os
import re
import shutil
import struct
import subprocess
from html.parser import HTMLParser
from io import StringIO
from pathlib import Path
from typing import Any, cast

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from mfcbench.report import (
    CompareError,
    Comparison,
    compare_runs,
    expected_pdf_pages,
    format_comparison,
    format_table,
    wide_table,
    write_baseline,
    write_html,
    write_pdf,
)
from mfcbench.report.content import metric_table
from mfcbench.report.data import load
from mfcbench.report.figures import airframe_figure, render_context
from mfcbench.report.formats import Column, Table, column_format
from mfcbench.report.html import SORT_SCRIPT
from mfcbench.report.pdf import pdf_outline
from mfcbench.report.style import envelope
from mfcbench.report.svgcompact import ATTR_DECIMALS, PATH_DECIMALS
from mfcbench.report.tables import confidence_table
from mfcbench.report.verdict import (
    case_table,
    headline,
    pivot_table,
    ranking_lines,
    reference_controller,
)
from mfcbench.run.results import RunDir, write_json, write_metrics_csv

from .conftest_report import CASES, CONTROLLERS, EVIL, make_results

ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
PID = CONTROLLERS[1]  # the controller whose name holds a <script> tag; diverges in wind-x4


def _tool(name: str) -> str:
    """Path of an external tool; skip when missing outside CI, fail when missing under CI."""
    path = shutil.which(name)
    if path is None:
        if "CI" in os.environ:
            pytest.fail(f"{name} is required under CI but is not installed")
        pytest.skip(f"{name} not installed")
    return path


@pytest.fixture(scope="module")
def chromium() -> str:
    return _tool("chromium")


@pytest.fixture(scope="module")
def pdftoppm() -> str:
    return _tool("pdftoppm")


@pytest.fixture(scope="module")
def poppler() -> tuple[str, str]:
    return _tool("pdfinfo"), _tool("pdffonts")


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_results(tmp_path_factory.mktemp("results") / "run")


@pytest.fixture(scope="module")
def html_report(results: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_html(RunDir(results), tmp_path_factory.mktemp("html") / "report.html")


@pytest.fixture(scope="module")
def pdf_report(results: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_pdf(RunDir(results), tmp_path_factory.mktemp("pdf") / "report.pdf")


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst


# ---- tables --------------------------------------------------------------------------------------


def test_wide_table_rows_means_and_diverged_count(results: Path) -> None:
    wt = wide_table(RunDir(results))
    assert len(wt) == len(CASES) * len(CONTROLLERS)
    assert list(wt[["case", "controller"]].itertuples(index=False, name=None)) == [
        (c, k) for c in CASES for k in CONTROLLERS
    ]
    assert {"pos3d.ise", "run.energy_j", "u_z.chattering", "diverged", "samples"} <= set(wt)
    assert "run.diverged_at_s" not in wt
    tidy = RunDir(results).metrics
    sel = tidy[
        (tidy.case == "hover-x4")
        & (tidy.controller == "ifc")
        & (tidy.channel == "pos3d")
        & (tidy.metric == "ise")
    ]
    row = wt[(wt.case == "hover-x4") & (wt.controller == "ifc")].iloc[0]
    assert row["pos3d.ise"] == pytest.approx(sel["value"].mean())
    div = wt[(wt.case == "wind-x4") & (wt.controller == PID)].iloc[0]
    assert div["diverged"] == 1 and div["samples"] == 2
    # the diverged sample is left out of the mean: the mean is sample 1's value
    s1 = tidy[
        (tidy.case == "wind-x4")
        & (tidy.controller == PID)
        & (tidy.channel == "pos3d")
        & (tidy.metric == "ise")
        & (tidy["sample"] == 1)
    ]["value"].iloc[0]
    assert div["pos3d.ise"] == pytest.approx(s1)
    assert wt["diverged"].sum() == 1


def test_wide_table_selected_and_unknown_metrics(results: Path) -> None:
    wt = wide_table(RunDir(results), ["pos3d.ise", "run.energy_j"])
    assert list(wt.columns) == [
        "case",
        "controller",
        "samples",
        "diverged",
        "pos3d.ise",
        "run.energy_j",
    ]
    with pytest.raises(ValueError, match="unknown metric"):
        wide_table(RunDir(results), ["pos3d.nope"])


def test_format_table_md_csv_json(results: Path) -> None:
    wt = wide_table(RunDir(results), ["pos3d.ise", "run.energy_j"])
    md = format_table(wt, "md").splitlines()
    assert len(md) == 2 + len(wt)
    assert all(line.startswith("|") and line.endswith("|") for line in md)
    assert md[0] == "| case | controller | samples | diverged | pos3d.ise | run.energy_j |"
    assert md[1] == "|---|---|---:|---:|---:|---:|"
    assert all(line.count(" | ") == 5 for line in md[2:])  # "|" in names would be escaped
    back = pd.read_csv(StringIO(format_table(wt, "csv")))
    assert back.shape == wt.shape and list(back.columns) == list(wt.columns)
    np.testing.assert_allclose(back["pos3d.ise"], wt["pos3d.ise"], rtol=1e-15)
    records = json.loads(format_table(wt, "json"))
    assert isinstance(records, list) and len(records) == len(wt)
    assert set(records[0]) == set(wt.columns)
    assert records[0]["controller"] == CONTROLLERS[0]
    with pytest.raises(ValueError):
        format_table(wt, cast(Any, "xml"))


def test_format_table_json_nan_is_null() -> None:
    df = pd.DataFrame({"case": ["a"], "x": [math.nan]})
    assert json.loads(format_table(df, "json")) == [{"case": "a", "x": None}]


def test_confidence_interval_is_t_distribution(results: Path) -> None:
    ci = confidence_table(load(results))
    row = ci[(ci.case == "hover-x4") & (ci.controller == "ifc")].iloc[0]
    v = load(results).values("hover-x4", "ifc", "pos3d.ise")
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v))
    assert row["pos3d.ise.mean"] == pytest.approx(v.mean())
    assert row["pos3d.ise.hi"] - row["pos3d.ise.lo"] == pytest.approx(2 * half)
    div = ci[(ci.case == "wind-x4") & (ci.controller == PID)].iloc[0]
    assert div["pos3d.ise.n"] == 1 and math.isnan(div["pos3d.ise.lo"]) and div["diverged"] == 1


# ---- compare -------------------------------------------------------------------------------------


def _scale_metric(run: Path, channel: str, metric: str, factor: float) -> None:
    m = RunDir(run).metrics
    sel = (m.channel == channel) & (m.metric == metric)
    m.loc[sel, "value"] *= factor
    write_metrics_csv(run / "metrics.csv", m)


def test_compare_with_itself_is_clean(results: Path) -> None:
    c = compare_runs(RunDir(results), RunDir(results))
    assert isinstance(c, Comparison)
    assert c.exit_code == 0
    assert {r.status for r in c.rows} == {"same"}
    assert "No regression" in format_comparison(c, "md")
    doc = json.loads(format_comparison(c, "json"))
    assert doc["exit_code"] == 0 and len(doc["rows"]) == len(c.rows)


def test_compare_with_its_gzipped_baseline_is_exact(results: Path, tmp_path: Path) -> None:
    base = tmp_path / "baseline"  # as `make baseline` writes it
    base.mkdir()
    shutil.copy(results / "manifest.json", base)
    (base / "metrics.csv.gz").write_bytes(gzip.compress((results / "metrics.csv").read_bytes()))
    assert RunDir(base).complete() and not (base / "metrics.csv").exists()
    pd.testing.assert_frame_equal(RunDir(base).metrics, RunDir(results).metrics)
    c = compare_runs(RunDir(base), RunDir(results))
    assert c.exit_code == 0 and c.rows
    f = c.frame()
    same = (f["baseline"] == f["candidate"]) | (f["baseline"].isna() & f["candidate"].isna())
    assert same.all() and (f["change"].fillna(0.0) == 0.0).all()
    # a damaged compressed baseline is bad input, named
    (base / "metrics.csv.gz").write_bytes(b"\x1f\x8b\x08\x00garbage")
    with pytest.raises(CompareError, match=r"metrics\.csv\.gz: cannot read"):
        compare_runs(RunDir(base), RunDir(results))


def test_the_baseline_of_means_compares_as_the_whole_table(results: Path, tmp_path: Path) -> None:
    """`mfcbench baseline` keeps one mean per (case, controller, channel, metric) over the
    samples, and every comparison against it (clean, or a regression) equals the comparison
    against the per-sample table."""
    base = tmp_path / "baseline"
    write_baseline(RunDir(results), base)
    assert sorted(p.name for p in base.iterdir()) == ["manifest.json", "metrics.csv.gz"]
    full, kept = RunDir(results).metrics, RunDir(base).metrics
    assert full["sample"].nunique() == 2 and set(kept["sample"]) == {0}
    assert len(kept) == len(full.drop_duplicates(["case", "controller", "channel", "metric"]))
    cand = _copy(results, tmp_path / "cand")
    _scale_metric(cand, "pos3d", "ise", 1.10)
    for other in (results, cand):
        against_table = compare_runs(RunDir(results), RunDir(other)).frame()
        against_means = compare_runs(RunDir(base), RunDir(other)).frame()
        pd.testing.assert_frame_equal(against_means, against_table)
    assert compare_runs(RunDir(base), RunDir(cand)).exit_code == 1
    with pytest.raises(CompareError, match="no such results folder"):
        write_baseline(RunDir(tmp_path / "nowhere"), tmp_path / "b2")
    assert not (tmp_path / "b2").exists()


def test_compare_flags_ten_percent_worse_ise(results: Path, tmp_path: Path) -> None:
    cand = _copy(results, tmp_path / "cand")
    _scale_metric(cand, "pos3d", "ise", 1.10)
    c = compare_runs(RunDir(results), RunDir(cand))
    assert c.exit_code == 1
    worse = {(r.case, r.controller, r.metric) for r in c.worse}
    assert worse == {(k, ctrl, "pos3d.ise") for k in CASES for ctrl in CONTROLLERS}
    assert all(r.relative_change == pytest.approx(0.10) for r in c.worse)
    md = format_comparison(c, "md")
    assert "REGRESSION" in md
    rows = [line for line in md.splitlines() if "| pos3d.ise |" in line]
    assert rows and all("▲ WORSE" in line for line in rows)
    assert not any("WORSE" in line for line in md.splitlines() if "| pos3d.iae |" in line)
    doc = json.loads(format_comparison(c, "json"))
    assert doc["exit_code"] == 1 and doc["counts"]["worse"] == len(worse)


def test_compare_within_tolerance_and_better(results: Path, tmp_path: Path) -> None:
    cand = _copy(results, tmp_path / "cand")
    _scale_metric(cand, "pos3d", "ise", 1.04)  # inside rtol = 5 %
    _scale_metric(cand, "run", "energy_j", 0.8)
    c = compare_runs(RunDir(results), RunDir(cand))
    assert c.exit_code == 0
    assert {r.status for r in c.rows if r.metric == "run.energy_j"} == {"better"}
    assert {r.status for r in c.rows if r.metric == "pos3d.ise"} == {"same"}
    assert compare_runs(RunDir(results), RunDir(cand), rtol=0.01).exit_code == 1


def test_compare_new_divergence_is_a_regression(results: Path, tmp_path: Path) -> None:
    cand = make_results(
        tmp_path / "cand", diverged={("hover-x4", "ifc", 1): 2.5, ("wind-x4", PID, 0): 3.21}
    )
    c = compare_runs(RunDir(results), RunDir(cand))
    assert c.exit_code == 1
    div = [r for r in c.worse if r.metric == "run.diverged"]
    assert [(r.case, r.controller, r.baseline, r.candidate) for r in div] == [
        ("hover-x4", "ifc", 0.0, 0.5)
    ]


def test_compare_rejects_other_scenario(results: Path, tmp_path: Path) -> None:
    other = _copy(results, tmp_path / "other")
    manifest = RunDir(other).manifest
    manifest["scenario"]["sha256"] = "0" * 64
    write_json(other / "manifest.json", manifest)
    with pytest.raises(CompareError, match="scenario differs"):
        compare_runs(RunDir(results), RunDir(other))


@pytest.mark.parametrize("missing", ["metrics.csv", "manifest.json"])
def test_compare_rejects_incomplete_folder(results: Path, tmp_path: Path, missing: str) -> None:
    broken = _copy(results, tmp_path / "broken")
    (broken / missing).unlink()
    with pytest.raises(CompareError, match="not a complete results folder"):
        compare_runs(RunDir(results), RunDir(broken))
    with pytest.raises(CompareError):
        compare_runs(RunDir(broken), RunDir(results))


# ---- verdict and table formats -----------------------------------------------------------------


def _rmse(results: Path, case: str, ctrl: str) -> np.ndarray:
    """The verdict's RMSE per sample: over the steady-state window when the run has it."""
    m = RunDir(results).metrics
    assert "rmse_ss" in set(m.metric)  # the synthetic runs carry the windowed metrics
    sel = m[
        (m.case == case) & (m.controller == ctrl) & (m.channel == "pos3d") & (m.metric == "rmse_ss")
    ]
    return sel.sort_values("sample")["value"].to_numpy(dtype=float)


def test_verdict_pivot_marks_winner_and_flags_divergence(results: Path) -> None:
    data = load(results)
    t = pivot_table(data)
    assert [c.header for c in t.columns] == [
        "case",
        *[f"{c} [mm]" for c in CONTROLLERS],
        "winner",
    ]
    assert [r[0].text for r in t.rows] == list(CASES)
    # controller 0 has the lowest cost everywhere in the synthetic data: it wins every case
    assert [r[-1].text for r in t.rows] == [CONTROLLERS[0]] * len(CASES)
    assert all(r[1].best and not r[2].best and not r[3].best for r in t.rows)
    hover, wind = t.rows
    assert not hover[2].bad and wind[2].bad  # PID diverged in wind-x4 (sample 0)
    expected = 1e3 * np.median(_rmse(results, "hover-x4", "ifc"))
    assert hover[3].value == pytest.approx(expected)


def test_verdict_ratio_is_paired_against_the_reference(results: Path, tmp_path: Path) -> None:
    data = load(results)
    assert reference_controller(data) == CONTROLLERS[0]  # default: the first controller
    rows = {h.controller: h for h in headline(data, "hover-x4")}
    ratio = _rmse(results, "hover-x4", "ifc") / _rmse(results, "hover-x4", CONTROLLERS[0])
    assert rows["ifc"].ratio == pytest.approx(float(np.median(ratio)))
    assert rows["ifc"].win_rate == 0.0 and rows[CONTROLLERS[0]].ratio == pytest.approx(1.0)
    assert rows["ifc"].ratio_lo <= rows["ifc"].ratio <= rows["ifc"].ratio_hi
    # the declared reference (report.reference_controller in the manifest) is used instead
    other = _copy(results, tmp_path / "ref")
    manifest = RunDir(other).manifest
    manifest["report"] = {"reference_controller": "ifc"}
    write_json(other / "manifest.json", manifest)
    data = load(other)
    assert reference_controller(data) == "ifc"
    rows = {h.controller: h for h in headline(data, "hover-x4")}
    assert rows[CONTROLLERS[0]].ratio == pytest.approx(float(np.median(1.0 / ratio)))
    assert rows[CONTROLLERS[0]].win_rate == 1.0
    t = case_table(data, "hover-x4")
    assert "RMSE / ifc [-]" in [c.header for c in t.columns]


def test_ranking_lines_name_the_winner_and_the_moves(results: Path) -> None:
    lines = dict(ranking_lines(load(results)))
    assert list(lines) == list(CASES)
    assert lines["hover-x4"].startswith(f"{CONTROLLERS[0]} wins (")
    # the PID diverged once in wind-x4: it falls behind ifc (fewest divergences first)
    assert f"{PID} 2nd -> 3rd" in lines["wind-x4"] and "ifc 3rd -> 2nd" in lines["wind-x4"]
    assert f"diverged: {PID} (1/2)" in lines["wind-x4"]


def test_column_format_is_one_format_per_column() -> None:
    assert column_format([0.628, 48.079, 1.12]) == ".3f"
    assert column_format([2809.4, 4758.1]) == ".0f"
    assert column_format([5.05e-11, 3.4e-11]) == ".2e"
    assert column_format([0.5, 2e5]) == ".2e"  # more than five decades: scientific for all
    t = Table.build(
        "t",
        [Column("name", numeric=False), Column("e", "m", cost=True), Column("s", "%", cost=True)],
        [["a", 0.0123, 1.0], ["b", 1.5, 1.0], ["c", math.nan, 1.0]],
    )
    assert [r[1].text for r in t.rows] == ["0.0123", "1.5000", "n/a"]
    assert [r[1].best for r in t.rows] == [True, False, False]
    assert not any(r[2].best for r in t.rows)  # every row equal: nothing is "best"
    assert t.columns[1].header == "e [m]"


def test_metric_table_marks_best_and_divergence(tmp_path: Path) -> None:
    single = load(make_results(tmp_path / "single", samples=1))
    t = metric_table(single, "wind-x4")
    assert [r[0].text for r in t.rows] == list(CONTROLLERS)
    pid = t.rows[1]
    assert pid[-1].text == "DIVERGED at 3.21 s" and pid[-1].bad
    assert all(c.text == "DIVERGED" and c.bad for c in pid[1:-1])  # every metric NaN
    headers = [c.header for c in t.columns]
    assert "RMSE [mm]" in headers and "torque variation [N m]" in headers
    assert "u_z variation [N]" in headers and "ISE [m² s]" in headers
    # controller 0 has the lowest cost in every column but the torque variation, where every
    # controller has the same value (then nothing is marked)
    torque = headers.index("torque variation [N m]")
    assert all(c.best for j, c in enumerate(t.rows[0][1:-1], start=1) if j != torque)
    assert not any(r[torque].best for r in t.rows)
    assert not any(c.best for c in pid)


# ---- HTML ----------------------------------------------------------------------------------------


def test_html_escapes_user_strings_and_is_self_contained(html_report: Path) -> None:
    text = html_report.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert EVIL not in text
    # one script: the table sorter, nothing from the results folder
    assert text.lower().count("<script") == 1
    assert f"<script>\n{SORT_SCRIPT}\n</script>" in text
    assert "<link" not in text and "<img" not in text and "@import" not in text
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", text)
    assert not re.search(r"url\(\s*['\"]?(https?:|//)", text)
    assert "fetch(" not in text and "XMLHttpRequest" not in text
    assert "1 of 2 DIVERGED (at 3.21 s)" in text
    assert 'class="num best"' in text and "<strong>" in text
    assert "2026-12-14T10:00:00+00:00" in text  # manifest time, never the current time
    # the verdict comes before the cases and the appendix with the scenario text
    assert text.index('id="verdict"') < text.index('id="cases"') < text.index('id="appendix"')
    assert text.index('id="appendix"') < text.index("Scenario file demo.yaml")


def test_html_svg_ids_unique_and_resolved(html_report: Path) -> None:
    text = html_report.read_text(encoding="utf-8")
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids))
    refs = set(re.findall(r"url\(#([^)]+)\)", text)) | set(re.findall(r'href="#([^"]+)"', text))
    assert refs <= set(ids)
    # one drawing per distinct layout (both cases fly the same quad), the headline metrics,
    # four time-history figures per case, one Monte Carlo figure per case
    n_fig = 1 + 1 + 4 * len(CASES) + len(CASES)
    assert text.count("<svg ") == n_fig
    # every case is collapsible, with its figures inside
    assert text.count('<details class="case" id="case-') == len(CASES)


def test_html_figures_are_compact_vectors(html_report: Path) -> None:
    text = html_report.read_text(encoding="utf-8")
    paths = re.findall(r'<path\b[^>]*\bd="([^"]*)"', text)
    assert len(paths) > 200
    numbers = [n for d in paths for n in re.findall(r"[\d.]+", d)]
    assert max(len(n.partition(".")[2]) for n in numbers) <= PATH_DECIMALS
    assert sum("l" in d for d in paths) > 0.8 * len(paths)  # relative polylines
    places = re.findall(r'\s(?:x|y|width|height)="-?[\d]*\.?(\d*)"', text)
    assert places and max(len(p) for p in places) <= ATTR_DECIMALS
    # a bound per case (its four time-history figures, its Monte Carlo figure, its table)
    # over the page's fixed part; matplotlib's plain SVG of the same figures is twice as big,
    # and one <use> per tick mark and one path per grid line and spine (before the furniture
    # of each axis was merged) makes 226 kB of this page
    assert len(text.encode()) < 60_000 + 75_000 * len(CASES)


def test_reports_are_byte_identical(
    results: Path, html_report: Path, pdf_report: Path, tmp_path: Path
) -> None:
    again = write_html(RunDir(results), tmp_path / "again.html")
    assert again.read_bytes() == html_report.read_bytes()
    pdf = write_pdf(RunDir(results), tmp_path / "again.pdf")
    assert pdf.read_bytes() == pdf_report.read_bytes()
    assert b"CreationDate" not in pdf.read_bytes()


class _Dom(HTMLParser):
    """Tags of interest in a dumped DOM: svg/img/image elements, tables, scripts, and the text
    of the element with id "sort-result"."""

    def __init__(self) -> None:
        super().__init__()
        self.shapes: list[tuple[str, dict[str, str | None]]] = []
        self.tables: list[dict[str, str | None]] = []
        self.scripts = 0
        self.result = ""
        self._in_result = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag in ("svg", "img", "image", "canvas"):
            self.shapes.append((tag, a))
        elif tag == "table":
            self.tables.append(a)
        elif tag == "script":
            self.scripts += 1
        self._in_result = a.get("id") == "sort-result"

    def handle_data(self, data: str) -> None:
        if self._in_result:
            self.result += data


def _size(value: str | None) -> float:
    m = re.match(r"\s*([0-9.]+)", value or "")
    return float(m.group(1)) if m else 0.0


def _has_size(attrs: dict[str, str | None]) -> bool:
    if _size(attrs.get("width")) > 0 and _size(attrs.get("height")) > 0:
        return True
    box = (attrs.get("viewbox") or "").split()
    return len(box) == 4 and float(box[2]) > 0 and float(box[3]) > 0


_CHROMIUM_NOISE = re.compile(
    r"dbus|bus\.cc|object_proxy|bluez|vaapi|gpu|sandbox_linux|"
    r"idle_linux|property\.cc|unexpected operator"
)


def _chromium(exe: str, tmp: Path, *args: str) -> subprocess.CompletedProcess[str]:
    user_dir = tmp / f"profile-{len(list(tmp.glob('profile-*')))}"
    cmd = [
        exe,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={user_dir}",
        "--enable-logging=stderr",
        "--v=0",
        *args,
    ]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)


def _page_errors(stderr: str) -> list[str]:
    bad = []
    for line in stderr.splitlines():
        if (
            "Uncaught" in line
            or "ERROR:CONSOLE" in line
            or "net::ERR" in line
            or ("CONSOLE" in line and "rror" in line)
        ):
            bad.append(line)
        elif ":ERROR:" in line and not _CHROMIUM_NOISE.search(line):
            bad.append(line)
    return bad


def test_html_renders_in_headless_chromium(
    chromium: str, html_report: Path, tmp_path: Path
) -> None:
    exe = chromium
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "report-screenshot.png"
    shot.unlink(missing_ok=True)
    shutil.copy(html_report, ARTIFACTS / "report.html")
    url = html_report.resolve().as_uri()
    run = _chromium(exe, tmp_path, f"--screenshot={shot}", "--window-size=1280,4000", url)
    assert run.returncode == 0, run.stderr[-3000:]
    assert not _page_errors(run.stderr), _page_errors(run.stderr)
    data = shot.read_bytes()
    assert len(data) > 10_000 and data[:8] == b"\x89PNG\r\n\x1a\n"
    assert struct.unpack(">II", data[16:24]) == (1280, 4000)

    dom = _chromium(exe, tmp_path, "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-3000:]
    assert not _page_errors(dom.stderr), _page_errors(dom.stderr)
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in dom.stdout
    parser = _Dom()
    parser.feed(dom.stdout)
    # the verdict table is the first table of the page; the only script is the sorter
    assert "verdict" in (parser.tables[0].get("class") or "").split()
    assert parser.scripts == 1
    svgs = [a for tag, a in parser.shapes if tag == "svg"]
    assert len(svgs) == html_report.read_text(encoding="utf-8").count("<svg ")
    assert all(_has_size(a) for _, a in parser.shapes)
    # no figure is a raster: no <img>, no <canvas>, no <image> inside an SVG
    assert {tag for tag, _ in parser.shapes} == {"svg"}


_CLICKS = """
<script>
(function () {
  var t = document.querySelector("table.verdict-case");
  var heads = t.tHead.rows[0].cells;
  var order = function () {
    return Array.prototype.map.call(t.tBodies[0].rows, function (r) {
      return r.cells[0].textContent; });
  };
  var out = [order()];
  heads[0].click(); out.push(order());
  heads[1].click(); out.push(order());
  heads[1].click(); out.push(order());
  out.push([heads[1].getAttribute("aria-sort")]);
  var pre = document.createElement("pre");
  pre.id = "sort-result";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
})();
</script>
"""


def test_clicking_a_header_sorts_the_rows_in_chromium(
    chromium: str, html_report: Path, tmp_path: Path
) -> None:
    """The report's own sort script in real Chromium, driven by click events (a copy of the
    report with a few lines appended that click headers and write the row order)."""
    page = tmp_path / "clicks.html"
    page.write_text(
        html_report.read_text(encoding="utf-8").replace("</body>", _CLICKS + "</body>"),
        encoding="utf-8",
    )
    dom = _chromium(chromium, tmp_path, "--dump-dom", page.resolve().as_uri())
    assert dom.returncode == 0, dom.stderr[-3000:]
    assert not _page_errors(dom.stderr), _page_errors(dom.stderr)
    parser = _Dom()
    parser.feed(dom.stdout)
    start, by_name, rmse_up, rmse_down, state = json.loads(parser.result)
    assert start == list(CONTROLLERS)  # manifest order
    assert by_name == sorted(CONTROLLERS)  # text column: alphabetical
    # numeric column (RMSE grows with the controller index in the synthetic data)
    assert rmse_up == list(CONTROLLERS) and rmse_down == list(CONTROLLERS)[::-1]
    assert state == ["descending"]


# ---- PDF -----------------------------------------------------------------------------------------


def test_pdf_path_coordinates_have_the_chosen_decimals(pdf_report: Path) -> None:
    from pypdf import PdfReader

    from mfcbench.report.pdf import PDF_PATH_DECIMALS

    ops = []
    for page in PdfReader(pdf_report).pages:
        text = page.get_contents().get_data().decode("latin-1")  # type: ignore[union-attr]
        ops += re.findall(r"^((?:-?[\d.]+ )+)[mlc]$", text, re.MULTILINE)
    assert len(ops) > 1000  # the curves of the figures
    places = [len(n.partition(".")[2]) for op in ops for n in op.split()]
    assert max(places) <= PDF_PATH_DECIMALS


def test_pdf_outline_follows_folder_content(results: Path, tmp_path: Path) -> None:
    titles = [t for t, _ in pdf_outline(load(results)).sections]
    assert titles[0] == "Verdict"
    assert titles[1:3] == ["All metrics", "Headline metrics"]
    assert [t for t in titles if t.startswith("Case ")] == [f"Case {c}" for c in CASES]
    assert "Monte Carlo" in titles and titles[-1] == "Appendix: scenario and versions"
    single = make_results(tmp_path / "single", samples=1, diverged={})
    assert "Monte Carlo" not in [t for t, _ in pdf_outline(load(single)).sections]
    no_hist = _copy(results, tmp_path / "nohist")
    shutil.rmtree(no_hist / "histories")
    out = pdf_outline(load(no_hist))
    assert not [t for t, _ in out.sections if t.startswith("Case ")]
    assert expected_pdf_pages(no_hist) == len(out.pages) < expected_pdf_pages(results)
    pages = [p for _, p in pdf_outline(load(results)).sections]
    assert pages == sorted(pages) and pages[0] == 0


def test_pdf_fonts_page_size_and_outline(
    poppler: tuple[str, str], results: Path, pdf_report: Path
) -> None:
    pdfinfo, pdffonts = poppler
    fonts = subprocess.run(
        [pdffonts, str(pdf_report)], capture_output=True, text=True, timeout=60, check=True
    ).stdout.splitlines()[2:]
    assert fonts and not [f for f in fonts if "Type 3" in f]
    assert all("TrueType" in f and " yes " in f for f in fonts)  # embedded TrueType
    n = expected_pdf_pages(RunDir(results))
    info = subprocess.run(
        [pdfinfo, "-f", "1", "-l", str(n), str(pdf_report)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout
    sizes = re.findall(r"Page\s+\d+\s+size:\s+([\d.]+ x [\d.]+)", info)
    assert len(sizes) == n and set(sizes) == {"595.44 x 841.68"}  # A4 portrait, every page
    from pypdf import PdfReader

    reader = PdfReader(pdf_report)
    outline = [(o.title, reader.get_destination_page_number(o)) for o in reader.outline]
    assert outline == pdf_outline(load(results)).sections


def test_pdf_pages_render_with_pdftoppm(
    pdftoppm: str, results: Path, pdf_report: Path, tmp_path: Path
) -> None:
    exe = pdftoppm
    ARTIFACTS.mkdir(exist_ok=True)
    shutil.copy(pdf_report, ARTIFACTS / "report.pdf")
    run = subprocess.run(
        [exe, "-r", "30", "-png", str(pdf_report), str(tmp_path / "page")],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    pages = sorted(tmp_path.glob("page*.png"))
    assert len(pages) == expected_pdf_pages(RunDir(results))
    for p in pages:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        w, h = struct.unpack(">II", data[16:24])
        assert (w, h) == (249, 351) and len(data) > 500  # A4 portrait at 30 dpi


# ---- figures -------------------------------------------------------------------------------------


def test_envelope_keeps_every_pixel_column_extremes() -> None:
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 10.0, 100_001)
    y = np.sin(t) + 0.1 * rng.standard_normal(t.size)
    y[54_321] = 7.0
    y[100] = np.nan
    n_px = 700
    te, ye = envelope(t, y, n_px)
    assert len(te) <= 2 * n_px + 2 and np.all(np.diff(te) > 0)
    assert ye.max() == 7.0 and np.isfinite(ye).all()
    assert te[0] == 0.0 and te[-1] == 10.0
    # every pixel column keeps its minimum and its maximum
    ok = np.isfinite(y)
    col = np.minimum((t[ok] / 10.0 * n_px).astype(int), n_px - 1)
    col_e = np.minimum((te / 10.0 * n_px).astype(int), n_px - 1)
    for c in (0, 17, 388, n_px - 1):
        assert ye[col_e == c].min() == y[ok][col == c].min()
        assert ye[col_e == c].max() == y[ok][col == c].max()
    short_t, short_y = envelope(t[:150], y[:150], n_px)
    assert len(short_t) == len(short_y) == 149  # short series: only the NaN is dropped


def test_airframe_figure_coaxial_and_empty() -> None:
    rotors = [[0.2, 0.0, 1], [0.0, 0.2, -1], [-0.2, 0.0, 1], [0.0, -0.2, -1]]
    coax = rotors + [[x, y, -s] for x, y, s in rotors]
    with render_context():
        fig = airframe_figure({"rotors": coax}, "X8 coaxial")
        labels = {t.get_text() for t in fig.axes[0].texts}
        assert {"1/5", "2/6", "3/7", "4/8"} <= labels
        empty = airframe_figure({}, f"none {EVIL}")
        assert "no rotor geometry" in " ".join(t.get_text() for t in empty.axes[0].texts)
