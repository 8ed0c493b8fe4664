"""The run's own generator (mfcbench.sensors.rng) against numba's np.random: the same numbers
bit for bit for any seed (numba keeps the seed's low 32 bits), any mix of the three draws the
loops use, past the twister's 624-word refill, and with the polar method's cached variate."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from mfcbench.sensors.gauss import gauss
from mfcbench.sensors.rng import (
    new_states,
    rng_bits39,
    rng_random,
    rng_seed,
    rng_standard_normal,
)


@numba.njit(cache=False)
def _numba_draws(seed, kinds):  # type: ignore[no-untyped-def]
    np.random.seed(seed)  # noqa: NPY002 (numba's generator: the reference)
    out = np.empty(kinds.shape[0])
    for i in range(kinds.shape[0]):
        if kinds[i] == 0:
            out[i] = np.random.random()  # noqa: NPY002 (numba's generator: the reference)
        elif kinds[i] == 1:
            out[i] = np.random.randint(0, 549755813888)  # noqa: NPY002 (numba's generator: the reference)
        else:
            out[i] = np.random.standard_normal()  # noqa: NPY002 (numba's generator: the reference)
    return out


@numba.njit(cache=False)
def _own_draws(st, seed, kinds):  # type: ignore[no-untyped-def]
    rng_seed(st, seed)
    out = np.empty(kinds.shape[0])
    for i in range(kinds.shape[0]):
        if kinds[i] == 0:
            out[i] = rng_random(st)
        elif kinds[i] == 1:
            out[i] = rng_bits39(st)
        else:
            out[i] = rng_standard_normal(st)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2024, 2**32 + 7, -3, 2**40 + 99])
def test_the_same_numbers_as_numbas_generator(seed: int) -> None:
    kinds = np.random.default_rng(abs(seed) % 1000).integers(0, 3, 3000)  # > 624 words
    st = new_states(1)[0]
    ref = _numba_draws(seed, kinds)
    own = _own_draws(st, seed, kinds)
    assert np.array_equal(ref, own)
    assert len(np.unique(ref)) > 2900


@numba.njit(cache=False)
def _interleaved(states, n):  # type: ignore[no-untyped-def]
    out = np.empty((states.shape[0], n))
    for k in range(n):
        for j in range(states.shape[0]):
            out[j, k] = gauss(states[j])
    return out


@numba.njit(cache=False)
def _alone(st, n):  # type: ignore[no-untyped-def]
    out = np.empty(n)
    for k in range(n):
        out[k] = gauss(st)
    return out


def test_interleaved_states_keep_their_own_sequences() -> None:
    """Draws of three runs interleaved on one thread equal each run's draws alone: what the
    vectorised loop relies on; and the ziggurat's variates have unit variance."""
    states = new_states(3)
    for j, seed in enumerate((5, 6, 5)):
        rng_seed(states[j], seed)
    mixed = _interleaved(states, 4000)
    st = new_states(1)[0]
    for j, seed in enumerate((5, 6, 5)):
        rng_seed(st, seed)
        assert np.array_equal(mixed[j], _alone(st, 4000))
    assert np.array_equal(mixed[0], mixed[2]) and not np.array_equal(mixed[0], mixed[1])
    assert abs(np.mean(mixed)) < 0.05 and abs(np.var(mixed) - 1.0) < 0.05
