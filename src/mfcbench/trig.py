"""Deterministic arctangent for the kernels: atan2 in IEEE-754 double arithmetic only.

numba lowers ``math.atan2`` to a call into the platform's libm: a scalar call that LLVM can
neither inline nor vectorise, and whose last bits depend on the machine's libm and CPU (glibc
picks an FMA variant by CPU features), against the rule "the same scenario and seed give the
same numbers on any machine". This one is written with ``+ - * /``, correctly rounded
``sqrt``, comparisons, selects, ``abs`` and ``copysign`` only, no library call and no fused
multiply-add (numba without ``fastmath`` does not contract): the same bits on every machine,
compiled or as pure Python (``NUMBA_DISABLE_JIT=1``), scalar or in a loop over lanes, which
LLVM vectorises (every case is computed and the result selected). The plant's Euler angles
(:func:`mfcbench.dynamics.attitude.rot_to_euler`, three atan2 per step) use it: the
vectorised loop converts every lane of a block in one such loop.

Method and coefficients: fdlibm (Sun Microsystems, 1993; the FreeBSD msun revisions), own code:
s_atan.c (argument reduced to |t| < 7/16 around atan(0.5), atan(1), atan(1.5), atan(inf), a
degree-22 odd polynomial) on |y|/|x|, and e_atan2.c's quadrant correction pi - z carried with
pi's low part. Maximum error against mpmath (tests/test_trig.py: all quadrants, uniform and
log-uniform magnitudes, the interval ends of the reduction): 1.35 ulp of the correctly rounded
result (y/x is rounded once before atan); glibc's is correctly rounded, so the two differ in
the last bit for part of the arguments.

Special values as C99 Annex F.10.1.4: signed zeros (atan2(+-0, -0) = +-pi, atan2(+-0, +0) =
+-0, atan2(+-0, x < 0) = +-pi), infinities (atan2(+-inf, -inf) = +-3pi/4, atan2(+-y, -inf) =
+-pi, ...) and nan.

The public function is inlined into its callers at numba IR level
(:func:`mfcbench._jit.inline_leaf`), its helper is a :func:`mfcbench._jit.piece` call that LLVM
inlines.
"""

from __future__ import annotations

import math

from ._jit import inline_leaf, piece

__all__ = ["atan2"]

# s_atan.c
_ATAN_HI0 = 4.63647609000806093515e-01  # atan(0.5)
_ATAN_HI1 = 7.85398163397448278999e-01  # atan(1)
_ATAN_HI2 = 9.82793723247329054082e-01  # atan(1.5)
_ATAN_HI3 = 1.57079632679489655800e00  # atan(inf)
_ATAN_LO0 = 2.26987774529616870924e-17
_ATAN_LO1 = 3.06161699786838301793e-17
_ATAN_LO2 = 1.39033110312309984516e-17
_ATAN_LO3 = 6.12323399573676603587e-17
_AT0 = 3.33333333333329318027e-01
_AT1 = -1.99999999998764832476e-01
_AT2 = 1.42857142725034663711e-01
_AT3 = -1.11111104054623557880e-01
_AT4 = 9.09088713343650656196e-02
_AT5 = -7.69187620504482999495e-02
_AT6 = 6.66107313738753120669e-02
_AT7 = -5.83357013379057348645e-02
_AT8 = 4.97687799461593236017e-02
_AT9 = -3.65315727442169155270e-02
_AT10 = 1.62858201153657823623e-02
_PI = 3.1415926535897931160e00
_PI_LO = 1.2246467991473531772e-16
_3PIO4 = 2.356194490192344836998e00
_PIO4 = _ATAN_HI1  # pi/4 = atan(1)


@piece
def _atan_parts(t):
    """atan t = hi + corr for t >= 0 (fdlibm s_atan.c; hi one of atan(0), atan(0.5), atan(1),
    atan(1.5), atan(inf), corr the rest), so that pi - atan t can be summed with pi's low
    part. t = inf gives atan(inf)."""
    c1 = t < 0.4375
    c2 = t < 0.6875
    c3 = t < 1.1875
    c4 = t < 2.4375
    num = t if c1 else (2.0 * t - 1.0 if c2 else (t - 1.0 if c3 else (t - 1.5 if c4 else -1.0)))
    den = 1.0 if c1 else (2.0 + t if c2 else (t + 1.0 if c3 else (1.0 + 1.5 * t if c4 else t)))
    hi = (
        0.0
        if c1
        else (_ATAN_HI0 if c2 else (_ATAN_HI1 if c3 else (_ATAN_HI2 if c4 else _ATAN_HI3)))
    )
    lo = (
        0.0
        if c1
        else (_ATAN_LO0 if c2 else (_ATAN_LO1 if c3 else (_ATAN_LO2 if c4 else _ATAN_LO3)))
    )
    xr = num / den
    z = xr * xr
    w = z * z
    s1 = z * (_AT0 + w * (_AT2 + w * (_AT4 + w * (_AT6 + w * (_AT8 + w * _AT10)))))
    s2 = w * (_AT1 + w * (_AT3 + w * (_AT5 + w * (_AT7 + w * _AT9))))
    corr = xr - (xr * (s1 + s2) - lo)
    return hi, corr


@inline_leaf
def atan2(y, x):
    """The angle [rad] of the point (x, y), in [-pi, pi], as C99's atan2 (Annex F.10.1.4)."""
    ax = abs(x)
    ay = abs(y)
    both_zero = ax == 0.0 and ay == 0.0
    both_inf = ax == math.inf and ay == math.inf
    x_zero = ax == 0.0 and ay != 0.0  # +-pi/2, for either sign of x
    safe = both_zero or both_inf or x_zero
    num = (0.0 if both_zero else 1.0) if safe else ay
    den = 1.0 if safe else ax
    hi, corr = _atan_parts(num / den)
    x_neg = math.copysign(1.0, x) < 0.0
    a = ((_PI - hi) + (_PI_LO - corr)) if x_neg else (hi + corr)
    a = (_3PIO4 if x_neg else _PIO4) if both_inf else a
    a = _ATAN_HI3 if x_zero else a
    a = math.copysign(a, y)
    return x + y if (x != x or y != y) else a
