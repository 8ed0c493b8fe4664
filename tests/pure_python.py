"""The same code run as pure Python (NUMBA_DISABLE_JIT=1, mfcbench._jit's debugging path), for
the tests that compare it with the compiled kernels."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from typing import Any

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def pure_python(setup: str, expression: str) -> Any:
    """``expression``'s value (JSON-able) computed in a fresh interpreter without numba's
    compilation, after the statements ``setup``, from the repository's root."""
    code = f"import json; {setup}; print(json.dumps({expression}))"
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, cwd=ROOT, check=True, capture_output=True, text=True
    )
    return json.loads(out.stdout)
