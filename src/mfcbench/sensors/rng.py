"""The run's random generator as an array: MT19937 whose state each run carries itself.

Why: numba's ``np.random`` keeps one generator per thread. A thread that flies one run after
another can seed it at each run start, but a loop that steps many runs in lock-step (the
vectorised closed loop) interleaves their draws on one thread. Here the state is a plain
``uint32`` row per run, so every run draws its own sequence wherever and however it is flown.

The numbers are numba's own, bit for bit (tested against numba's ``np.random`` in
tests/test_rng.py): the same seeding (``numba_rnd_init``: Knuth's initialisation of the
Mersenne Twister reference code, Matsumoto and Nishimura, ACM TOMACS 8(1), 1998), the same
tempering, the same 53-bit doubles (``get_next_double``), the same high-bits-first
``randint(0, 2**39)`` and the same polar Box-Muller pair with its cached second value
(``np.random.standard_normal``). Shipped results therefore stay those of the per-thread
generator.

Layout of a state row (``RNG_W`` uint32 words): ``[0, 624)`` the twister's words, ``624`` the
next word's index, ``625`` 1 when a normal variate is cached, ``626:628`` that variate's float64
bits.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import inline_leaf, leaf_kernel

__all__ = [
    "RNG_W",
    "new_states",
    "rng_bits39",
    "rng_random",
    "rng_seed",
    "rng_standard_normal",
]

_N = 624
_M = 397
_MATRIX_A = 0x9908B0DF
_UPPER = 0x80000000
_LOWER = 0x7FFFFFFF
_MASK32 = 0xFFFFFFFF
RNG_INDEX = 624
RNG_HAS_GAUSS = 625
RNG_GAUSS = 626
RNG_W = 628


def new_states(n: int) -> np.ndarray:
    """``n`` unseeded state rows, (n, RNG_W) uint32."""
    return np.zeros((n, RNG_W), dtype=np.uint32)


@leaf_kernel
def rng_seed(st, seed):
    """np.random.seed(seed) of numba: the seed's low 32 bits, Knuth's initialisation."""
    s = seed & _MASK32
    for pos in range(_N):
        st[pos] = s
        s = (1812433253 * (s ^ (s >> 30)) + pos + 1) & _MASK32
    st[RNG_INDEX] = _N
    st[RNG_HAS_GAUSS] = 0
    st[RNG_GAUSS] = 0
    st[RNG_GAUSS + 1] = 0


@leaf_kernel
def _twist(st):
    """The next 624 words (numba_rnd_shuffle)."""
    for i in range(_N - _M):
        y = (np.int64(st[i]) & _UPPER) | (np.int64(st[i + 1]) & _LOWER)
        st[i] = np.int64(st[i + _M]) ^ (y >> 1) ^ ((y & 1) * _MATRIX_A)
    for i in range(_N - _M, _N - 1):
        y = (np.int64(st[i]) & _UPPER) | (np.int64(st[i + 1]) & _LOWER)
        st[i] = np.int64(st[i + _M - _N]) ^ (y >> 1) ^ ((y & 1) * _MATRIX_A)
    y = (np.int64(st[_N - 1]) & _UPPER) | (np.int64(st[0]) & _LOWER)
    st[_N - 1] = np.int64(st[_M - 1]) ^ (y >> 1) ^ ((y & 1) * _MATRIX_A)
    st[RNG_INDEX] = 0


@inline_leaf
def _next32(st):
    """The next tempered 32-bit word (get_next_int32), as an int64 in [0, 2**32)."""
    if st[RNG_INDEX] >= _N:
        _twist(st)
    i = st[RNG_INDEX]
    st[RNG_INDEX] = i + 1
    y = np.int64(st[i])
    y ^= y >> 11
    y ^= (y << 7) & 0x9D2C5680
    y ^= (y << 15) & 0xEFC60000
    y ^= y >> 18
    return y


@inline_leaf
def rng_random(st):
    """np.random.random(): a double in [0, 1) from 53 random bits."""
    a = float(_next32(st) >> 5)
    b = float(_next32(st) >> 6)
    return (a * 67108864.0 + b) / 9007199254740992.0


@leaf_kernel
def rng_bits39(st):
    """np.random.randint(0, 2**39): the 7 high bits drawn first, then the low 32."""
    high = _next32(st) & 0x7F
    low = _next32(st)
    return low + (high << 32)


@leaf_kernel
def rng_standard_normal(st):
    """np.random.standard_normal(): the polar Box-Muller method, one variate of each pair
    cached in the state (Marsaglia and Bray, SIAM Review 6(3), 1964, as numpy's legacy
    generator)."""
    g = st[RNG_GAUSS : RNG_GAUSS + 2].view(np.float64)
    if st[RNG_HAS_GAUSS] != 0:
        st[RNG_HAS_GAUSS] = 0
        return 0.0 + 1.0 * g[0]
    while True:
        x1 = 2.0 * rng_random(st) - 1.0
        x2 = 2.0 * rng_random(st) - 1.0
        r2 = x1 * x1 + x2 * x2
        if r2 < 1.0 and r2 != 0.0:
            break
    f = math.sqrt(-2.0 * math.log(r2) / r2)
    g[0] = f * x1
    st[RNG_HAS_GAUSS] = 1
    return 0.0 + 1.0 * (f * x2)
