"""The block scratch of the vectorised plant kernels: which row of a block holds what.

The vectorised kernels (the open-loop :mod:`mfcbench.dynamics.batch` and the closed loop
:mod:`mfcbench.sim.vector_loop`) keep their arrays as structure of arrays, vehicles innermost:
parameters ``pb`` (NBP, B) in the BP_* rows, rotor table ``rb`` (nmax, NBR, B) in the BR_*
columns. A block of :data:`BLOCK` vehicles is copied into one scratch array of fixed shape
(rows, BLOCK), row r of lane j at ``s[r vb + j]`` (vb lanes), which stays in the L1/L2 cache for
every step; :func:`scratch_layout` gives the first row of each part. Every row offset is a
constant of the kernel that uses it, so LLVM can prove that the rows do not overlap.

The parameters are those of eqs. (1-10) (units in :mod:`mfcbench.dynamics.indices`); the effect
switches are 0/1 multipliers (no branch in the vehicle loop), a padded rotor slot (BR_ACTIVE 0)
adds nothing.
"""

from __future__ import annotations

from .indices import ND, NX_BODY

__all__ = [
    "BLOCK",
    "BP_CDA",
    "BP_DRAG",
    "BP_G",
    "BP_GYRO",
    "BP_IX",
    "BP_JR",
    "BP_KH",
    "BP_MASS",
    "BP_MOTOR",
    "BP_ON",
    "BP_RHO",
    "BP_TAU",
    "BP_WMAX",
    "BP_WMIN",
    "BR_ACTIVE",
    "BR_B",
    "BR_D",
    "BR_SPIN",
    "BR_X",
    "BR_Y",
    "NBP",
    "NBR",
    "scratch_layout",
    "scratch_rows",
]

# --- parameter rows pb[k, b] ------------------------------------------------------------------
BP_MASS = 0  # m [kg]
BP_IX = 1  # Ix, Iy, Iz [kg m^2] in rows 1-3
BP_JR = 4  # rotor inertia J_r [kg m^2]
BP_G = 5  # gravity [m/s^2]
BP_TAU = 6  # motor time constant [s] (any value > 0 when the motor model is off)
BP_KH = 7  # k_d, k_z, k_h, k_flap, k_r in rows 7-11 (units in indices.py)
BP_CDA = 12  # C_D A along X_B, Y_B, Z_B [m^2] in rows 12-14
BP_RHO = 15  # air density [kg/m^3]
BP_WMIN = 16  # Omega_min [rad/s]
BP_WMAX = 17  # Omega_max [rad/s]
BP_ON = 18  # 0/1: hub force, hub moment, axial drag, translational lift, flapping, rolling
BP_GYRO = 24  # 0/1 gyroscopic moment (eq. 8)
BP_DRAG = 25  # 0/1 frame drag
BP_MOTOR = 26  # 0/1 first-order motor
NBP = 27

# --- rotor table rb[i, k, b] -------------------------------------------------------------------
BR_X = 0  # hub x_i, y_i [m]
BR_Y = 1
BR_SPIN = 2  # S_pi
BR_B = 3  # e_i b_i [N s^2]
BR_D = 4  # e_i d_i [N m s^2]
BR_ACTIVE = 5  # 1 for a rotor, 0 for a padded slot (rotor i >= n of this vehicle)
NBR = 6

BLOCK = 16  # vehicles per block: 16 x 115-170 rows x 8 B = 15-22 kB of scratch, in L1
# (measured on the 2-core Xeon: 16 beats 8, 32 and 64)


def scratch_rows(nr: int) -> int:
    """Rows of a block's scratch: x, xs, ks (13 + nr each), parameters, rotor table, commands,
    disturbances."""
    return 3 * (NX_BODY + nr) + NBP + nr * NBR + nr + ND


def scratch_layout(nr: int) -> tuple[int, int, int, int, int, int, int]:
    """First rows (s_x, s_xs, s_ks, s_p, s_r, s_c, s_d) of a block's scratch for ``nr`` rotor
    slots: state x, RK4 stage state xs, k1 + 2 k2 + 2 k3 + k4, parameters (BP_* rows), rotor
    table (rotor i column c at s_r + i NBR + c), commands Omega_cmd,i [rad/s], disturbances
    (indices.D_* rows). Row r of lane j is s[r vb + j] (vb lanes)."""
    nx = NX_BODY + nr
    s_p = 3 * nx
    s_r = s_p + NBP
    s_c = s_r + nr * NBR
    s_d = s_c + nr
    assert s_d + ND == scratch_rows(nr)
    return 0, nx, 2 * nx, s_p, s_r, s_c, s_d
