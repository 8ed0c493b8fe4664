"""The runner, its executors and results folder, and the CLI contracts."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from mfcbench.cli import app
from mfcbench.control.registry import installed_plugins
from mfcbench.run import RunDir, RunError, run_scenario
from mfcbench.run.executors import PROCESS_START_S, PY_SETUP_S, choose_executor
from mfcbench.run.ranking import ranked_rows, ranked_table
from mfcbench.run.results import METRIC_COLUMNS, write_json, write_metrics_csv
from mfcbench.scenario import build_spec, load_scenario, plan_tasks

ROOT = Path(__file__).resolve().parent.parent
MC = ROOT / "tests" / "data" / "mc.yaml"
CASES = sorted((ROOT / "tests" / "scenario_cases").glob("*.yaml"))
SHIPPED = sorted((ROOT / "scenarios").glob("*.yaml"))


def cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mfcbench", *args],
        capture_output=True,
        text=True,
        cwd=cwd or ROOT,
        timeout=600,
    )


def in_process(*args: str) -> subprocess.CompletedProcess[str]:
    """The command line in this process (typer's CliRunner): the exit code and the two streams
    of ``mfcbench ARGS`` without the start of a new interpreter (imports, kernel cache loads)."""
    res = CliRunner().invoke(app, list(args))
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise AssertionError(f"unhandled {type(res.exception).__name__}: {res.exception}")
    return subprocess.CompletedProcess(list(args), res.exit_code, res.stdout, res.stderr)


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("serial") / "run"
    run_scenario(MC, out=out, executor="serial")
    return out


def test_results_folder_layout(serial_run: Path) -> None:
    rd = RunDir(serial_run)
    man = rd.manifest
    assert man["schema_version"] == 1
    assert man["scenario"]["text"] == MC.read_text()
    assert len(man["scenario"]["sha256"]) == 64
    assert {"numpy", "numba", "python"} <= set(man["packages"])
    assert len(man["runs"]) == 16
    m = rd.metrics
    assert list(m.columns) == ["case", "controller", "sample", "channel", "metric", "value"]
    assert set(m["sample"]) == set(range(8))
    # histories only for the first output.history_samples samples
    stored = {r["run_id"] for r in man["runs"] if r["history"]}
    assert len(stored) == 2 * 2
    h = rd.history(sorted(stored)[0])
    assert {"t", "x", "x_ref", "u_z", "omega_4"} <= set(h.columns)
    assert not list(serial_run.glob("**/*.tmp"))
    assert not (serial_run / "run-state.json").exists()
    # what the reports need: the reference controller (default: the first) and, per case,
    # the speed limits and the reach of u_z = b sum Omega_i^2 (eq. 18) at those limits, for
    # the plant of the case's first run (sample 0, whose history is plotted)
    assert man["report"] == {"reference_controller": "PID"}
    scenario = load_scenario(MC)
    af = build_spec(scenario, plan_tasks(scenario)[0]).plant.airframe
    info = man["case_info"]["turbulent"]
    lim = info["limits"]
    assert lim["omega_max_rad_s"] == af.omega_max_rad_s
    assert lim["u_max"][0] == pytest.approx(4 * af.thrust_coeff * af.omega_max_rad_s**2)
    assert lim["u_min"][0] == pytest.approx(4 * af.thrust_coeff * af.omega_min_rad_s**2)
    assert lim["u_min"][1] < 0 < lim["u_max"][1]
    assert info["history_period_s"] == pytest.approx(0.02)


def test_samples_differ_and_controllers_share_the_disturbance(serial_run: Path) -> None:
    m = RunDir(serial_run).metrics
    ise = m[(m.channel == "pos3d") & (m.metric == "ise")]
    pid = ise[ise.controller == "PID"]["value"].to_numpy()
    assert np.unique(pid).size == 8  # every sample its own wind, noise and uncertainty
    seeds = pd.DataFrame(RunDir(serial_run).manifest["runs"]).groupby("sample")["seed"].nunique()
    assert (seeds == 1).all()  # common random numbers across controllers


@pytest.mark.parametrize("executor", ["threads", "process", "dask"])
def test_executors_give_identical_metrics(serial_run: Path, tmp_path: Path, executor: str) -> None:
    """The Dask case starts a real distributed.LocalCluster with 2 worker processes."""
    out = tmp_path / executor
    run_scenario(MC, out=out, executor=executor, workers=2, batch_size=3)  # type: ignore[arg-type]
    assert (out / "metrics.csv").read_bytes() == (serial_run / "metrics.csv").read_bytes()
    assert RunDir(out).manifest["executor"] == executor
    for hist in sorted((serial_run / "histories").glob("*.npz")):
        mine, theirs = np.load(out / "histories" / hist.name), np.load(hist)
        assert all(np.array_equal(mine[k], theirs[k]) for k in theirs.files), hist.name


def test_auto_executor_runs_threads_for_a_small_study(serial_run: Path, tmp_path: Path) -> None:
    """The default: threads in this process for a study of 16 runs on 2 workers, the same
    bytes as serial; worker processes only when their start-up is repaid (choose_executor)."""
    out = tmp_path / "auto"
    run_scenario(MC, out=out, workers=2)
    assert RunDir(out).manifest["executor"] == "threads"
    assert (out / "metrics.csv").read_bytes() == (serial_run / "metrics.csv").read_bytes()
    assert choose_executor(16, 1, 16 * 20_000) == "serial"
    assert choose_executor(1, 2, 20_000) == "serial"
    # the Monte Carlo study (600 runs of 20 s at 1 kHz): threads; 10,000 runs of 0.1 s: processes
    assert choose_executor(600, 2, 600 * 20_000) == "threads"
    assert choose_executor(10_000, 2, 10_000 * 100) == "process"
    assert choose_executor(10_000, 2, 10_000 * 1_000) == "threads"  # of 1 s: the kernel's work
    # the edge on 2 workers, Python-bound runs: P > S + P / 2 from P = 2 S on
    edge = 2 * PROCESS_START_S / PY_SETUP_S
    assert choose_executor(math.floor(edge) - 1, 2) == "threads"
    assert choose_executor(math.ceil(edge) + 1, 2) == "process"


def test_kill_and_resume_equals_uninterrupted(serial_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mfcbench",
            "run",
            str(MC),
            "--out",
            str(out),
            "--executor",
            "serial",
            "--batch-size",
            "1",
        ],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "MFCBENCH_BATCH_DELAY_S": "0.3"},
    )
    deadline = time.time() + 300
    while time.time() < deadline and len(list((out / "parts").glob("*.json"))) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    parts = len(list((out / "parts").glob("*.json")))
    assert 3 <= parts < 16, parts
    assert not (out / "manifest.json").exists()
    done = cli("run", str(MC), "--out", str(out), "--executor", "serial", "--resume")
    assert done.returncode == 0, done.stderr
    assert (out / "metrics.csv").read_bytes() == (serial_run / "metrics.csv").read_bytes()
    assert RunDir(out).manifest["timings"]["resumed"] is True


def test_resume_refuses_another_scenario(serial_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "other"
    out.mkdir()
    state = {"scenario_sha256": "0" * 64, "samples": 8, "seed": 7}
    (out / "run-state.json").write_text(json.dumps(state))
    with pytest.raises(RunError, match="another scenario"):
        run_scenario(MC, out=out, executor="serial", resume=True)
    with pytest.raises(RunError, match="not empty"):
        run_scenario(MC, out=serial_run, executor="serial")


@pytest.mark.parametrize("case", CASES, ids=[c.stem for c in CASES])
def test_malformed_scenarios_exit_2_with_one_line(case: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    res = in_process("run", str(case), "--out", str(out), "--executor", "serial")
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    assert lines[0].startswith(f"error: {case}:")
    expected = case.read_text().splitlines()[0].removeprefix("# expect: ")
    assert expected.split(" ")[0] in lines[0]  # line:col
    assert not out.exists()


def test_validate_and_schema_commands() -> None:
    res = in_process("validate", str(MC))
    assert (
        res.returncode == 0 and "runs: 1 case(s) x 2 controller(s) x 8 sample(s) = 16" in res.stdout
    )
    res = in_process("validate", "no/such/file.yaml")
    assert res.returncode == 2 and "cannot read" in res.stderr and "Traceback" not in res.stderr
    schema = json.loads(in_process("schema").stdout)
    assert "controllers" in schema["properties"]


@pytest.mark.parametrize("scenario", SHIPPED, ids=[s.stem for s in SHIPPED])
def test_every_shipped_scenario_validates_and_runs(scenario: Path, tmp_path: Path) -> None:
    """Each shipped study, one sample per case (the Monte Carlo size is the file's business).
    A study with a tuned file (`make tune` output, which `extends:` it and is what `make study`
    flies) is validated here and flown through its tuned file."""
    if scenario.stem.startswith("plugin-") and "se3" not in installed_plugins():
        pytest.skip("needs the example plug-in: pip install -e examples/mfcbench-se3")
    load_scenario(scenario)
    if scenario.with_name(f"{scenario.stem}-tuned.yaml").exists():
        return
    summary = run_scenario(scenario, out=tmp_path / "r", samples=1)
    m = summary.run_dir.metrics
    assert summary.n_runs > 0 and len(m) > 0
    runs = pd.DataFrame(summary.run_dir.manifest["runs"])
    assert len(runs) == summary.n_runs


def test_run_then_report_without_arguments(tmp_path: Path) -> None:
    """`mfcbench run FILE` writes results/<time>-<name>/; `mfcbench report` finds it."""
    res = cli("run", str(MC), "--samples", "1", "--executor", "serial", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "ranking by 3-D position ISE" in res.stdout
    runs = list((tmp_path / "results").iterdir())
    assert len(runs) == 1 and runs[0].name.endswith("runner-test-monte-carlo")
    rep = cli("report", cwd=tmp_path)
    assert rep.returncode == 0, rep.stderr
    assert (runs[0] / "report.html").stat().st_size > 10_000
    empty = tmp_path / "empty"
    empty.mkdir()
    none = cli("report", cwd=empty)
    assert none.returncode == 2 and "no complete run" in none.stderr


def test_table_and_compare_commands(serial_run: Path, tmp_path: Path) -> None:
    table = in_process("table", str(serial_run), "--format", "csv", "--metrics", "pos3d.ise")
    assert table.returncode == 0
    assert table.stdout.splitlines()[0].startswith("case,controller")
    same = in_process("compare", str(serial_run), str(serial_run))
    assert same.returncode == 0 and "No regression" in same.stdout
    other = tmp_path / "other"
    run_scenario(ROOT / "scenarios" / "example.yaml", out=other, executor="serial")
    diff = in_process("compare", str(serial_run), str(other))
    assert diff.returncode == 2
    assert len(diff.stderr.strip().splitlines()) == 1 and "scenario differs" in diff.stderr
    bad = in_process("compare", str(serial_run), str(tmp_path / "missing"))
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_airframes_command_lists_presets_and_shows_one() -> None:
    from mfcbench.airframe import PRESETS

    res = in_process("airframes")
    assert res.returncode == 0
    for name in PRESETS:
        assert name in res.stdout
    show = in_process("airframes", "--show", "H6", "--params", "firefly")
    assert show.returncode == 0
    assert "u_theta" in show.stdout and "rotor 6" in show.stdout
    bad = in_process("airframes", "--show", "X5")
    assert bad.returncode == 2 and bad.stderr.startswith("error: --show: unknown preset 'X5'")


@pytest.mark.parametrize(
    "part",
    [
        {"metrics": [0.1 + 0.2, -0.0, 1e-300, 12345678901234567.0, math.nan, math.inf, -1e22]},
        {
            "metrics": [1.0, -math.inf],
            "failure": 'plug-in "se3" at t = 0.5 s: step raised \u00e9\n\t',
        },
        {"metrics": []},
        {"metrics": [1, 2.5]},  # an int (a part read back): the json module's text
        {"metrics": [1.5], "failure": None},
        {"metrics": [1.5], "other": "x"},
        {"metrics": "no list"},
    ],
)
def test_a_part_is_written_as_the_json_module_writes_it(part: dict, tmp_path: Path) -> None:
    """Parts skip the json module's slow indenting encoder: the very text it writes."""
    write_json(tmp_path / "p.json", part)
    expected = json.dumps(part, indent=2, sort_keys=True, allow_nan=True) + "\n"
    assert (tmp_path / "p.json").read_text() == expected


def test_metrics_rows_written_in_the_bytes_pandas_writes(serial_run: Path, tmp_path: Path) -> None:
    """``run`` writes metrics.csv with the csv module; the bytes are those of pandas' writer,
    special values and quoting included, and the printed ranking is ranked_table's."""
    rows = [
        ("calm", "PID", 0, "pos3d", "ise", 0.1 + 0.2),
        ('a, "quoted" case', "SMC-MFC", 1, "run", "settling_s", math.inf),
        ("calm", "PID", 2, "x", "rmse", math.nan),
        ("calm", "PID", 3, "x", "min", -0.0),
        ("calm", "PID", 4, "x", "max", -1e-300),
        ("calm", "PID", 5, "x", "big", 12345678901234567.0),
        ("calm", "PID", 6, "x", "neg", -math.inf),
        ("x", "ise", 7, "calm", "PID", 1.5),  # a (case, controller) equal to (channel, metric)
        ("two\nlines", 'say "hi"', 8, "pos3d", "ise", 2.0),
        ('a, "quoted" case', "SMC-MFC", 9, "pos3d", "ise", 1e-7),
    ]
    write_metrics_csv(tmp_path / "rows.csv", rows)
    write_metrics_csv(tmp_path / "frame.csv", pd.DataFrame(rows, columns=METRIC_COLUMNS))
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "frame.csv").read_bytes()
    with open(tmp_path / "module.csv", "w", newline="") as fh:  # the csv module, row by row
        out = csv.writer(fh, lineterminator="\n")
        out.writerow(METRIC_COLUMNS)
        out.writerows((*r[:5], "" if r[5] != r[5] else f"{r[5]:.17g}") for r in rows)
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "module.csv").read_bytes()
    rd = RunDir(serial_run)
    m = rd.metrics
    frame_rows = list(m[METRIC_COLUMNS].itertuples(index=False, name=None))
    mine = ranked_rows(frame_rows, rd.manifest["cases"])
    theirs = ranked_table(rd)
    assert [(r.case, r.controller, r.rank) for r in mine] == list(
        theirs[["case", "controller", "rank"]].itertuples(index=False, name=None)
    )
    assert [r.ise for r in mine] == pytest.approx(theirs["ise"].tolist(), rel=1e-14)
    assert [r.diverged for r in mine] == theirs["diverged"].tolist()


def test_run_gives_the_same_results_on_either_closed_loop(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`mfcbench run` with every batch forced to the staged loop and to the vectorised one
    (MFCBENCH_LAYOUT): the same metrics.csv bytes and histories, on runs the vectorised loop
    takes (MC, shorter: noisy ideal measurement, uncertainty, turbulence); a bad value exits 2
    with one line."""
    text = MC.read_text()
    text = text.replace("duration_s: 3.0", "duration_s: 1.0").replace("samples: 8", "samples: 3")
    path = tmp_path / "quiet.yaml"
    path.write_text(text)
    from mfcbench.sim.vector_loop import vector_support

    scenario = load_scenario(path)
    assert all(vector_support(build_spec(scenario, t)) is None for t in plan_tasks(scenario))
    outs = {}
    for layout in ("staged", "vector"):
        monkeypatch.setenv("MFCBENCH_LAYOUT", layout)
        outs[layout] = tmp_path / layout
        res = in_process("run", str(path), "--out", str(outs[layout]), "--executor", "serial")
        assert res.returncode == 0, res.stderr
    a, b = outs["staged"], outs["vector"]
    assert (a / "metrics.csv").read_bytes() == (b / "metrics.csv").read_bytes()
    hists = sorted((a / "histories").glob("*.npz"))
    assert hists
    for hist in hists:
        mine, theirs = np.load(b / "histories" / hist.name), np.load(hist)
        assert all(np.array_equal(mine[k], theirs[k]) for k in theirs.files), hist.name
    monkeypatch.setenv("MFCBENCH_LAYOUT", "fast")
    res = in_process("run", str(path), "--out", str(tmp_path / "bad"), "--executor", "serial")
    assert res.returncode == 2
    assert "MFCBENCH_LAYOUT='fast'" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "bad").exists()
