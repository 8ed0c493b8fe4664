"""Faults of a real run: signals to the command and its workers, killed workers, damaged parts.

The signal cases start ``python -m mfcbench.cli run`` in its own session (as a terminal does),
slow each batch down with MFCBENCH_BATCH_DELAY_S so that the signal lands mid-run, and look at
every child process it had.
"""

from __future__ import annotations

import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from typer.testing import CliRunner

from mfcbench.cli import app
from mfcbench.metrics import M_DIVERGED, NM
from mfcbench.run import run_scenario

ROOT = Path(__file__).resolve().parents[1]
MC = ROOT / "tests" / "data" / "mc.yaml"
OPTIONS = ["--samples", "4", "--seed", "3"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The uninterrupted serial run every faulty run must reproduce byte for byte."""
    out = tmp_path_factory.mktemp("ref") / "run"
    run_scenario(MC, out=out, executor="serial", samples=4, seed=3)
    return out


def start(out: Path, *extra: str, delay: str = "0.4") -> subprocess.Popen[str]:
    """The run on local worker processes, unless ``extra`` names another executor."""
    cmd = [sys.executable, "-m", "mfcbench.cli", "run", str(MC), "--out", str(out), *OPTIONS]
    if "--executor" not in extra:
        extra = ("--executor", "process", *extra)
    return subprocess.Popen(
        [*cmd, "--workers", "2", "--batch-size", "1", *extra],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env={**os.environ, "MFCBENCH_BATCH_DELAY_S": delay},
    )


def wait_parts(out: Path, n: int, proc: subprocess.Popen[str]) -> None:
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if len(list((out / "parts").glob("*.json"))) >= n:
            return
        time.sleep(0.05)
    raise AssertionError(f"run ended or stalled before {n} parts: {proc.communicate()}")


def finish(proc: subprocess.Popen[str], timeout: float) -> str:
    """The command's stderr once it and every process holding its pipes have exited; past
    ``timeout``, a failure naming what still runs (the whole session is killed first, so
    nothing is left to the next test)."""
    try:
        return proc.communicate(timeout=timeout)[1]
    except subprocess.TimeoutExpired:
        running = []
        for p in psutil.process_iter(["pid", "status", "cmdline"]):
            try:
                if os.getsid(p.pid) == proc.pid:
                    running.append(f"{p.pid} {p.info['status']} {' '.join(p.info['cmdline'])}")
            except (ProcessLookupError, PermissionError):
                continue
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"still running {timeout:g} s after the signal: {running}")


def workers_of(proc: subprocess.Popen[str]) -> list[psutil.Process]:
    return psutil.Process(proc.pid).children(recursive=True)


def alive(procs: list[psutil.Process], within_s: float = 5.0) -> list[psutil.Process]:
    deadline = time.time() + within_s
    while True:
        left = [p for p in procs if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
        if not left or time.time() > deadline:
            for p in left:
                p.kill()  # never leave them to the next test
            return left
        time.sleep(0.1)


def test_ctrl_c_exits_130_fast_without_worker_tracebacks_and_resume_completes(
    reference: Path, tmp_path: Path
) -> None:
    out = tmp_path / "run"
    proc = start(out)
    wait_parts(out, 2, proc)
    kids = workers_of(proc)
    assert kids
    t0 = time.time()
    os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C in a terminal signals the whole group
    err = finish(proc, 60)
    assert proc.returncode == 130, err
    assert time.time() - t0 < 10
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert not alive(kids)
    line = next(x for x in err.splitlines() if x.startswith("error: interrupted"))
    command = line.split("`")[1]
    words = shlex.split(command)
    assert words[:2] == ["mfcbench", "run"] and "--resume" in words
    assert words[words.index("--samples") + 1] == "4" and words[words.index("--seed") + 1] == "3"
    res = subprocess.run(
        [sys.executable, "-m", "mfcbench.cli", *words[1:], "--executor", "serial"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert (out / "metrics.csv").read_bytes() == (reference / "metrics.csv").read_bytes()
    assert not list(out.glob(".*"))  # no lock, no temporary left


def test_ctrl_c_on_a_threads_run_exits_130_and_resume_completes(
    reference: Path, tmp_path: Path
) -> None:
    """The default executor's threads: the batch in the kernel ends, nothing more is written
    or started, the command exits 130 at once with the resume command."""
    out = tmp_path / "run"
    proc = start(out, "--executor", "threads")
    wait_parts(out, 2, proc)
    t0 = time.time()
    os.killpg(proc.pid, signal.SIGINT)
    err = finish(proc, 60)
    assert proc.returncode == 130, err
    assert time.time() - t0 < 10
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    line = next(x for x in err.splitlines() if x.startswith("error: interrupted"))
    words = shlex.split(line.split("`")[1])
    assert words[words.index("--executor") + 1] == "threads"
    res = subprocess.run(
        [sys.executable, "-m", "mfcbench.cli", *words[1:]], cwd=ROOT, capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    assert (out / "metrics.csv").read_bytes() == (reference / "metrics.csv").read_bytes()


def test_ctrl_c_on_a_dask_run_prints_no_worker_traceback(tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = start(out, "--executor", "dask")
    wait_parts(out, 2, proc)
    kids = workers_of(proc)
    os.killpg(proc.pid, signal.SIGINT)
    err = finish(proc, 120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert [x for x in err.splitlines() if x.strip()][-1].startswith("error: interrupted")
    assert "--executor dask" in err
    assert not alive(kids, within_s=15)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_killing_the_command_leaves_no_worker_behind(sig: signal.Signals, tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = start(out)
    wait_parts(out, 1, proc)
    kids = workers_of(proc)
    assert len(kids) >= 2
    os.kill(proc.pid, sig)  # the command alone, as a batch system or an OOM killer does
    err = finish(proc, 60)
    assert proc.returncode == (-9 if sig == signal.SIGKILL else 130), err
    assert "Traceback" not in err
    assert not alive(kids), "orphan workers"


_HALF_SENT_RESULT = """
import multiprocessing, os, struct, time
from concurrent.futures import ProcessPoolExecutor
from mfcbench.run.executors import _stop_pool

if __name__ == "__main__":
    pool = ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn"))
    pool.submit(time.sleep, 0.1).result()
    # what a worker killed while it sent a result leaves: a length prefix, no body
    os.write(pool._result_queue._writer.fileno(), struct.pack("!i", 100))
    time.sleep(0.3)  # the pool's manager thread now waits for the 100 bytes
    _stop_pool(pool)
    print("stopped", flush=True)
"""


def test_stopping_the_pool_after_a_half_sent_result_lets_the_command_exit(
    tmp_path: Path,
) -> None:
    """A worker killed while it wrote its result to the pool's pipe: the interpreter, which
    joins the pool's manager thread at exit, must still exit once the pool is stopped (it
    waited for the rest of the message forever, a command killed with SIGTERM hung)."""
    script = tmp_path / "half_sent.py"
    script.write_text(_HALF_SENT_RESULT)
    proc = subprocess.Popen(
        [sys.executable, str(script)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    err = finish(proc, 60)
    assert proc.returncode == 0, err


def test_a_killed_worker_is_replaced_and_the_run_completes(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    proc = start(out, delay="0.2")
    wait_parts(out, 1, proc)
    victim = next(p for p in workers_of(proc) if "resource_tracker" not in " ".join(p.cmdline()))
    victim.kill()
    err = finish(proc, 300)
    assert proc.returncode == 0, err
    assert (out / "metrics.csv").read_bytes() == (reference / "metrics.csv").read_bytes()


def test_unreachable_scheduler_is_one_line_quickly(tmp_path: Path) -> None:
    t0 = time.time()
    cmd = [sys.executable, "-m", "mfcbench.cli", "run", str(MC), "--out", str(tmp_path / "r")]
    res = subprocess.run(
        [*cmd, "--executor", "dask", "--address", "tcp://127.0.0.1:9"],
        capture_output=True,
        text=True,
        env={**os.environ, "MFCBENCH_CONNECT_TIMEOUT_S": "2"},
    )
    assert res.returncode == 2 and time.time() - t0 < 30
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(
        "error: --address tcp://127.0.0.1:9: cannot reach the Dask scheduler within 2 s"
    )
    assert not (tmp_path / "r").exists()


# --- damaged results folders: --resume recomputes what is damaged -------------------------


def _interrupted(reference: Path, tmp: Path) -> Path:
    out = tmp / "run"
    subprocess.run(["cp", "-r", str(reference), str(out)], check=True)
    (out / "manifest.json").unlink()
    (out / "metrics.csv").unlink()
    from mfcbench.scenario import load_scenario, parsed_hash

    state = {"scenario_sha256": parsed_hash(load_scenario(MC)), "samples": 4, "seed": 3}
    (out / "run-state.json").write_text(json.dumps(state))
    return out


def _part(out: Path) -> Path:
    return sorted((out / "parts").glob("*.json"))[0]


def _nan_part() -> str:
    return json.dumps({"metrics": [math.nan] * NM})


def _bad_flag() -> str:
    m = [0.0] * NM
    m[M_DIVERGED] = 2.0
    return json.dumps({"metrics": m})


DAMAGE = {
    "truncated": lambda out: _part(out).write_text(_part(out).read_text()[:40]),
    "garbage": lambda out: _part(out).write_bytes(os.urandom(300)),
    "empty": lambda out: _part(out).write_text(""),
    "wrong_length": lambda out: _part(out).write_text(json.dumps({"metrics": [1.0, 2.0]})),
    "all_nan": lambda out: _part(out).write_text(_nan_part()),
    "diverged_flag_2": lambda out: _part(out).write_text(_bad_flag()),
    "strings": lambda out: _part(out).write_text(json.dumps({"metrics": ["1"] * NM})),
    "history_garbage": lambda out: sorted((out / "histories").glob("*.npz"))[0].write_text("x"),
    "history_missing": lambda out: sorted((out / "histories").glob("*.npz"))[0].unlink(),
    "leftover_tmp": lambda out: (out / "parts" / ".x.json.abc.tmp").write_text("{"),
}


@pytest.mark.parametrize("kind", sorted(DAMAGE))
def test_resume_recomputes_damaged_parts(kind: str, reference: Path, tmp_path: Path) -> None:
    out = _interrupted(reference, tmp_path)
    DAMAGE[kind](out)
    res = CliRunner().invoke(
        app, ["run", str(MC), "--out", str(out), "--resume", "--executor", "serial", *OPTIONS]
    )
    assert res.exit_code == 0, res.output
    if kind != "leftover_tmp":
        assert "1 damaged part(s) recomputed" in res.stdout
    assert (out / "metrics.csv").read_bytes() == (reference / "metrics.csv").read_bytes()
    assert sorted(p.name for p in out.rglob(".*")) == []


def test_resume_rebuilds_a_deleted_metrics_csv(reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    subprocess.run(["cp", "-r", str(reference), str(out)], check=True)
    (out / "metrics.csv").unlink()
    args = ["run", str(MC), "--out", str(out), "--resume", "--executor", "serial", *OPTIONS]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "0 simulated" in res.stdout
    assert (out / "metrics.csv").read_bytes() == (reference / "metrics.csv").read_bytes()
    again = CliRunner().invoke(app, args)  # complete, same options: nothing to do, exit 0
    assert again.exit_code == 0 and "0 simulated" in again.stdout
