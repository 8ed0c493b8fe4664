"""The plant stage of the closed loop: the only code that reads the state vector x.

Reads: x (nx,) (layout :mod:`mfcbench.dynamics.indices`, unit quaternion attitude in the full
model), the plant vector p, the rotor table rot, the rotor commands omega_in (nmax,) [rad/s]
the actuators deliver, the disturbance row dist. Writes: truth (NT,) (layout
:mod:`mfcbench.sim.contracts`; the first 18 slots by :func:`mfcbench.dynamics.truth.truth_into`),
rotor (nmax,) [rad/s]: the rotor speeds that act (motor state with the motor model, else the
command). Rate: every simulation step after the RK4 step (and once at the start); the
accelerations and the specific force on request. Consumers (sensors, metrics, history) see only
truth and rotor, never x.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, leaf_kernel
from ..sim.contracts import NEED_ACC, NEED_SPF, T_ACC, T_EUL_ACC, T_POWER, T_SPF
from .attitude import euler_to_rot, quat_to_rot
from .indices import (
    EFFECT_MOTOR,
    INPUT_DIRECT_U,
    MODEL_SIMPLIFIED,
    P_FLAGS,
    P_G,
    P_INPUT,
    P_MODEL,
    P_NROT,
    P_OMEGA_MAX,
    P_OMEGA_MIN,
    P_TAU,
    R_B,
    R_D,
    X_EUL,
    X_OMEGA,
    X_QUAT,
    X_VEL,
)
from .model import derivatives, motor_rate, rk4_from_k1, rk4_step
from .truth import euler_accel, truth_into

__all__ = [
    "plant_accelerations",
    "plant_command_changed",
    "plant_held_thrust",
    "plant_step",
    "plant_truth",
]


@leaf_kernel
def plant_truth(x, p, rot, omega_in, dist, omega_scratch, dx, truth, rotor):
    """Fill truth and rotor from x; return False when x holds a non-finite value.

    truth[T_POWER] = sum d_i Omega_i^3 [W] (mechanical power of the rotors). The specific force
    is left at 0 (see :func:`plant_accelerations`)."""
    n = int(p[P_NROT])
    motor = (int(p[P_FLAGS]) & EFFECT_MOTOR) != 0
    truth_into(x, p, rot, omega_in, dist, omega_scratch, dx, truth, False)
    pw = 0.0
    for i in range(n):
        w = x[X_OMEGA + i] if motor else omega_in[i]
        rotor[i] = w
        pw += rot[i, R_D] * w * w * abs(w)
    for i in range(n, rotor.shape[0]):
        rotor[i] = 0.0
    truth[T_POWER] = pw
    finite = True
    for k in range(x.shape[0]):
        if not math.isfinite(x[k]):
            finite = False
    return finite


@leaf_kernel
def plant_accelerations(x, p, rot, omega_in, dist, need, omega_scratch, dx, truth):
    """dx = dx/dt at x under the held command, and what ``need`` asks for: with NEED_ACC the
    accelerations truth[T_ACC] (R_E) [m/s^2] and truth[T_EUL_ACC] (eq. 3 differentiated)
    [rad/s^2], with NEED_SPF the specific force R^T (a + g e3) in R_B [m/s^2] (what an
    accelerometer measures)."""
    derivatives(x, p, rot, omega_in, dist, omega_scratch, dx)
    if need & NEED_SPF:
        # R from the state itself (the quaternion: no trigonometry), f = R^T (a + g e3)
        if int(p[P_MODEL]) == MODEL_SIMPLIFIED:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = euler_to_rot(
                x[X_EUL], x[X_EUL + 1], x[X_EUL + 2]
            )
        else:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_to_rot(
                x[X_QUAT], x[X_QUAT + 1], x[X_QUAT + 2], x[X_QUAT + 3]
            )
        ax = dx[X_VEL]
        ay = dx[X_VEL + 1]
        az = dx[X_VEL + 2] + p[P_G]
        truth[T_SPF] = r00 * ax + r10 * ay + r20 * az
        truth[T_SPF + 1] = r01 * ax + r11 * ay + r21 * az
        truth[T_SPF + 2] = r02 * ax + r12 * ay + r22 * az
    if not need & NEED_ACC:
        return
    for k in range(3):
        truth[T_ACC + k] = dx[X_VEL + k]
    a1, a2, a3 = euler_accel(truth, p, dx)
    truth[T_EUL_ACC] = a1
    truth[T_EUL_ACC + 1] = a2
    truth[T_EUL_ACC + 2] = a3


@leaf_kernel
def plant_command_changed(x, p, omega_in, dx):
    """The rotor commands omega_in changed after :func:`plant_accelerations` filled dx at this
    step: with first-order motors the forces and moments come from the motor state, so only
    the motor rows of dx/dt depend on the command; they are evaluated again (the very
    operations of :func:`mfcbench.dynamics.model.derivatives`, so dx equals a fresh evaluation
    bit for bit) and True is returned. Without motor lag (or with u as the input) the whole
    right-hand side depends on the command: nothing is done and False is returned (dx must be
    evaluated again)."""
    flags = int(p[P_FLAGS])
    if (flags & EFFECT_MOTOR) == 0 or int(p[P_INPUT]) == INPUT_DIRECT_U:
        return False
    wmin = p[P_OMEGA_MIN]
    wmax = p[P_OMEGA_MAX]
    tau = p[P_TAU]
    for i in range(int(p[P_NROT])):
        dx[X_OMEGA + i] = motor_rate(omega_in[i], x[X_OMEGA + i], wmin, wmax, tau)
    return True


@inline_leaf
def plant_step(x, dt, p, rot, omega_in, dist, have_dx, dx, k1, k2, k3, k4, xs, omega_scratch):
    """One RK4 step of eqs. (1)-(10) or (19) with omega_in and dist held (in place). With
    ``have_dx``, dx already holds dx/dt at x under the same omega_in, dist and rotor table
    (:func:`plant_accelerations` at this step, before any of them changed): the step's first
    stage reuses it (bit for bit the same step, one right-hand side fewer)."""
    if have_dx:
        rk4_from_k1(x, dt, p, rot, omega_in, dist, dx, k2, k3, k4, xs, omega_scratch)
    else:
        rk4_step(x, dt, p, rot, omega_in, dist, k1, k2, k3, k4, xs, omega_scratch)


@leaf_kernel
def plant_held_thrust(x, p, rot, omega_hold):
    """The rotor speeds the vehicle is held at before t = 0 (the motor state of x0) into
    omega_hold (nmax,), and the thrust they give, sum b_i Omega_i^2 [N] (eq. 14)."""
    n = int(p[P_NROT])
    uz = 0.0
    for i in range(omega_hold.shape[0]):
        omega_hold[i] = x[X_OMEGA + i] if i < n else 0.0
    for i in range(n):
        uz += rot[i, R_B] * omega_hold[i] * omega_hold[i]
    return uz
