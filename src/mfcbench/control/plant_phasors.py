"""The sampled plant of a loop as phasors: a linear plant x' = A x + b w (the channel's double
integrator behind the first-order motor) under the controller's zero-order hold with an input
delay of whole simulation steps, discretised exactly (matrix exponential over each simulation
step, Van Loan's block form), its sampled states per unit held input on z = exp(j w T)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .law_phasors import CArray


def _expm_small(a: NDArray[np.float64], t: float) -> NDArray[np.float64]:
    """Matrix exponential of a small matrix (scaling and squaring of a Taylor series)."""
    n = a.shape[0]
    norm = float(np.max(np.sum(np.abs(a), axis=1))) * t
    s = max(0, math.ceil(math.log2(norm)) + 1) if norm > 0.5 else 0
    m = a * (t / 2**s)
    out = np.eye(n)
    term = np.eye(n)
    for k in range(1, 20):
        term = term @ m / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


#: plant_response's results by their inputs: the derived-gains search and the margin check ask
#: for the same few plants (one per channel model, period and delay) hundreds of times.
_PLANT_RESPONSES: dict[tuple[object, ...], tuple[CArray, CArray]] = {}


def plant_response(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    zi: CArray,
    dt: float,
    substeps: int,
    delay_steps: int,
) -> tuple[CArray, CArray]:
    """Sampled states X(z) per unit held input (X: (F, n)) of x' = A x + b w under a ZOH at
    dt = substeps h, the input delayed by delay_steps simulation steps h; and the input that
    acts just before each sample, as a phasor (the oracle acceleration of a lag-free plant).
    Memoised on the inputs' bytes; the arrays returned are read-only."""
    key = (a.shape, a.tobytes(), b.tobytes(), zi.tobytes(), float(dt), int(substeps),
           int(delay_steps))  # fmt: skip
    found = _PLANT_RESPONSES.get(key)
    if found is None:
        if len(_PLANT_RESPONSES) >= 256:
            _PLANT_RESPONSES.clear()
        x, last = _plant_response(a, b, zi, dt, substeps, delay_steps)
        x.setflags(write=False)
        last.setflags(write=False)
        found = _PLANT_RESPONSES[key] = (x, last)
    return found


def _plant_response(
    a: NDArray[np.float64],
    b: NDArray[np.float64],
    zi: CArray,
    dt: float,
    substeps: int,
    delay_steps: int,
) -> tuple[CArray, CArray]:
    """:func:`plant_response` computed (not memoised)."""
    n = a.shape[0]
    h = dt / substeps
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = a
    big[:n, n] = b

    def held(span: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(e^{A T}, int_0^T e^{A s} b ds) for T = span (Van Loan's block exponential)."""
        e = _expm_small(big, span)
        return e[:n, :n], e[:n, n]

    # The input of sub-interval j (j h .. (j+1) h) is the sample lags[j] controller periods old,
    # lags[j] = ceil((D - j) / S) = D // S + (j < D % S): two runs of equal lag at most. A run
    # [j0, j1) adds z^-lag e^{A (S - j1) h} int_0^{(j1 - j0) h} e^{A s} b ds (the sum over its
    # sub-intervals in closed form, whatever the number of simulation steps per sample).
    whole, rest = divmod(delay_steps, substeps)
    runs = [(0, rest, whole + 1), (rest, substeps, whole)]
    acc_b = np.zeros((zi.size, n), dtype=complex)
    for j0, j1, lag in runs:
        if j1 > j0:
            after, _ = held((substeps - j1) * h)
            _, gain = held((j1 - j0) * h)
            acc_b += np.outer(zi**lag, after @ gain)
    ad, _ = held(dt)
    lags_last = whole
    z = 1.0 / zi
    mats = z[:, None, None] * np.eye(n)[None] - ad[None]
    x = np.linalg.solve(mats, acc_b[:, :, None])[:, :, 0]
    last_input: CArray = zi ** (1 + lags_last)
    return x.astype(np.complex128), last_input


def channel_plant(tau: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """y'' = a, tau a' = w - a (states y, y', a); tau = 0: y'' = w (states y, y')."""
    if tau > 0:
        a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0 / tau]])
        return a, np.array([0.0, 0.0, 1.0 / tau])
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([0.0, 1.0])
