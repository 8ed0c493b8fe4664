"""The ideal measurement: the true 12-state plus Gaussian noise and a constant bias.

Reads truth[0:12] (position [m], velocity [m/s], Euler angles [rad], body rates [rad/s]) and the
noise model of :mod:`mfcbench.disturbances.noise` (std, bias (12,) in the same units); writes
meas[M_IDEAL:M_IDEAL + 12], fresh[S_POS] = 1 and stamp[S_POS] = t (no latency). Rate: every
``period`` simulation steps (the plan sets the controller period, as before the staged loop).
Draws one standard normal per non-zero std, in state order, from the run's generator ``rng``
(:mod:`mfcbench.sensors.rng`, seeded at the run start: numba's np.random sequence bit for bit),
so a run draws the same sequence whatever thread runs it and whichever runs share its thread.
"""

from __future__ import annotations

from .._jit import leaf_kernel
from ..sim.contracts import M_IDEAL, S_POS
from .rng import rng_standard_normal

__all__ = ["ideal_measure"]


@leaf_kernel
def ideal_measure(step, period, t, truth, std, bias, meas, fresh, stamp, rng):
    """Measure at the steps that are multiples of ``period``; return True when it did. (At a
    period of 1 step without the integer division: a modulo costs tens of cycles.)"""
    if period > 1 and step % period != 0:
        fresh[S_POS] = 0.0
        return False
    for k in range(12):
        meas[M_IDEAL + k] = truth[k] + bias[k]
        if std[k] > 0.0:
            meas[M_IDEAL + k] += std[k] * rng_standard_normal(rng)
    fresh[S_POS] = 1.0
    stamp[S_POS] = t
    return True
