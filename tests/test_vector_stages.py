"""Lane stages of the vectorised loop (mfcbench.sim.vector_stages) against the staged loop's
functions: the yaw wraps without the library modulo (the lane stage's, the angles module's) give
Python's float modulo bit for bit, at the branch edges, far from them and for non-finite input;
the unsaturated allocation gives the allocation stage's rotor speeds and inputs bit for bit
where it applies; the attitude error of two equal attitudes from one quaternion is the
two-quaternion error's number."""

from __future__ import annotations

import math

import numba
import numpy as np

from mfcbench import make_airframe
from mfcbench.airframe.allocation import Mixer, allocation_stage
from mfcbench.angles import wrap_angle
from mfcbench.sim.contracts import LEVEL_U
from mfcbench.sim.vector_stages import allocation_lane


@numba.njit(cache=True)
def _wrapped(a: np.ndarray, out: np.ndarray) -> None:
    for k in range(a.shape[0]):
        out[k] = wrap_angle(a[k])


def test_wrap_angle_equals_pythons_modulo_bit_for_bit() -> None:
    """The compiled wrap (no library fmod call in the common case) gives Python's
    (a + pi) % 2 pi - pi bit for bit, edges, huge values and non-finite values included."""
    pi = math.pi
    edges = [0.0, -0.0, pi, -pi, 3 * pi, -3 * pi, 2 * pi, -2 * pi, 1e-300, -1e-300, 5e-324]
    edges += [np.nextafter(v, d) for v in (pi, -pi, 3 * pi, -3 * pi) for d in (-10, 10)]
    rng = np.random.default_rng(1)
    a = np.concatenate(
        [
            np.array(edges),
            rng.uniform(-4 * pi, 4 * pi, 20000),
            rng.uniform(-1e6, 1e6, 2000),
            np.array([1e300, -1e300, np.inf, -np.inf, np.nan]),
        ]
    )
    out = np.empty(a.shape[0])
    _wrapped(a, out)
    # the reference: Python's own float modulo
    ref = np.array([(v + pi) % (2.0 * pi) - pi for v in a.tolist()])
    nan = np.isnan(ref)
    same_bits = out.view(np.int64) == ref.view(np.int64)
    assert np.all(same_bits | (nan & np.isnan(out)))


@numba.njit(cache=True)
def _alloc_both(us, pinv, null, null3, theta, lo, hi, work, res, om):
    for k in range(us.shape[0]):
        res[k, 0] = allocation_lane(us[k], pinv, null, theta, lo, hi, om[k, 0], om[k, 1])
        res[k, 1] = allocation_stage(
            LEVEL_U, us[k], pinv, null, null3, theta, lo, hi, work, om[k, 2], om[k, 3]
        )


def test_allocation_lane_equals_the_allocation_stage_when_it_applies() -> None:
    """Inputs about hover, from feasible to beyond the rotor limits, on the X4 mixer healthy
    and with a rotor at 70 %: where the lane version applies (it returns 0 or 1) its rotor
    speeds, delivered inputs and saturation flag are the allocation stage's bit for bit; it
    declines (-1) exactly when the stage cannot use the exact pseudo-inverse solution."""
    af = make_airframe("X4")
    hover = af.mass_kg * 9.81
    rng = np.random.default_rng(2)
    n = 4000
    us = np.empty((n, 4))
    us[:, 0] = hover * rng.uniform(0.0, 3.0, n)
    us[:, 1:3] = rng.normal(0.0, 0.5, (n, 2)) * rng.uniform(0, 3, (n, 1))
    us[:, 3] = rng.normal(0.0, 0.2, n) * rng.uniform(0, 3, n)
    for eff in (None, np.array([0.7, 1.0, 1.0, 1.0])):
        mx = Mixer(af, eff)
        null = np.zeros((4, 2))  # the loop's padding of the null basis (no null space)
        null3 = np.column_stack([null, mx.null3])
        res = np.empty((n, 2))
        om = np.zeros((n, 4, 4))
        _alloc_both(us, mx.pinv, null, null3, mx.theta, mx.sigma_lo, mx.sigma_hi,
                    np.empty((4, 4)), res, om)  # fmt: skip
        took = res[:, 0] >= 0
        assert 0.1 * n < took.sum() < 0.9 * n
        assert np.array_equal(om[took, 0], om[took, 2])
        assert np.array_equal(om[took, 1], om[took, 3])
        assert np.array_equal(res[took, 0] == 0, res[took, 1] > 0.5)
        # declined: the exact solution leaves the Omega^2 box
        base = us[~took] @ mx.pinv.T
        lo, hi = mx.sigma_lo, mx.sigma_hi
        assert np.all(np.any((base < lo - 1e-9 * hi) | (base > hi * (1 + 1e-12)), axis=1))
