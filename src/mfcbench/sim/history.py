"""History rows of the closed loop, every history stride (columns: contracts.H_*).

Reads truth (NT,), rotor (nmax,) from the plant stage, the reference row, the controller's diag,
the applied inputs u (4,), the running energy [J] and the last estimation error ee (NEE,);
writes one row of out_hist (B, rows, NH_FIXED + nmax).
"""

from __future__ import annotations

import numpy as np

from .._jit import inline_leaf, leaf_kernel
from ..references.base import REF_POS, REF_YAW
from .contracts import (
    DG_FHAT,
    DG_PHI_R,
    DG_SLIDE,
    DG_THETA_R,
    H_ENERGY,
    H_EST,
    H_FHAT,
    H_OMEGA,
    H_PHI_R,
    H_POWER,
    H_REF_POS,
    H_REF_YAW,
    H_SLIDE,
    H_T,
    H_THETA_R,
    H_U,
    NH_FIXED,
    T_POWER,
)

__all__ = ["history_fill_nan", "write_history"]


@leaf_kernel
def write_history(h, b, row, t, truth, rotor, n, ref, i, diag, u, energy, ee):
    """Row ``row`` of run b at time t [s], reference row i."""
    h[b, row, H_T] = t
    for k in range(12):
        h[b, row, 1 + k] = truth[k]
    for k in range(3):
        h[b, row, H_REF_POS + k] = ref[i, REF_POS + k]
    h[b, row, H_REF_YAW] = ref[i, REF_YAW]
    h[b, row, H_PHI_R] = diag[DG_PHI_R]
    h[b, row, H_THETA_R] = diag[DG_THETA_R]
    for k in range(4):
        h[b, row, H_U + k] = u[k]
    h[b, row, H_POWER] = truth[T_POWER]
    h[b, row, H_ENERGY] = energy
    for ch in range(6):
        h[b, row, H_FHAT + ch] = diag[DG_FHAT + ch]
        h[b, row, H_SLIDE + ch] = diag[DG_SLIDE + ch]
    for k in range(7):
        h[b, row, H_EST + k] = ee[k]
    for i2 in range(h.shape[2] - NH_FIXED):
        h[b, row, H_OMEGA + i2] = rotor[i2] if i2 < n else 0.0


@inline_leaf
def history_fill_nan(h, b, row, stride, dt):
    """Rows from ``row`` on repeat NaN (a diverged run: plots show the gap), with their times."""
    for r2 in range(row, h.shape[1]):
        for c2 in range(h.shape[2]):
            h[b, r2, c2] = np.nan
        h[b, r2, H_T] = r2 * stride * dt
