"""Cold compile time: the first call in a fresh process with an empty numba cache."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
#: First run on a fresh machine: the closed loop's compilation [s].
TARGET_S = 8.0


def cold_seconds(snippet: str) -> float:
    """Seconds of ``snippet`` (which must print its own timing) with NUMBA_CACHE_DIR empty."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        # this folder first, then the caller's path (a checkout's src): what the caller imports
        env["PYTHONPATH"] = os.pathsep.join(p for p in (HERE, env.get("PYTHONPATH")) if p)
        out = subprocess.run(
            [sys.executable, "-c", snippet], env=env, check=True, capture_output=True, text=True
        )
    return float(out.stdout.strip().splitlines()[-1])


PLANT = (
    "import time, bench_plant as b; t=time.perf_counter(); a=b._arrays(1,100,10);"
    "from mfcbench.dynamics.model import simulate_open_loop as f;"
    "f(*a[:5], 1e-3, 10, 10, a[5]); print(time.perf_counter()-t)"
)
STUDY = (
    "import time, bench_study as b; from mfcbench.sim.batch import simulate_runs;"
    "s=b.specs(0.5); t=time.perf_counter(); simulate_runs(s); print(time.perf_counter()-t)"
)
