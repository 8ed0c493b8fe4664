"""Standard normal variates for the realistic sensors: the ziggurat method over the run's
MT19937 (:mod:`mfcbench.sensors.rng`, numba's np.random bit for bit), about four times cheaper
than the polar method of np.random.standard_normal.

Marsaglia and Tsang, "The ziggurat method for generating random variables", Journal of
Statistical Software 5(8), 2000 (128 layers, r = 3.442619855899, v = 9.91256303526217e-3);
the layer index and the value come from separate bits of one 39-bit draw, which avoids the
index/value correlation of the original 32-bit version (Doornik, "An improved ziggurat method
to generate normal random samples", 2005). The ideal measurement keeps the polar method
(rng_standard_normal) so that its draws stay those of the former closed loop.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import leaf_kernel
from .rng import rng_bits39, rng_random

_R = 3.442619855899
_M1 = 2147483648.0


def _tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    kn = np.zeros(128, dtype=np.int64)
    wn = np.zeros(128)
    fn = np.zeros(128)
    dn = _R
    tn = dn
    vn = 9.91256303526217e-3
    q = vn / math.exp(-0.5 * dn * dn)
    kn[0] = int((dn / q) * _M1)
    kn[1] = 0
    wn[0] = q / _M1
    wn[127] = dn / _M1
    fn[0] = 1.0
    fn[127] = math.exp(-0.5 * dn * dn)
    for i in range(126, 0, -1):
        dn = math.sqrt(-2.0 * math.log(vn / dn + math.exp(-0.5 * dn * dn)))
        kn[i + 1] = int((dn / tn) * _M1)
        tn = dn
        fn[i] = math.exp(-0.5 * dn * dn)
        wn[i] = dn / _M1
    return kn, wn, fn


KN, WN, FN = _tables()


@leaf_kernel
def gauss(rng):
    """One N(0, 1) variate from the state row ``rng`` (mfcbench.sensors.rng)."""
    while True:
        bits = rng_bits39(rng)
        hz = (bits & 0xFFFFFFFF) - 2147483648
        iz = bits >> 32
        if abs(hz) < KN[iz]:
            return hz * WN[iz]
        x = hz * WN[iz]
        if iz == 0:
            # the tail beyond r (Marsaglia 1964)
            while True:
                xt = -math.log(1.0 - rng_random(rng)) / _R
                yt = -math.log(1.0 - rng_random(rng))
                if yt + yt >= xt * xt:
                    break
            return _R + xt if hz > 0 else -_R - xt
        if FN[iz] + rng_random(rng) * (FN[iz - 1] - FN[iz]) < math.exp(-0.5 * x * x):
            return x
