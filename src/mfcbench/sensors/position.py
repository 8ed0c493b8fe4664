"""Position sensor: motion capture or GNSS (one per run), with optional GNSS velocity.

Per axis and sample: p_m = truth[T_POS] + bias + e_k + sigma n_k, with e a first-order
Gauss-Markov error e_{k+1} = phi e_k + sigma_gm sqrt(1 - phi^2) w_k, phi = exp(-T / tau),
e_0 ~ N(0, sigma_gm^2) (the slowly wandering error of GNSS: atmosphere, multipath, orbit and
clock errors; zero for motion capture), n, w ~ N(0, 1). Velocity (GNSS Doppler):
v_m = truth[T_VEL] + sigma_v n. Units m, m/s, R_E.

Reads truth, sp[SP_POS_*, SP_VEL_STD], ss[SS_POS_GM]; writes vals[0:6] (pos, vel); advances
ss[SS_POS_GM]. Draw order per sample: white x y z, Gauss-Markov x y z, velocity x y z, each only
where its std is > 0. Rate and latency: SP_POS_PERIOD, SP_POS_LATENCY steps.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf
from .gauss import gauss
from .layout import (
    SP_POS_BIAS,
    SP_POS_GM_PHI,
    SP_POS_GM_STD,
    SP_POS_STD,
    SP_POS_VEL_ON,
    SP_VEL_STD,
    SS_POS_GM,
    T_POS,
    T_VEL,
)


@inline_leaf
def position_init(sp, ss, rng):
    """Gauss-Markov errors drawn from their stationary law (x y z where its std is > 0)."""
    for i in range(3):
        ss[SS_POS_GM + i] = 0.0
        if sp[SP_POS_GM_STD + i] > 0.0:
            ss[SS_POS_GM + i] = sp[SP_POS_GM_STD + i] * gauss(rng)


@inline_leaf
def position_sample(truth, sp, ss, vals, rng):
    """One sample into vals[0:3] (position [m]) and vals[3:6] (velocity [m/s] or 0)."""
    for i in range(3):
        y = truth[T_POS + i] + sp[SP_POS_BIAS + i] + ss[SS_POS_GM + i]
        if sp[SP_POS_STD + i] > 0.0:
            y += sp[SP_POS_STD + i] * gauss(rng)
        vals[i] = y
    for i in range(3):
        s = sp[SP_POS_GM_STD + i]
        if s > 0.0:
            phi = sp[SP_POS_GM_PHI + i]
            w = gauss(rng)
            ss[SS_POS_GM + i] = phi * ss[SS_POS_GM + i] + s * math.sqrt(1.0 - phi * phi) * w
    for i in range(3):
        v = 0.0
        if sp[SP_POS_VEL_ON] > 0.5:
            v = truth[T_VEL + i]
            if sp[SP_VEL_STD + i] > 0.0:
                v += sp[SP_VEL_STD + i] * gauss(rng)
        vals[3 + i] = v
