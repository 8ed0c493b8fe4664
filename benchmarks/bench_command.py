"""Whole `mfcbench run` commands, as a user types them: the six-controller 30 s study
(benchmarks/study-6x30.yaml, the study of bench_study.py as a file) warm, and the shipped
Monte Carlo study on the noisy ideal state (benchmarks/monte-carlo-600.yaml: the first case of
scenarios/monte-carlo.yaml, 600 runs), each in a fresh process with the
default executor. Wall time and the CPU time of the process (user + system, all threads: it
does not depend on what else runs on the machine) beside the load average."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STUDY = os.path.join(HERE, "study-6x30.yaml")
MONTE_CARLO = os.path.join(HERE, "monte-carlo-600.yaml")
STUDY_TARGET_S = 1.5
MONTE_CARLO_TARGET_S = 10.0


def command_seconds(scenario: str, *extra: str) -> dict[str, float]:
    """Wall and CPU seconds of ``mfcbench run scenario`` in a fresh interpreter."""
    env = dict(os.environ)
    env.pop("NUMBA_NUM_THREADS", None)  # the command as a user runs it
    # with its modules' bytecode cached, as an installed package has it (with this set, every
    # module edited since its .pyc was written is compiled again by every command: +0.3 s)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "mfcbench.cli", "run", scenario, "--out", f"{tmp}/r", *extra],
            env=env,
            check=True,
            capture_output=True,
        )
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "load": os.getloadavg()[0]}


def run() -> dict[str, dict[str, float]]:
    command_seconds(STUDY)  # fills numba's cache if it is empty: the figures are warm
    study = min((command_seconds(STUDY) for _ in range(3)), key=lambda r: r["wall_s"])
    return {"study": study, "monte_carlo": command_seconds(MONTE_CARLO)}


if __name__ == "__main__":
    print(run())
