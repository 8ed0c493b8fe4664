"""Reports of a results folder: tables, comparison, HTML (real headless Chromium), PDF."""

from __future__ import annotations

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
    write_html,
    write_pdf,
)
from mfcbench.report.content import metric_table, text_pages
from mfcbench.report.data import load
from mfcbench.report.figures import airframe_figure, decimate, render_context
from mfcbench.report.tables import confidence_table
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


# ---- HTML ----------------------------------------------------------------------------------------


def test_html_escapes_user_strings_and_is_self_contained(html_report: Path) -> None:
    text = html_report.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert "<script" not in text.lower()
    assert EVIL not in text
    assert "<link" not in text and "<img" not in text and "@import" not in text
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//)""", text)
    assert not re.search(r"url\(\s*['\"]?(https?:|//)", text)
    assert "DIVERGED at 3.21 s" in text or "1 of 2 DIVERGED (at 3.21 s)" in text
    assert 'class="num best"' in text and "<strong>" in text
    assert "Monte Carlo" in text and "95 % CI" in text
    assert "2026-12-14T10:00:00+00:00" in text  # manifest time, never the current time


def test_html_svg_ids_unique_and_resolved(html_report: Path) -> None:
    text = html_report.read_text(encoding="utf-8")
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids))
    refs = set(re.findall(r"url\(#([^)]+)\)", text)) | set(re.findall(r'href="#([^"]+)"', text))
    assert refs <= set(ids)
    # one drawing per distinct layout (both cases fly the same quad), bars, cases, MC boxes
    n_fig = 1 + 1 + 6 * len(CASES) + len(CASES)
    assert text.count("<svg ") == n_fig


def test_reports_are_byte_identical(
    results: Path, html_report: Path, pdf_report: Path, tmp_path: Path
) -> None:
    again = write_html(RunDir(results), tmp_path / "again.html")
    assert again.read_bytes() == html_report.read_bytes()
    pdf = write_pdf(RunDir(results), tmp_path / "again.pdf")
    assert pdf.read_bytes() == pdf_report.read_bytes()
    assert b"CreationDate" not in pdf.read_bytes()


class _DomShapes(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.shapes: list[tuple[str, dict[str, str | None]]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag in ("svg", "img"):
            self.shapes.append((tag, dict(attrs)))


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
    parser = _DomShapes()
    parser.feed(dom.stdout)
    svgs = [a for tag, a in parser.shapes if tag == "svg"]
    assert len(svgs) == html_report.read_text(encoding="utf-8").count("<svg ")
    assert all(_has_size(a) for _, a in parser.shapes)


def test_metric_table_marks_best_and_divergence(tmp_path: Path) -> None:
    single = load(make_results(tmp_path / "single", samples=1))
    t = metric_table(single, "wind-x4")
    assert [r[0] for r in t.rows] == list(CONTROLLERS)
    pid = t.rows[1]
    assert pid[-1] == "DIVERGED at 3.21 s"
    assert pid[1:-1] == ["DIVERGED"] * (len(t.header) - 2)  # every metric NaN: flagged
    assert (1, len(t.header) - 1) in t.diverged and (1, 1) in t.diverged
    # controller 0 has the lowest cost everywhere in the synthetic data
    assert {(0, j) for j in range(1, len(t.header) - 1)} <= t.best
    assert not any(i == 1 for i, _ in t.best)


# ---- PDF -----------------------------------------------------------------------------------------


def test_expected_pdf_pages_follows_folder_content(results: Path, tmp_path: Path) -> None:
    text = len(text_pages(load(results)))
    n = len(CASES)
    layouts = 1  # both cases fly the same quadrotor: drawn once
    assert expected_pdf_pages(RunDir(results)) == text + n + layouts + 1 + 6 * n + 2 * n
    single = make_results(tmp_path / "single", samples=1, diverged={})
    assert expected_pdf_pages(single) == text + n + layouts + 1 + 6 * n
    no_hist = _copy(results, tmp_path / "nohist")
    shutil.rmtree(no_hist / "histories")
    assert expected_pdf_pages(no_hist) == text + n + layouts + 1 + 2 * n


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
        assert w > 0 and h > 0 and len(data) > 500


# ---- figures -------------------------------------------------------------------------------------


def test_decimate_keeps_peaks_and_bounds_points() -> None:
    t = np.linspace(0.0, 10.0, 100_001)
    y = np.sin(t)
    y[54_321] = 7.0
    y[100] = np.nan
    td, yd = decimate(t, y, 2000)
    assert len(td) <= 2000 + 60 and np.all(np.diff(td) > 0)
    assert yd.max() == 7.0 and np.isfinite(yd).all()
    assert td[0] == 0.0 and td[-1] == 10.0
    short_t, short_y = decimate(t[:150], y[:150])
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
