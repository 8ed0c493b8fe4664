"""``estimation: ideal``: the ideal measurement taken as the estimate.

Reads meas[M_IDEAL:M_IDEAL + 12] and fresh[S_POS]; writes xhat[0:12] (position [m], velocity
[m/s], Euler angles [rad], body rates [rad/s]) and xhat[XH_EUL_RATE] [rad/s] by eq. (3) at the
measured attitude (with ``small_angle``: the measured rates themselves, approximation (11) of the
eq. (19) model), and leaves eq. (3)'s cos phi, sin phi and cos theta in trig_memo (NTM,) at
TM_PHI, TM_THETA for the controller (beta_z of eq. 20 needs them again). Rate: whenever the
ideal measurement is fresh; xhat is held in between.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import inlined_kernel
from ..angles import euler_rates_of, memo_put
from ..sim.contracts import M_IDEAL, S_POS, TM_PHI, TM_THETA, XH_EUL_RATE

__all__ = ["ideal_estimate"]


@inlined_kernel
def ideal_estimate(meas, fresh, small_angle, xhat, trig_memo):
    """Update xhat from a fresh ideal measurement; return True when it did."""
    if fresh[S_POS] < 0.5:
        return False
    for k in range(12):
        xhat[k] = meas[M_IDEAL + k]
    if small_angle:
        d1 = xhat[9]
        d2 = xhat[10]
        d3 = xhat[11]
    else:
        phi = xhat[6]
        theta = xhat[7]
        sph = math.sin(phi)
        cph = math.cos(phi)
        cth = math.cos(theta)
        d1, d2, d3 = euler_rates_of(sph, cph, cth, math.tan(theta), xhat[9], xhat[10], xhat[11])
        memo_put(trig_memo, TM_PHI, phi, cph, sph)
        memo_put(trig_memo, TM_THETA, theta, cth, np.nan)
    xhat[XH_EUL_RATE] = d1
    xhat[XH_EUL_RATE + 1] = d2
    xhat[XH_EUL_RATE + 2] = d3
    return True
