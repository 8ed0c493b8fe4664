"""The memo of sines and cosines that two stages need of one angle (mfcbench.angles.memo_cos,
memo_sincos; layout sim.contracts TG_*): a reader gets the bits math.cos and math.sin give,
whether it finds the entry or not (repeated angles, signed zeros, non-finite values); an entry
is read only for its own angle and with its sine known; the ideal estimate leaves eq. (3)'s
functions of its attitude there."""

from __future__ import annotations

import math

import numba
import numpy as np

from mfcbench.angles import memo_clear, memo_cos, memo_sincos
from mfcbench.estimation.ideal import ideal_estimate
from mfcbench.sim.contracts import M_IDEAL, NMEAS, NSENS, NTM, NXH, S_POS, TM_PHI, TM_THETA


@numba.njit(cache=True)
def _through_memo(a, out):
    memo = np.empty(NTM)
    memo_clear(memo)
    for k in range(a.shape[0]):
        # two readers of one entry, in both orders
        if k % 2 == 0:
            out[k, 0] = memo_cos(a[k], memo, 0)
            s, c = memo_sincos(a[k], memo, 0)
        else:
            s, c = memo_sincos(a[k], memo, 0)
            out[k, 0] = memo_cos(a[k], memo, 0)
        out[k, 1] = s
        out[k, 2] = c


@numba.njit(cache=True)
def _direct(a, out):
    for k in range(a.shape[0]):
        out[k, 0] = math.cos(a[k])
        out[k, 1] = math.sin(a[k])


@numba.njit(cache=True)
def _reads(memo, x):
    c = memo_cos(x, memo, 0)
    s, c2 = memo_sincos(x, memo, 3)
    return c, s, c2


@numba.njit(cache=True)
def _estimate(meas, fresh, small_angle, xhat, trig_memo):
    return ideal_estimate(meas, fresh, small_angle, xhat, trig_memo)


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.all((a.view(np.int64) == b.view(np.int64)) | (np.isnan(a) & np.isnan(b))))


def test_a_reader_gets_the_bits_it_would_compute() -> None:
    """Every read through the memo equals compiled math.cos / math.sin (what the stages call
    without it) bit for bit: angles repeated (hits), +0.0 after -0.0 and back (cos equal, sin
    not), NaN, infinities and huge values."""
    rng = np.random.default_rng(3)
    base = [0.0, -0.0, 0.0, -0.0, -0.0, 1e-300, -1e-300, math.pi, -math.pi, 1e300, np.inf]
    base += [-np.inf, np.nan, np.nan, 5e-324]
    a = np.concatenate([np.array(base), np.repeat(rng.uniform(-10.0, 10.0, 400), 3)])
    rng.shuffle(a[len(base) :])
    out = np.empty((a.shape[0], 3))
    _through_memo(a, out)
    ref = np.empty((a.shape[0], 2))
    _direct(a, ref)
    assert _same_bits(out[:, 0], ref[:, 0])
    assert _same_bits(out[:, 1], ref[:, 1])
    assert _same_bits(out[:, 2], out[:, 0])
    # the signed zeros came out as they went in: sin(-0.0) is -0.0
    assert [math.copysign(1.0, v) for v in out[:5, 1]] == [1.0, -1.0, 1.0, -1.0, -1.0]


def test_an_entry_is_read_only_for_its_angle() -> None:
    """A poisoned entry (a value no cosine has) is returned for its own angle only: the reads
    take the entry on a hit, and compute for a neighbouring angle or an unknown sine."""
    x = 0.3
    memo = np.array([x, 42.0, 43.0, x, 44.0, 45.0, np.nan, np.nan, np.nan])
    assert _reads(memo.copy(), x) == (42.0, 45.0, 44.0)
    near = np.nextafter(x, 1.0)
    assert _reads(memo.copy(), near) == (math.cos(near), math.sin(near), math.cos(near))
    no_sine = memo.copy()
    no_sine[5] = np.nan
    assert _reads(no_sine, x) == (42.0, math.sin(x), math.cos(x))
    assert no_sine[3:6].tolist() == [x, math.cos(x), math.sin(x)]  # the entry is renewed


def test_ideal_estimate_leaves_its_attitude_functions() -> None:
    """A fresh ideal measurement leaves (phi, cos phi, sin phi) and (theta, cos theta, NaN) of
    the estimate in the memo; with the small-angle model (no eq. 3) the memo is left alone."""
    meas = np.zeros(NMEAS)
    meas[M_IDEAL : M_IDEAL + 12] = np.linspace(-0.6, 0.5, 12)
    fresh = np.zeros(NSENS)
    fresh[S_POS] = 1.0
    xhat = np.zeros(NXH)
    trig_memo = np.full(NTM, np.nan)
    assert _estimate(meas, fresh, False, xhat, trig_memo)
    phi, theta = xhat[6], xhat[7]
    assert (phi, theta) == (meas[M_IDEAL + 6], meas[M_IDEAL + 7])
    assert trig_memo[TM_PHI : TM_PHI + 3].tolist() == [phi, math.cos(phi), math.sin(phi)]
    assert trig_memo[TM_THETA : TM_THETA + 2].tolist() == [theta, math.cos(theta)]
    assert math.isnan(trig_memo[TM_THETA + 2])
    untouched = np.full(NTM, np.nan)
    assert _estimate(meas, fresh, True, xhat, untouched)
    assert np.all(np.isnan(untouched))
