"""A corpus of bad inputs and faults, each through the real command line (typer's CliRunner).

Every case must end with exit code 2, one line on stderr that starts with ``error:`` and names
the file, the field or the option and the reason, no traceback, and leave the file system as it
was: a folder that existed keeps every byte, a folder that did not exist is not created, no
temporary file is left. The scenario files are tests/data/bad/*.yaml (first line: ``# expect:
<part of the message>``); inputs that cannot live in a text file (NUL bytes, devices, FIFOs,
huge files) and the results-folder faults are built by the cases below.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mfcbench.cli import app
from mfcbench.run import run_scenario
from mfcbench.run.lock import FolderLock

from .conftest_report import make_results

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
MC = DATA / "mc.yaml"
BAD = sorted((DATA / "bad").glob("*.yaml"))


def snapshot(path: Path) -> dict[str, str]:
    """relative path -> sha256 of every file (and "dir" for folders) under ``path``."""
    if not path.exists():
        return {}
    if path.is_file():
        return {".": hashlib.sha256(path.read_bytes()).hexdigest()}
    out = {}
    for p in sorted(path.rglob("*")):
        rel = str(p.relative_to(path))
        if p.is_dir():
            out[rel] = "dir"
        elif p.is_file():
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
        else:
            out[rel] = "special"  # a FIFO: never read
    return out


def invoke(*args: str | Path) -> tuple[int, str, str]:
    res = CliRunner().invoke(app, [str(a) for a in args])
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise AssertionError(f"unhandled {type(res.exception).__name__}: {res.exception}")
    return res.exit_code, res.stdout, res.stderr


def assert_one_line_error(code: int, out: str, err: str, *expected: str) -> str:
    assert code == 2, (code, out, err)
    assert "Traceback" not in out + err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("error: "), lines[0]
    for part in expected:
        assert part in lines[0], (part, lines[0])
    return lines[0]


# --- scenario files -------------------------------------------------------------------------


def test_the_corpus_is_large_enough() -> None:
    n = len(BAD) + len(GENERATED) + len(FOLDER_FAULTS) + len(READ_FAULTS) + len(OPTION_FAULTS)
    assert n >= 60, n


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_scenario_file(path: Path, tmp_path: Path) -> None:
    expected = path.read_text().splitlines()[0].removeprefix("# expect: ")
    out = tmp_path / "out"
    for command in (["validate", path], ["run", path, "--out", out, "--executor", "serial"]):
        line = assert_one_line_error(*invoke(*command), expected)
        assert line.startswith(f"error: {path}"), line
    assert not out.exists()


def _deep(tmp: Path, levels: int, flow: bool) -> Path:
    if flow:
        text = "name: x\nx-deep: " + "[" * levels + "]" * levels + "\n"
    else:
        text = "name: x\nx-deep:\n" + "".join("  " * i + "- \n" for i in range(levels))
    return _put(tmp, "deep.yaml", text)


def _put(tmp: Path, name: str, text: str | bytes) -> Path:
    path = tmp / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def _fifo(tmp: Path) -> Path:
    path = tmp / "fifo.yaml"
    os.mkfifo(path)
    return path


GENERATED: dict[str, tuple[Callable[[Path], Path], str]] = {
    "nul_byte": (lambda t: _put(t, "s.yaml", b"name: a\x00b\n"), ":1:8 yaml: character #x0000"),
    "control_char": (lambda t: _put(t, "s.yaml", b"name: x\n\x01: 2\n"), ":2:1 yaml: character"),
    "binary_garbage": (
        lambda t: _put(t, "s.yaml", bytes(range(256)) * 4),
        "cannot read (not UTF-8 text",
    ),
    "latin1_text": (lambda t: _put(t, "s.yaml", "name: caf\xe9\n".encode("latin-1")), "UTF-8"),
    "deep_flow_500": (lambda t: _deep(t, 500, True), "yaml: nested more than 64 levels deep"),
    "deep_block_100": (lambda t: _deep(t, 100, False), "yaml: nested more than 64 levels deep"),
    "dev_zero": (lambda t: Path("/dev/zero"), "/dev/zero: cannot read (not a regular file"),
    "dev_urandom": (lambda t: Path("/dev/urandom"), "cannot read (not a regular file"),
    "fifo": (_fifo, "fifo.yaml: cannot read (not a regular file"),
    "folder": (lambda t: t, "cannot read (Is a directory)"),
    "missing": (lambda t: t / "nope.yaml", "nope.yaml: cannot read (No such file or directory)"),
    "too_big": (
        lambda t: _put(t, "s.yaml", "name: x\n" + "# padding\n" * 120_000),
        "bytes, more than the 1048576 a scenario may have",
    ),
    "extends_dev_zero_absolute": (
        lambda t: _put(t, "s.yaml", "extends: /dev/zero\n"),
        ":1:10 extends: cannot read /dev/zero",
    ),
    "extends_fifo": (
        lambda t: (_fifo(t), _put(t, "s.yaml", "extends: fifo.yaml\n"))[1],
        "extends: cannot read fifo.yaml (not a regular file",
    ),
    "extends_binary_base": (
        lambda t: (
            _put(t, "b.yaml", b"name: \x00\n"),
            _put(t, "s.yaml", "extends: b.yaml\n"),
        )[1],
        "b.yaml:1:7 yaml: character #x0000",
    ),
    "extends_empty_string": (
        lambda t: _put(t, "s.yaml", "extends: ''\n"),
        "extends: must be the file name of a base scenario (got '')",
    ),
    "list_top_level": (lambda t: _put(t, "s.yaml", "- 1\n"), "must be a mapping (got a list)"),
    "bool_key": (
        lambda t: _put(t, "s.yaml", MC.read_text() + "true: 1\n"),
        "yaml: a key must be a field name (got true)",
    ),
}


@pytest.mark.parametrize("name", sorted(GENERATED))
def test_generated_bad_input(name: str, tmp_path: Path) -> None:
    make, expected = GENERATED[name]
    path = make(tmp_path)
    before = snapshot(tmp_path) if path != Path("/dev/zero") else {}
    out = tmp_path / "out"
    assert_one_line_error(*invoke("run", path, "--out", out, "--executor", "serial"), expected)
    assert_one_line_error(*invoke("validate", path), expected)
    assert not out.exists()
    if before:
        assert snapshot(tmp_path) == before


# --- results folders and faults of `mfcbench run` -----------------------------------------------


@pytest.fixture(scope="module")
def complete(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A complete results folder of MC with 2 samples (4 runs, serial)."""
    out = tmp_path_factory.mktemp("complete") / "run"
    run_scenario(MC, out=out, executor="serial", samples=2)
    return out


def _copy(src: Path, tmp: Path) -> Path:
    dst = tmp / "run"
    shutil.copytree(src, dst)
    return dst


def _interrupted(complete: Path, tmp: Path) -> Path:
    """A folder as a run killed after two of four runs leaves it."""
    out = _copy(complete, tmp)
    (out / "manifest.json").unlink()
    (out / "metrics.csv").unlink()
    for part in sorted((out / "parts").glob("*.json"))[2:]:
        part.unlink()
    state = {"scenario_sha256": _parsed_hash(), "samples": 2, "seed": 7}
    (out / "run-state.json").write_text(json.dumps(state))
    return out


def _parsed_hash() -> str:
    from mfcbench.scenario import load_scenario, parsed_hash

    return parsed_hash(load_scenario(MC))


def _with(path: Path, name: str, content: str | bytes) -> Path:
    target = path / name
    if isinstance(content, bytes):
        target.write_bytes(content)
    else:
        target.write_text(content)
    return path


def _file(tmp: Path) -> Path:
    return _put(tmp, "a-file", "not a folder")


FolderCase = tuple[Callable[[Path, Path], Path], list[str], list[str]]
# (make the --out folder from (complete, tmp), extra options, expected parts of the message)
FOLDER_FAULTS: dict[str, FolderCase] = {
    "out_is_a_file": (lambda c, t: _file(t), [], ["--out is a file, not a folder"]),
    "out_below_a_file": (
        lambda c, t: _file(t) / "sub",
        [],
        ["cannot create the results folder (Not a directory)"],
    ),
    "out_in_proc": (
        lambda c, t: Path("/proc/mfcbench-test/out"),
        [],
        ["/proc/mfcbench-test/out: cannot create the results folder"],
    ),
    "out_not_empty_without_resume": (
        lambda c, t: _copy(c, t),
        [],
        ["output folder exists and is not empty (use --resume or another --out)"],
    ),
    "resume_other_seed": (
        lambda c, t: _copy(c, t),
        ["--resume", "--samples", "2", "--seed", "8"],
        ["holds a complete run with seed 7 and 2 sample(s), not seed 8 and 2"],
    ),
    "resume_other_samples": (
        lambda c, t: _copy(c, t),
        ["--resume", "--samples", "3"],
        ["holds a complete run with seed 7 and 2 sample(s), not seed 7 and 3"],
    ),
    "resume_other_scenario": (
        lambda c, t: _with(
            _copy(c, t),
            "manifest.json",
            (c / "manifest.json").read_text().replace(_parsed_hash(), "0" * 64),
        ),
        ["--resume", "--samples", "2"],
        ["holds results of another scenario"],
    ),
    "resume_manifest_not_json": (
        lambda c, t: _with(_copy(c, t), "manifest.json", "{not json"),
        ["--resume", "--samples", "2"],
        ["manifest.json: not valid JSON"],
    ),
    "resume_manifest_a_list": (
        lambda c, t: _with(_copy(c, t), "manifest.json", "[1, 2]"),
        ["--resume", "--samples", "2"],
        ["manifest.json: not an mfcbench manifest (a JSON list"],
    ),
    "resume_manifest_wrong_types": (
        lambda c, t: _with(
            _copy(c, t),
            "manifest.json",
            json.dumps({**json.loads((c / "manifest.json").read_text()), "runs": "all"}),
        ),
        ["--resume", "--samples", "2"],
        ["manifest.json: runs: must be a JSON list"],
    ),
    "resume_state_not_json": (
        lambda c, t: _with(_interrupted(c, t), "run-state.json", b"\x00\xff garbage"),
        ["--resume", "--samples", "2"],
        ["run-state.json: not valid JSON", "cannot resume"],
    ),
    "resume_state_a_list": (
        lambda c, t: _with(_interrupted(c, t), "run-state.json", "[]"),
        ["--resume", "--samples", "2"],
        ["run-state.json: not a run state of mfcbench"],
    ),
    "resume_state_other_seed": (
        lambda c, t: _interrupted(c, t),
        ["--resume", "--samples", "2", "--seed", "9"],
        ["was started with another seed (seed 7, 2 sample(s)); cannot resume"],
    ),
    "resume_state_other_samples": (
        lambda c, t: _interrupted(c, t),
        ["--resume"],
        ["was started with another sample count"],
    ),
    "resume_foreign_folder": (
        lambda c, t: _with(_mk(t), "notes.txt", "mine"),
        ["--resume"],
        ["not a results folder of mfcbench (no run-state.json)"],
    ),
    "samples_budget": (
        lambda c, t: t / "new",
        ["--samples", "1000000000"],
        ["--samples: too large: 2e+9 runs", "--allow-large"],
    ),
    "address_without_dask": (
        lambda c, t: t / "new",
        ["--address", "tcp://127.0.0.1:1"],
        ["--address: only with --executor dask"],
    ),
}


def _mk(tmp: Path) -> Path:
    path = tmp / "mine"
    path.mkdir()
    return path


@pytest.mark.parametrize("name", sorted(FOLDER_FAULTS))
def test_run_folder_fault(name: str, complete: Path, tmp_path: Path) -> None:
    make, options, expected = FOLDER_FAULTS[name]
    out = make(complete, tmp_path)
    before = snapshot(out)
    existed = out.exists()
    result = invoke("run", MC, "--out", out, "--executor", "serial", *options)
    names_out = name not in ("samples_budget", "address_without_dask")
    assert_one_line_error(*result, f"error: {out}" if names_out else "error: ", *expected)
    assert snapshot(out) == before  # nothing lost, nothing left behind
    assert out.exists() == existed


def test_second_run_on_a_locked_folder_names_the_holder(complete: Path, tmp_path: Path) -> None:
    out = _interrupted(complete, tmp_path)
    before = snapshot(out)
    with FolderLock(out):  # this test process plays the first run
        result = invoke("run", MC, "--out", out, "--resume", "--samples", "2", "--executor=serial")
        assert_one_line_error(*result, f"in use by another mfcbench run (PID {os.getpid()})")
        assert snapshot(out) == {**before, ".mfcbench.lock": snapshot(out)[".mfcbench.lock"]}
    assert snapshot(out) == before


def test_users_empty_folder_is_kept_when_the_run_fails(tmp_path: Path) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    result = invoke("run", MC, "--out", out, "--executor", "dask", "--address", "tcp://127.0.0.1:1")
    assert result[0] == 2 and "cannot reach the Dask scheduler" in result[2]
    assert out.is_dir() and snapshot(out) == {}


# --- reading commands: report, table, compare -------------------------------------------------


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_results(tmp_path_factory.mktemp("read") / "run")


def _edit_manifest(path: Path, change: Callable[[dict], object]) -> Path:
    man = json.loads((path / "manifest.json").read_text())
    change(man)
    (path / "manifest.json").write_text(json.dumps(man))
    return path


def _first_history(path: Path) -> Path:
    return sorted((path / "histories").glob("*.npz"))[0]


def _metric_cell(path: Path, old: str, new: str) -> Path:
    text = (path / "metrics.csv").read_text().splitlines()
    cells = text[1].split(",")
    cells[cells.index(old) if old in cells else -1] = new
    text[1] = ",".join(cells)
    (path / "metrics.csv").write_text("\n".join(text) + "\n")
    return path


ReadCase = tuple[Callable[[Path], Path], list[str], list[str]]
# (damage a copy of the results folder, command after the folder, expected message parts)
READ_FAULTS: dict[str, ReadCase] = {
    "manifest_not_json": (
        lambda p: _with(p, "manifest.json", "{"),
        ["report"],
        ["manifest.json: not valid JSON"],
    ),
    "manifest_binary": (
        lambda p: _with(p, "manifest.json", bytes(range(256))),
        ["report"],
        ["manifest.json: not valid JSON"],
    ),
    "manifest_a_list": (
        lambda p: _with(p, "manifest.json", "[]"),
        ["report"],
        ["manifest.json: not an mfcbench manifest (a JSON list"],
    ),
    "manifest_runs_a_string": (
        lambda p: _edit_manifest(p, lambda m: m.update(runs="x")),
        ["report"],
        ["manifest.json: runs: must be a JSON list"],
    ),
    "manifest_sample_a_string": (
        lambda p: _edit_manifest(p, lambda m: m["runs"][0].update(sample="0")),
        ["report"],
        ["manifest.json: runs[0].sample: must be an integer"],
    ),
    "manifest_no_scenario": (
        lambda p: _edit_manifest(p, lambda m: m.pop("scenario")),
        ["table"],
        ["not an mfcbench manifest (no 'scenario')"],
    ),
    "manifest_controller_without_name": (
        lambda p: _edit_manifest(p, lambda m: m["controllers"][0].pop("name")),
        ["table"],
        ["controllers[0]: must be an object with a string name"],
    ),
    "manifest_deep_json": (
        lambda p: _with(p, "manifest.json", "[" * 100_000 + "]" * 100_000),
        ["report"],
        ["manifest.json: not valid JSON"],
    ),
    "metrics_empty": (
        lambda p: _with(p, "metrics.csv", ""),
        ["report"],
        ["metrics.csv: not a metrics table"],
    ),
    "metrics_binary": (
        lambda p: _with(p, "metrics.csv", bytes(range(256)) * 8),
        ["table"],
        ["metrics.csv: not a metrics table"],
    ),
    "metrics_header_only": (
        lambda p: _with(p, "metrics.csv", "case,controller,sample,channel,metric,value\n"),
        ["report"],
        ["metrics.csv: no metric rows"],
    ),
    "metrics_wrong_columns": (
        lambda p: _with(p, "metrics.csv", "a,b\n1,2\n"),
        ["table"],
        ["metrics.csv: not a metrics table (no column case"],
    ),
    "metrics_string_value": (
        lambda p: _metric_cell(p, "", "=HYPERLINK(x)"),
        ["report"],
        ["metrics.csv: line 2: value must be a number (got '=HYPERLINK(x)')"],
    ),
    "metrics_fractional_sample": (
        lambda p: _metric_cell(p, "0", "0.5"),
        ["table"],
        ["metrics.csv: line 2: sample must be an integer"],
    ),
    "metrics_unknown_case": (
        lambda p: _with(
            p,
            "metrics.csv",
            (p / "metrics.csv").read_text() + "ghost,PID,0,pos3d,ise,1.0\n",
        ),
        ["report"],
        ["case 'ghost', controller 'PID', sample 0 is no run of manifest.json"],
    ),
    "metrics_missing": (
        lambda p: (p / "metrics.csv").unlink() or p,
        ["report"],
        ["not a complete results folder"],
    ),
    "history_not_a_zip": (
        lambda p: (_first_history(p).write_text("not a zip"), p)[1],
        ["report"],
        [".npz: not a history file"],
    ),
    "history_empty": (
        lambda p: (_first_history(p).write_bytes(b""), p)[1],
        ["report"],
        [".npz: not a history file"],
    ),
    "report_output_is_a_folder": (
        lambda p: p,
        ["report", "-o", "{tmp}"],
        ["is a folder; give a file name"],
    ),
    "report_output_unwritable": (
        lambda p: p,
        ["report", "-o", "/proc/mfcbench/report.html"],
        ["/proc/mfcbench/report.html: cannot write the report"],
    ),
    "report_no_such_folder": (
        lambda p: p / "nothing",
        ["report"],
        ["nothing: no such results folder"],
    ),
    "table_unknown_metric": (
        lambda p: p,
        ["table", "--metrics", "pos3d.isee"],
        ["--metrics: unknown metric 'pos3d.isee' (did you mean 'pos3d.ise'?)"],
    ),
    "table_unknown_channel": (
        lambda p: p,
        ["table", "--metrics", "pos3d.ise,yaw.ise"],
        ["unknown metric 'yaw.ise'", "channel one of"],
    ),
    "compare_list_manifest": (
        lambda p: _with(p, "manifest.json", "[]"),
        ["compare-with-self"],
        ["candidate: ", "not an mfcbench manifest"],
    ),
    "compare_string_metric": (
        lambda p: _metric_cell(p, "", "abc"),
        ["compare-with-self"],
        ["candidate: ", "value must be a number (got 'abc')"],
    ),
    "compare_missing_folder": (
        lambda p: p / "nothing",
        ["compare-with-self"],
        ["candidate ", "nothing: no such results folder"],
    ),
}


@pytest.mark.parametrize("name", sorted(READ_FAULTS))
def test_reading_command_fault(name: str, results: Path, tmp_path: Path) -> None:
    damage, command, expected = READ_FAULTS[name]
    folder = damage(_copy(results, tmp_path))
    verb, *rest = command
    rest = [r.replace("{tmp}", str(tmp_path)) for r in rest]
    before = snapshot(tmp_path)
    if verb == "compare-with-self":
        args: list[str | Path] = ["compare", results, folder, *rest]
    else:
        args = [verb, folder, *rest]
    assert_one_line_error(*invoke(*args), *expected)
    assert snapshot(tmp_path) == before


OPTION_FAULTS: dict[str, tuple[list[str], str]] = {
    "executor_choice": (["run", str(MC), "--executor", "gpu"], "'gpu' is not one of"),
    "report_format_choice": (["report", ".", "--format", "docx"], "'docx' is not one of"),
    "table_format_choice": (["table", ".", "--format", "xlsx"], "'xlsx' is not one of"),
    "compare_format_choice": (["compare", ".", ".", "--format", "html"], "'html' is not one of"),
    "samples_zero": (["run", str(MC), "--samples", "0"], "Invalid value for '--samples'"),
    "seed_negative": (["run", str(MC), "--seed", "-1"], "Invalid value for '--seed'"),
}


@pytest.mark.parametrize("name", sorted(OPTION_FAULTS))
def test_bad_option_is_a_usage_error(name: str, tmp_path: Path) -> None:
    """Option values are checked by click before anything runs (exit 2, the choices listed)."""
    args, expected = OPTION_FAULTS[name]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output and expected in res.output
    assert not (tmp_path / "results").exists()
