"""mfcbench.trig.atan2 against mpmath (error in ulp of the correctly rounded result), the C99
Annex F special values, and compiled = pure Python = vectorised lane loop bit for bit."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import mpmath
import numba
import numpy as np
import pytest

from mfcbench import trig

mpmath.mp.prec = 160
N = 1500  # points per family: the whole file runs in a few seconds
INF, NAN, PI = math.inf, math.nan, math.pi


def _ulps(got: float, exact: mpmath.mpf) -> float:
    """|got - exact| in units of the last place of the exact value rounded to double."""
    if math.isnan(got):
        return math.inf
    e = float(exact)
    return float(abs(mpmath.mpf(got) - exact) / math.ulp(e)) if e != 0.0 else abs(got) / 5e-324


def _points(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(y, x): normal, log-uniform magnitudes of either sign over 2^+-60, and ratios at the
    reduction's interval ends (7/16, 11/16, 19/16, 39/16) in the first and third quadrants."""
    sign = lambda: rng.choice([-1.0, 1.0], N)  # noqa: E731
    y = np.concatenate([rng.normal(size=N), sign() * np.exp2(rng.uniform(-60.0, 60.0, N))])
    x = np.concatenate([rng.normal(size=N), sign() * np.exp2(rng.uniform(-60.0, 60.0, N))])
    t = np.repeat([0.4375, 0.6875, 1.1875, 2.4375], 50) * (1.0 + rng.uniform(-1e-9, 1e-9, 200))
    return np.concatenate([y, t, -t]), np.concatenate([x, np.ones(200), -np.ones(200)])


def test_atan2_within_two_ulp_in_every_quadrant() -> None:
    y, x = _points(np.random.default_rng(15))
    worst = max(
        _ulps(trig.atan2(float(b), float(a)), mpmath.atan2(mpmath.mpf(float(b)), float(a)))
        for b, a in zip(y, x, strict=True)
    )
    assert worst <= 2.0


# C99 Annex F.10.1.4 (expected value, compared bit for bit; nan as nan)
ATAN2_TABLE = [
    ((0.0, -0.0), PI), ((-0.0, -0.0), -PI), ((0.0, 0.0), 0.0), ((-0.0, 0.0), -0.0),
    ((0.0, -1.0), PI), ((-0.0, -1.0), -PI), ((0.0, 1.0), 0.0), ((-0.0, 1.0), -0.0),
    ((-1.0, 0.0), -PI / 2), ((-1.0, -0.0), -PI / 2), ((1.0, 0.0), PI / 2), ((1.0, -0.0), PI / 2),
    ((1.0, -INF), PI), ((-1.0, -INF), -PI), ((1.0, INF), 0.0), ((-1.0, INF), -0.0),
    ((INF, 1.0), PI / 2), ((-INF, 1.0), -PI / 2), ((INF, -1.0), PI / 2), ((-INF, 0.0), -PI / 2),
    ((INF, -INF), 3 * PI / 4), ((-INF, -INF), -3 * PI / 4), ((INF, INF), PI / 4),
    ((-INF, INF), -PI / 4), ((1e300, 1e-300), PI / 2), ((1e-300, -1e300), PI),
    ((NAN, 1.0), NAN), ((1.0, NAN), NAN), ((NAN, NAN), NAN), ((INF, NAN), NAN),
]  # fmt: skip


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or (
        a == b and math.copysign(1, a) == math.copysign(1, b)
    )


@pytest.mark.parametrize(("args", "expected"), ATAN2_TABLE)
def test_atan2_special_values(args: tuple[float, float], expected: float) -> None:
    assert _same(trig.atan2(*args), expected)


def test_atan2_inverts_sine_and_cosine() -> None:
    """atan2(sin v, cos v) = v on (-pi, pi], to the rounding of sin and cos (numpy's)."""
    v = np.random.default_rng(17).uniform(-PI, PI, 20000)
    got = np.array([trig.atan2(s, c) for s, c in zip(np.sin(v), np.cos(v), strict=True)])
    assert np.all(np.abs(got - v) <= 4e-16 * np.maximum(1.0, np.abs(v)))


@numba.njit(cache=False)
def _lanes(y: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
    for i in range(x.size):
        out[i] = trig.atan2(y[i], x[i])


_PURE = """
import sys
import numpy as np
from mfcbench import trig
y, x = np.load(sys.argv[1]), np.load(sys.argv[2])
np.save(sys.argv[3], np.array([trig.atan2(float(b), float(a)) for b, a in zip(y, x)]))
"""


def test_compiled_vectorised_and_pure_python_bits_agree(tmp_path: Path) -> None:
    """The same bits from a loop over lanes (which LLVM vectorises), from scalar calls and
    from the pure-Python function (NUMBA_DISABLE_JIT=1)."""
    y, x = _points(np.random.default_rng(18))
    y = np.concatenate([y, [-0.0, 0.0, 1.0, INF, -1.0, NAN]])
    x = np.concatenate([x, [0.0, -0.0, INF, -INF, NAN, 1e300]])
    lanes = np.empty(x.size)
    _lanes(y, x, lanes)
    scalar = np.array([trig.atan2(float(b), float(a)) for b, a in zip(y, x, strict=True)])
    np.save(tmp_path / "y.npy", y)
    np.save(tmp_path / "x.npy", x)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    subprocess.run(
        [sys.executable, "-c", _PURE, *(str(tmp_path / f) for f in ("y.npy", "x.npy", "p.npy"))],
        check=True,
        env=env,
    )
    pure = np.load(tmp_path / "p.npy")
    assert np.array_equal(lanes.view(np.uint64), scalar.view(np.uint64))
    assert np.array_equal(pure.view(np.uint64), scalar.view(np.uint64))
