"""Heading sensor (magnetometer-derived or motion-capture yaw) and barometric altimeter.

Heading: psi_m = wrap(truth[T_EUL + 2] + bias + sigma n) in (-pi, pi] [rad]. Barometer:
h_m = truth[T_POS + 2] + bias + e_k + sigma n [m], e a first-order Gauss-Markov drift
(weather and temperature; see :mod:`mfcbench.sensors.position` for the recursion).

Reads truth, sp[SP_HDG_*] or sp[SP_BARO_*], ss[SS_BARO_GM]; writes vals[0]. Draw order: heading
noise; baro noise then drift, each only where its std is > 0.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf
from .gauss import gauss
from .layout import (
    SP_BARO_BIAS,
    SP_BARO_GM_PHI,
    SP_BARO_GM_STD,
    SP_BARO_STD,
    SP_HDG_BIAS,
    SP_HDG_STD,
    SS_BARO_GM,
    T_EUL,
    T_POS,
)


@inline_leaf
def wrap_pi(a):
    """Angle wrapped into (-pi, pi]."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


@inline_leaf
def heading_sample(truth, sp, vals, rng):
    y = truth[T_EUL + 2] + sp[SP_HDG_BIAS]
    if sp[SP_HDG_STD] > 0.0:
        y += sp[SP_HDG_STD] * gauss(rng)
    vals[0] = wrap_pi(y)


@inline_leaf
def baro_init(sp, ss, rng):
    ss[SS_BARO_GM] = 0.0
    if sp[SP_BARO_GM_STD] > 0.0:
        ss[SS_BARO_GM] = sp[SP_BARO_GM_STD] * gauss(rng)


@inline_leaf
def baro_sample(truth, sp, ss, vals, rng):
    y = truth[T_POS + 2] + sp[SP_BARO_BIAS] + ss[SS_BARO_GM]
    if sp[SP_BARO_STD] > 0.0:
        y += sp[SP_BARO_STD] * gauss(rng)
    vals[0] = y
    s = sp[SP_BARO_GM_STD]
    if s > 0.0:
        phi = sp[SP_BARO_GM_PHI]
        w = gauss(rng)
        ss[SS_BARO_GM] = phi * ss[SS_BARO_GM] + s * math.sqrt(1.0 - phi * phi) * w
