"""The command line as a user expects it: table forms and CSV cells, compare's tolerances and
scenario identity, `report` picking the newest run, option choices in --help, progress words."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from mfcbench.cli import app
from mfcbench.run.results import METRIC_COLUMNS, write_metrics_csv

from .conftest_report import CONTROLLERS, make_results

ROOT = Path(__file__).resolve().parents[1]
MC = ROOT / "tests" / "data" / "mc.yaml"


def cli(*args: str | Path) -> tuple[int, str, str]:
    res = CliRunner().invoke(app, [str(a) for a in args])
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise AssertionError(f"unhandled {type(res.exception).__name__}: {res.exception}")
    return res.exit_code, res.stdout, res.stderr


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_results(tmp_path_factory.mktemp("cli") / "run")


def test_table_metrics_repeated_and_comma_forms_agree(results: Path) -> None:
    code, repeated, _ = cli("table", results, "--metrics", "pos3d.ise", "--metrics", "psi.ise")
    assert code == 0
    code, comma, _ = cli("table", results, "--metrics", "pos3d.ise,psi.ise")
    assert code == 0 and comma == repeated
    assert repeated.splitlines()[0].split("|")[5:7] == [" pos3d.ise ", " psi.ise "]


def test_readme_table_command_is_the_real_form() -> None:
    readme = (ROOT / "README.md").read_text()
    assert "--metrics pos3d.ise,run.energy_j" in readme
    assert "--metrics pos3d.ise ...]" not in readme


def test_csv_cells_cannot_become_formulas(tmp_path: Path) -> None:
    """OWASP CSV injection: text cells starting with = + - @ tab or CR get a leading quote."""
    names = ("=HYPERLINK(1)", "+SUM(1)", "-cmd", "@A1", "\tTAB", "plain")
    run = make_results(tmp_path / "r", controllers=names, cases=("=case",), diverged={})
    code, out, _ = cli("table", run, "--format", "csv", "--metrics", "pos3d.ise")
    assert code == 0
    table = pd.read_csv(pd.io.common.StringIO(out), keep_default_na=False)
    assert list(table["controller"]) == [
        "'=HYPERLINK(1)",
        "'+SUM(1)",
        "'-cmd",
        "'@A1",
        "'\tTAB",
        "plain",
    ]
    assert set(table["case"]) == {"'=case"}
    assert (table["pos3d.ise"] > 0).all()  # numbers untouched
    md = cli("table", run, "--metrics", "pos3d.ise")[1]
    assert "| =HYPERLINK(1) |" in md  # only CSV is for spreadsheets


def _set(run: Path, controller: str, name: str, value: float) -> None:
    m = pd.read_csv(run / "metrics.csv", keep_default_na=False, na_values={"value": [""]})
    sel = (m["controller"] == controller) & (m["channel"] + "." + m["metric"] == name)
    m.loc[sel, "value"] = value
    write_metrics_csv(run / "metrics.csv", m[METRIC_COLUMNS])


def test_compare_scales_the_absolute_tolerance_per_metric(tmp_path: Path) -> None:
    """psi.ise of 3.5e-11 in one controller beside 1e-3 in another: doubling the tiny one is
    round-off at the metric's scale (same); with scale_tol 0 it is judged relatively (worse)."""
    base = make_results(tmp_path / "base", diverged={})
    cand = make_results(tmp_path / "cand", diverged={})
    ctrls = ("mfc-smc", "ifc")
    for run, tiny in ((base, 3.5e-11), (cand, 7e-11)):
        _set(run, ctrls[0], "psi.ise", 1e-3)
        _set(run, CONTROLLERS[1], "psi.ise", 5e-4)
        _set(run, ctrls[1], "psi.ise", tiny)
    code, out, _ = cli("compare", base, cand, "--format", "json")
    doc = json.loads(out)
    assert code == 0 and doc["counts"]["worse"] == 0
    assert doc["scales"]["psi.ise"] == pytest.approx(1e-3)
    code, out, _ = cli("compare", base, cand, "--scale-tol", "0", "--format", "json")
    worse = [r for r in json.loads(out)["rows"] if r["status"] == "worse"]
    assert code == 1 and {(r["controller"], r["metric"]) for r in worse} == {("ifc", "psi.ise")}
    _set(cand, ctrls[0], "psi.ise", 1.2e-3)  # +20 % where the metric matters: still caught
    assert cli("compare", base, cand)[0] == 1


@pytest.fixture(scope="module")
def real_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("real") / "run"
    code, _, err = cli("run", MC, "--out", out, "--samples", "1", "--executor", "serial")
    assert code == 0, err
    return out


def test_compare_ignores_a_comment_edit_but_not_a_value_edit(
    real_run: Path, tmp_path: Path
) -> None:
    edited = tmp_path / "edited"
    shutil.copytree(real_run, edited)
    man = json.loads((edited / "manifest.json").read_text())
    text = "# a comment added later\n" + man["scenario"]["text"].replace("seed: 7", "seed:   7")
    man["scenario"].update(text=text, sha256="f" * 64)
    (edited / "manifest.json").write_text(json.dumps(man))
    code, out, err = cli("compare", real_run, edited)
    assert code == 0 and "No regression" in out, err
    man["scenario"]["text"] = text.replace("duration_s: 3.0", "duration_s: 2.0")
    (edited / "manifest.json").write_text(json.dumps(man))
    code, _, err = cli("compare", real_run, edited)
    assert code == 2 and "scenario differs" in err


def test_report_without_run_dir_takes_the_newest_manifest(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Folder names sort the other way round: only the manifests' creation time tells."""
    root = tmp_path / "results"
    for name, stamp in (
        ("zzz-old", "2026-01-01T00:00:00+00:00"),
        ("aaa-new", "2026-12-01T00:00:00+00:00"),
    ):
        run = make_results(root / name)
        man = json.loads((run / "manifest.json").read_text())
        man["created_utc"] = stamp
        (run / "manifest.json").write_text(json.dumps(man))
    (root / "zzz-broken").mkdir()
    (root / "zzz-broken" / "manifest.json").write_text("[")
    (root / "zzz-broken" / "metrics.csv").write_text("")
    monkeypatch.chdir(tmp_path)
    from mfcbench.run import latest_run

    assert latest_run() == Path("results") / "aaa-new"
    code, _, err = cli("report")
    assert code == 0, err
    assert (root / "aaa-new" / "report.html").exists()
    assert not (root / "zzz-old" / "report.html").exists()


def test_report_of_a_manifest_with_a_deeply_nested_scenario_text(tmp_path: Path) -> None:
    """The report quotes the scenario text; nesting too deep for YAML is shown, not parsed."""
    run = make_results(tmp_path / "r", text="a: " + "[" * 2000 + "]" * 2000 + "\n")
    code, _, err = cli("report", run, "-o", tmp_path / "r.html")
    assert code == 0, err
    assert (tmp_path / "r.html").stat().st_size > 10_000


def test_option_choices_are_listed_in_help() -> None:
    """click renders a choice as <a|b|c> (and completes it); free text would show <text>."""
    for command, choices in (
        ("run", "<auto|serial|threads|process|dask>"),
        ("table", "<md|csv|json>"),
        ("report", "<html|pdf>"),
        ("compare", "<md|json>"),
    ):
        # rich sizes the help panel from COLUMNS (80 by default: a long choice would wrap)
        wide = CliRunner().invoke(
            app, [command, "--help"], terminal_width=200, env={"COLUMNS": "200"}
        )
        assert choices in wide.stdout, wide.stdout
    assert "--allow-large" in cli("run", "--help")[1]


def test_progress_says_compiling_until_the_first_batch(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """No kernel in numba's cache: the first phase is named, and it says that it happens once."""
    import mfcbench.sim.warmup as warmup

    monkeypatch.setattr(warmup, "kernels_cached", lambda spec=None: False)
    code, _, err = cli("run", MC, "--out", tmp_path / "r", "--samples", "1", "--executor", "serial")
    assert code == 0
    assert "compiling kernels (first run on this machine, cached afterwards)" in err


def test_kernels_cached_reads_numba_index(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The hint follows numba's indexes of the loop kernels: present after a warm-up, absent when
    the staged loop's, or the vectorised loop's kernel of a block, is not in the index (its
    index elsewhere and empty), although the other closure kernels share that index file."""
    from mfcbench.scenario import build_spec, load_scenario, plan_tasks
    from mfcbench.sim.layout import VECTOR_BLOCK
    from mfcbench.sim.loop import fly_kernel
    from mfcbench.sim.vector_loop import _kernel, spec_variant
    from mfcbench.sim.warmup import _variants, kernels_cached, warm_up

    scenario = load_scenario(MC)
    spec = build_spec(scenario, plan_tasks(scenario)[0])
    warm_up(spec)
    assert kernels_cached(spec)
    fly_run = fly_kernel(*_variants([spec])[0][0])
    with monkeypatch.context() as m:
        m.setattr(fly_run._cache._cache_file, "_index_path", str(tmp_path / "none.nbi"))
        assert not kernels_cached(spec)
    assert kernels_cached(spec)
    kernel = _kernel(spec.plant.airframe.n_rotors, VECTOR_BLOCK, *spec_variant(spec))
    monkeypatch.setattr(kernel._cache._cache_file, "_index_path", str(tmp_path / "none.nbi"))
    assert not kernels_cached(spec)


def test_warm_up_compiles_the_scenarios_kernels_once(tmp_path: Path) -> None:
    """`mfcbench warm-up FILE` names the kernels of the file's runs (one case of an X4 with
    ideal sensing: the staged loop's and the vectorised loop's variants without the sensor and
    oracle stages), leaves them in the cache; a missing file is a one-line error, exit 2."""
    from mfcbench.scenario import build_spec, load_scenario, plan_tasks
    from mfcbench.sim.warmup import kernels_cached

    code, out, err = cli("warm-up", MC)
    assert code == 0, err
    lines = out.splitlines()
    assert len(lines) == 2, out
    assert lines[0].endswith(
        ": staged loop (ideal sensing); vectorised loop (4 rotors, ideal sensing)"
    )
    assert lines[1].startswith("1 warm-up(s), ")
    scenario = load_scenario(MC)
    assert kernels_cached([build_spec(scenario, t) for t in plan_tasks(scenario)])
    code, out, _ = cli("warm-up", MC)  # the second time: from the cache
    assert code == 0 and out.startswith("loaded from the cache in "), out
    code, out, err = cli("warm-up", tmp_path / "none.yaml")
    assert code == 2 and out == ""
    assert err.startswith("error: ") and "none.yaml" in err and len(err.splitlines()) == 1, err


def test_the_runner_warms_up_every_cases_kernels_before_workers_start(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Before local worker processes start, the runner compiles the kernels of every case, not
    only of the first run's: a case with realistic sensors and an EKF flies other kernel
    variants than one with ideal sensing, which each worker would otherwise compile. Sets
    already in the cache are skipped (recorded here, nothing compiled)."""
    import mfcbench.sim.warmup as warmup
    from mfcbench.run.runner import _compile_here
    from mfcbench.run.warm import DEFAULT_WARM_UP
    from mfcbench.scenario import loads_scenario

    scenario = loads_scenario(DEFAULT_WARM_UP, "<warm-up>")  # an ideal and an EKF case
    compiled: list[list[str]] = []
    cached: set[str] = set()
    monkeypatch.setattr(
        warmup, "kernels_cached", lambda spec=None: set(warmup.kernel_names(spec)) <= cached
    )
    monkeypatch.setattr(
        warmup, "warm_up", lambda specs: compiled.append(warmup.kernel_names(specs))
    )
    _compile_here(scenario)
    names = {n for batch in compiled for n in batch}
    assert any("ideal sensing" in n for n in names)
    assert any("sensors + filter" in n for n in names)
    assert any(n.startswith("staged loop") for n in names)
    assert any(n.startswith("vectorised loop") for n in names)
    cached.update(names)
    compiled.clear()
    _compile_here(scenario)
    assert compiled == []


def test_module_entry_point_runs() -> None:
    res = subprocess.run(
        [sys.executable, "-m", "mfcbench.cli", "--version"], capture_output=True, text=True
    )
    assert res.returncode == 0 and res.stdout.startswith("mfcbench ")


def test_in_process_commands_leave_the_garbage_collector_alone(tmp_path: Path) -> None:
    """Only the program itself (console script, python -m) keeps the collector off its
    start-up objects: a caller of the app in its own process (CliRunner here, a notebook)
    keeps its collector on and nothing of it frozen."""
    import gc

    frozen = gc.get_freeze_count()
    assert cli("airframes")[0] == 0
    assert cli("run", MC, "--out", tmp_path / "r", "--samples", "1")[0] == 0
    assert gc.isenabled()
    assert gc.get_freeze_count() == frozen
