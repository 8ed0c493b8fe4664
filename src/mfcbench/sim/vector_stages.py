"""Lane versions of the per-step stages for the vectorised closed loop
(:mod:`mfcbench.sim.vector_loop`): the block scratch loaders, the plant stage's truth read
straight from the block scratch, and the true-state metrics of every step.

Each lane function does the floating-point operations of its staged-loop counterpart in the
same order (no fast-math), so that a run's truth, metrics and history equal the staged loop's
bit for bit:

- :func:`make_truth_lane` -> ``truth_lane``: :func:`mfcbench.dynamics.plant_stage.plant_truth`
  (full model, eq. 1 Euler angles from the quaternion, eq. 3 Euler rates, rotor power) of lane j,
  reading the state rows of the block scratch (no copy of the state into a per-lane vector);
- :func:`allocation_lane`: the allocation stage (eq. 18) when nothing saturates on a mixer
  without null space (the caller runs :func:`mfcbench.airframe.allocation.allocation_stage`
  otherwise);
- :func:`tracking_lane`: :func:`mfcbench.sim.metrics_stage.true_state_metrics` without the
  step-response part (the caller runs it when the run has step events).

The per-step ones (truth_lane, tracking_lane, allocation_lane) are inlined into the
block kernel at numba IR level, so no call or array-struct passing is left per lane and step;
the others (loaders, accelerations: closures over the compile-time rotor count and block size)
are ordinary compiled calls (:func:`mfcbench._jit.nested_leaf`), which LLVM inlines where that
pays, and which numba does not type and lower again inside the block kernel.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._jit import inline_leaf, nested_leaf
from ..angles import wrap_angle
from ..control.layout import NCS
from ..dynamics import batch as bk
from ..dynamics import indices as ix
from ..dynamics.attitude import euler_rates, quat_to_euler, quat_to_rot
from ..dynamics.model import motor_rate
from ..dynamics.truth import euler_accel
from ..estimation.layout import EB_W, NES
from ..metrics import (
    E_PHI,
    E_POS,
    E_PSI,
    E_THETA,
    E_X,
    E_Y,
    E_Z,
    M_ENERGY,
    M_FINAL,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_MAXABS,
    M_PEAK_POWER,
    M_SS,
    M_SS_DURATION,
    N_SS,
    N_TRACK,
    NSR,
)
from ..references.base import REF_POS, REF_YAW
from ..sensors.layout import NSS, RING_W
from ..sensors.rng import new_states
from .contracts import (
    DG_PHI_R,
    DG_THETA_R,
    NDIAG,
    NMEAS,
    NSENS,
    NT,
    NTM,
    NXH,
    T_ACC,
    T_EUL,
    T_EUL_ACC,
    T_EUL_RATE,
    T_POS,
    T_POWER,
    T_RATE,
    T_SPF,
    T_VEL,
)
from .metrics_stage import MS_POWER_PREV, NEE, NMS

__all__ = [
    "NLF",
    "NLI",
    "allocation_lane",
    "ideal_sensing_init",
    "lane_arrays",
    "make_accel_lanes",
    "make_loaders",
    "make_truth_lane",
    "null_is_zero",
    "tracking_lane",
]


# per-lane scalars lf (vb, NLF)
LF_ACTIVE = 0  # 1 while the run is simulated (0: padded lane, or stopped after divergence)
LF_FAULTED = 1
LF_MIX = 2  # mixer in use: 0 healthy, 1 fault (after a re-allocation)
LF_ROW = 3  # next history row
LF_T1 = 4  # end time of the last step [s]
LF_DIVERGED = 5
NLF = 6

# per-lane integers li (vb, NLI): the run's step counts and the next step of each periodic
# stage (counters instead of an integer division per lane and step)
LI_CTRL = 0  # simulation steps per controller sample
LI_NEXT_CTRL = 1  # next step with a controller sample
LI_SAMPLE = 2  # index of the next controller sample
LI_MEAS = 3  # simulation steps per ideal measurement
LI_NEXT_MEAS = 4  # next step with an ideal measurement
LI_DA = 5  # actuator delay [steps]
LI_STRIDE = 6  # history stride [steps]
LI_NEXT_HIST = 7  # next value of step + 1 with a history row
LI_NEV = 8  # step events of the run (step-response metrics)
LI_KSS = 9  # first step of the steady-state window
LI_NROT = 10  # rotors of the vehicle
LI_MOTOR = 11  # 1 with the first-order motor model
LI_NULL0 = 12  # 1 when the healthy mixer has no null space (allocation_lane applies), 13: fault
LI_SPF = 14  # simulation steps per specific-force evaluation for the IMU (0: never)
LI_NEXT_SPF = 15  # next step with a specific-force evaluation
LI_DC = 16  # controller compute delay [steps]
LI_FILTER = 17  # 1 with realistic sensors and a filter estimator, 0 with estimation: ideal
LI_ORACLE = 18  # 1 with the exact (oracle) differentiator
LI_NOW = 19  # this step's events: NOW_SAMPLE | NOW_SPF | NOW_ACC
LI_RATES = 20  # 1 when a stage reads the true Euler rates (NEED_EUL_RATE, or the oracle)
NLI = 21

NOW_SAMPLE = 1  # a controller sample
NOW_SPF = 2  # the specific force for the IMU
NOW_ACC = 4  # the accelerations for the oracle


def make_loaders(nr: int, vb: int) -> tuple[Any, Any]:
    """(load_rotors, load_params): copy a run's rotor table and plant vector into lane j of the
    block scratch (rows of :func:`mfcbench.dynamics.batch.scratch_layout`)."""
    s_p = bk.scratch_layout(nr)[3]
    s_r = bk.scratch_layout(nr)[4]

    @nested_leaf
    def load_rotors(s, j, rot_b, n):
        """Rotor table rows of lane j from rot_b (nmax, NRC) (as dynamics.batch_run.pack_batch)."""
        for i in range(nr):
            live = i < n
            s[(s_r + i * bk.NBR + bk.BR_X) * vb + j] = rot_b[i, ix.R_X] if live else 0.0
            s[(s_r + i * bk.NBR + bk.BR_Y) * vb + j] = rot_b[i, ix.R_Y] if live else 0.0
            s[(s_r + i * bk.NBR + bk.BR_SPIN) * vb + j] = rot_b[i, ix.R_SPIN] if live else 0.0
            s[(s_r + i * bk.NBR + bk.BR_B) * vb + j] = rot_b[i, ix.R_B] if live else 0.0
            s[(s_r + i * bk.NBR + bk.BR_D) * vb + j] = rot_b[i, ix.R_D] if live else 0.0
            s[(s_r + i * bk.NBR + bk.BR_ACTIVE) * vb + j] = 1.0 if live else 0.0

    @nested_leaf
    def load_params(s, j, pb):
        """Parameter rows (dynamics.batch BP_*) of lane j from the plant vector pb (NP,)."""
        flags = int(pb[ix.P_FLAGS])
        motor = 1.0 if flags & ix.EFFECT_MOTOR else 0.0
        q = s_p * vb + j
        s[q + bk.BP_MASS * vb] = pb[ix.P_MASS]
        s[q + bk.BP_IX * vb] = pb[ix.P_IX]
        s[q + (bk.BP_IX + 1) * vb] = pb[ix.P_IY]
        s[q + (bk.BP_IX + 2) * vb] = pb[ix.P_IZ]
        s[q + bk.BP_JR * vb] = pb[ix.P_JR]
        s[q + bk.BP_G * vb] = pb[ix.P_G]
        s[q + bk.BP_TAU * vb] = pb[ix.P_TAU] if motor > 0.5 else 1.0
        s[q + bk.BP_KH * vb] = pb[ix.P_KH]
        s[q + (bk.BP_KH + 1) * vb] = pb[ix.P_KZ]
        s[q + (bk.BP_KH + 2) * vb] = pb[ix.P_KLIFT]
        s[q + (bk.BP_KH + 3) * vb] = pb[ix.P_KFLAP]
        s[q + (bk.BP_KH + 4) * vb] = pb[ix.P_KR]
        s[q + bk.BP_CDA * vb] = pb[ix.P_CDA_X]
        s[q + (bk.BP_CDA + 1) * vb] = pb[ix.P_CDA_Y]
        s[q + (bk.BP_CDA + 2) * vb] = pb[ix.P_CDA_Z]
        s[q + bk.BP_RHO * vb] = pb[ix.P_RHO]
        s[q + bk.BP_WMIN * vb] = pb[ix.P_OMEGA_MIN]
        s[q + bk.BP_WMAX * vb] = pb[ix.P_OMEGA_MAX]
        s[q + bk.BP_ON * vb] = 1.0 if flags & ix.EFFECT_HUB_FORCE else 0.0
        s[q + (bk.BP_ON + 1) * vb] = 1.0 if flags & ix.EFFECT_HUB_MOMENT else 0.0
        s[q + (bk.BP_ON + 2) * vb] = 1.0 if flags & ix.EFFECT_AXIAL_DRAG else 0.0
        s[q + (bk.BP_ON + 3) * vb] = 1.0 if flags & ix.EFFECT_TRANSLATIONAL_LIFT else 0.0
        s[q + (bk.BP_ON + 4) * vb] = 1.0 if flags & ix.EFFECT_FLAPPING else 0.0
        s[q + (bk.BP_ON + 5) * vb] = 1.0 if flags & ix.EFFECT_ROLLING_MOMENT else 0.0
        s[q + bk.BP_GYRO * vb] = 1.0 if flags & ix.EFFECT_GYRO else 0.0
        s[q + bk.BP_DRAG * vb] = 1.0 if flags & ix.EFFECT_FRAME_DRAG else 0.0
        s[q + bk.BP_MOTOR * vb] = motor

    return load_rotors, load_params


def make_truth_lane(nr: int, vb: int) -> tuple[Any, Any]:
    """``(euler_block, truth_lane)``. ``euler_block(s, eul)``: the Euler angles (phi, theta,
    psi) [rad] of eq. (1) of every lane's state quaternion in the block scratch s, into eul
    (3, vb): one loop over the lanes, which LLVM vectorises (the arctangents are
    :func:`mfcbench.trig.atan2`, no libm call; angle-major rows, because stores interleaved by
    lane, eul (vb, 3), kept the loop scalar), the same function of the same numbers as the
    staged loop's plant stage: the same bits. ``truth_lane(s, j, n, motor, rot_b, omega_in,
    eul, truth, rotor, rates) -> finite``: plant_truth of the full model for lane j of the
    block scratch s (state rows at ``s_x``) with its angles eul[:, j] from euler_block:
    truth (NT,) slots T_POS .. T_SPF and T_POWER [W], rotor (nr,) the rotor speeds that act
    [rad/s]; False when the state holds a non-finite value. The Euler rates T_EUL_RATE (eq. 3)
    only when ``rates``: no stage of the vectorised loop reads them but the oracle's Euler
    accelerations (the ideal estimate, the sensors, metrics and history do not), and without a
    reader they are two sine-cosine pairs per step for nothing (they keep the run start's
    values)."""
    s_x = bk.scratch_layout(nr)[0]
    nx = ix.NX_BODY + nr

    @nested_leaf
    def euler_block(s, eul):
        q = (s_x + ix.X_QUAT) * vb
        # eul's length (vb), not the constant vb: with a constant trip count of 4 LLVM
        # unrolls the loop and leaves it scalar
        for j in range(eul.shape[1]):
            phi, theta, psi = quat_to_euler(
                s[q + j], s[q + vb + j], s[q + 2 * vb + j], s[q + 3 * vb + j]
            )
            eul[0, j] = phi
            eul[1, j] = theta
            eul[2, j] = psi

    @inline_leaf
    def truth_lane(s, j, n, motor, rot_b, omega_in, eul, truth, rotor, rates):
        q = s_x * vb + j
        for k in range(3):
            truth[T_POS + k] = s[q + (ix.X_POS + k) * vb]
            truth[T_VEL + k] = s[q + (ix.X_VEL + k) * vb]
            truth[T_RATE + k] = s[q + (ix.X_RATE + k) * vb]
        phi = eul[0, j]
        theta = eul[1, j]
        psi = eul[2, j]
        if rates:
            d1, d2, d3 = euler_rates(
                phi, theta, truth[T_RATE], truth[T_RATE + 1], truth[T_RATE + 2]
            )
            truth[T_EUL_RATE] = d1
            truth[T_EUL_RATE + 1] = d2
            truth[T_EUL_RATE + 2] = d3
        truth[T_EUL] = phi
        truth[T_EUL + 1] = theta
        truth[T_EUL + 2] = psi
        for k in range(3):
            truth[T_SPF + k] = 0.0
        pw = 0.0
        for i in range(n):
            w = s[q + (ix.X_OMEGA + i) * vb] if motor else omega_in[i]
            rotor[i] = w
            pw += rot_b[i, ix.R_D] * w * w * abs(w)
        for i in range(n, nr):
            rotor[i] = 0.0
        truth[T_POWER] = pw
        finite = True
        for k in range(nx):
            if not math.isfinite(s[q + k * vb]):
                finite = False
        return finite

    return euler_block, truth_lane


def make_accel_lanes(nr: int, vb: int) -> tuple[Any, Any, Any]:
    """(spf_lane, acc_lane, motor_rows_lane) for lane j of a block scratch whose ks rows hold
    k1 = dx/dt at x (stage 0 of :func:`mfcbench.dynamics.batch.make_rk4_parts`, the very
    numbers of :func:`mfcbench.dynamics.model.derivatives`):

    - ``spf_lane(s, j, g, truth)``: truth[T_SPF] = R^T (a + g e3) in R_B [m/s^2], R from the
      quaternion of x, as :func:`mfcbench.dynamics.plant_stage.plant_accelerations`;
    - ``acc_lane(s, j, pb, dx, truth)``: dx (nx,) = k1, truth[T_ACC] [m/s^2] and
      truth[T_EUL_ACC] [rad/s^2] (eq. 3 differentiated), as plant_accelerations with NEED_ACC;
    - ``motor_rows_lane(s, j, omega_in, dt)``: the command changed after stage 0 (first-order
      motors): the motor rows of k1 and of xs = x + dt/2 k1 again, with stage 0's operations
      (:func:`mfcbench.dynamics.plant_stage.plant_command_changed`)."""
    s_x, s_xs, s_ks, s_p, s_r = bk.scratch_layout(nr)[:5]
    nx = ix.NX_BODY + nr

    @nested_leaf
    def spf_lane(s, j, g, truth):
        q = s_x * vb + j
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = quat_to_rot(
            s[q + ix.X_QUAT * vb],
            s[q + (ix.X_QUAT + 1) * vb],
            s[q + (ix.X_QUAT + 2) * vb],
            s[q + (ix.X_QUAT + 3) * vb],
        )
        k = s_ks * vb + j
        ax = s[k + ix.X_VEL * vb]
        ay = s[k + (ix.X_VEL + 1) * vb]
        az = s[k + (ix.X_VEL + 2) * vb] + g
        truth[T_SPF] = r00 * ax + r10 * ay + r20 * az
        truth[T_SPF + 1] = r01 * ax + r11 * ay + r21 * az
        truth[T_SPF + 2] = r02 * ax + r12 * ay + r22 * az

    @nested_leaf
    def acc_lane(s, j, pb, dx, truth):
        for k in range(nx):
            dx[k] = s[(s_ks + k) * vb + j]
        for k in range(3):
            truth[T_ACC + k] = dx[ix.X_VEL + k]
        a1, a2, a3 = euler_accel(truth, pb, dx)
        truth[T_EUL_ACC] = a1
        truth[T_EUL_ACC + 1] = a2
        truth[T_EUL_ACC + 2] = a3

    @nested_leaf
    def motor_rows_lane(s, j, omega_in, dt):
        p0 = s_p * vb + j
        wmin = s[p0 + bk.BP_WMIN * vb]
        wmax = s[p0 + bk.BP_WMAX * vb]
        tau = s[p0 + bk.BP_TAU * vb]
        emot = s[p0 + bk.BP_MOTOR * vb]
        cin = 0.5 * dt
        for i in range(nr):
            k = ix.X_OMEGA + i
            xo = s[(s_x + k) * vb + j]
            dw = motor_rate(omega_in[i], xo, wmin, wmax, tau)
            dw = dw * (emot * s[(s_r + i * bk.NBR + bk.BR_ACTIVE) * vb + j])
            s[(s_ks + k) * vb + j] = dw
            s[(s_xs + k) * vb + j] = xo + cin * dw

    return spf_lane, acc_lane, motor_rows_lane


@inline_leaf
def tracking_lane(metrics, b, ms, truth, ref, i, diag, e, e_prev, dt, t0, t1, in_window):
    """true_state_metrics' tracking errors at reference row i, power and energy, the
    steady-state window (``in_window``) and the whole-run trapezoids on [t0, t1] [s] (e_prev
    takes e): the operations of metrics_stage.tracking_errors, power_metrics,
    accumulate_window and accumulate_tracking, in their order."""
    ex = ref[i, REF_POS] - truth[T_POS]
    ey = ref[i, REF_POS + 1] - truth[T_POS + 1]
    ez = ref[i, REF_POS + 2] - truth[T_POS + 2]
    e[E_X] = ex
    e[E_Y] = ey
    e[E_Z] = ez
    e[E_PSI] = wrap_angle(ref[i, REF_YAW] - truth[T_EUL + 2])
    e[E_POS] = math.sqrt(ex * ex + ey * ey + ez * ez)
    e[E_PHI] = diag[DG_PHI_R] - truth[T_EUL]
    e[E_THETA] = diag[DG_THETA_R] - truth[T_EUL + 1]
    pw = truth[T_POWER]
    metrics[b, M_ENERGY] += 0.5 * dt * (pw + ms[MS_POWER_PREV])
    ms[MS_POWER_PREV] = pw
    if pw > metrics[b, M_PEAK_POWER]:
        metrics[b, M_PEAK_POWER] = pw
    half = 0.5 * (t1 - t0)
    if in_window:
        for c in range(7):
            base = M_SS + c * N_SS
            a0 = abs(e_prev[c])
            a1 = abs(e[c])
            metrics[b, base] += half * (e_prev[c] * e_prev[c] + e[c] * e[c])
            metrics[b, base + 1] += half * (a0 + a1)
            metrics[b, base + 2] += half * (t0 * a0 + t1 * a1)
            if max(a0, a1) > metrics[b, base + 3]:
                metrics[b, base + 3] = max(a0, a1)
        metrics[b, M_SS_DURATION] += t1 - t0
    for c in range(7):
        base = c * N_TRACK
        a0 = abs(e_prev[c])
        a1 = abs(e[c])
        metrics[b, base + M_ISE] += half * (e_prev[c] * e_prev[c] + e[c] * e[c])
        metrics[b, base + M_IAE] += half * (a0 + a1)
        metrics[b, base + M_ITAE] += half * (t0 * a0 + t1 * a1)
        if max(a0, a1) > metrics[b, base + M_MAXABS]:
            metrics[b, base + M_MAXABS] = max(a0, a1)
        metrics[b, base + M_FINAL] = a1
        e_prev[c] = e[c]


def lane_arrays(
    vb: int,
    nx: int,
    nmax: int,
    nw: int,
    nev: int,
    depth: int,
    nd: int,
    ring_depth: int = 1,
    eb_depth: int = 1,
    cq_depth: int = 1,
) -> list:
    """The per-lane stage arrays of one block (leading dimension vb), in the block kernel's
    order: depth of the actuator delay line, then (the batch's largest) depths of the sensor
    delay lines, the estimator buffers and the compute-delay queue."""
    ncmd = max(nmax, 4)
    z = np.zeros
    return [
        z((vb, NLF)),
        np.zeros((vb, NLI), dtype=np.int64),
        z((vb, nx)),
        z((vb, nx)),
        z((vb, NT)),
        z((vb, nmax)),
        z((vb, NMEAS)),
        z((vb, NSENS)),
        z((vb, NSENS)),
        z((vb, NXH)),
        z((vb, ncmd)),
        z((vb, NDIAG)),
        z((vb, nmax)),
        z((vb, nmax)),
        z((vb, nmax)),
        z((vb, nmax)),
        z((vb, 4)),
        z((vb, 4)),
        z((vb, 4, nmax)),
        z((vb, 6, NCS)),
        z((vb, 1)),
        z((vb, 6, nw)),
        z((vb, 6, nw)),
        z((vb, 6, nw)),
        z((vb, 3)),
        z((vb, depth, nmax)),
        z((vb, 7)),
        z((vb, 7)),
        z((vb, NMS)),
        z((vb, NEE)),
        z((vb, 3)),
        z((vb, max(nev, 1), NSR)),
        z((vb, nd)),
        new_states(vb),
        z((vb, NSS)),
        z((vb, NSENS, max(ring_depth, 1), RING_W)),
        z((vb, NES)),
        z((vb, NSENS, max(eb_depth, 1), EB_W)),
        z((vb, NXH)),
        z((vb, max(cq_depth, 1), ncmd + 3)),
        z((vb, ncmd)),
        z((3, vb)),
        np.full((vb, NTM), np.nan),
    ]


@nested_leaf
def ideal_sensing_init(fresh, stamp, xinit, xhat):
    """Run start with ideal estimation: what :func:`mfcbench.sensors.stage.sensors_init` and
    :func:`mfcbench.estimation.stage.estimator_init` leave in fresh, stamp (0) and xhat
    (= xinit[0:NXH]), without their kernels."""
    for i in range(NSENS):
        fresh[i] = 0.0
        stamp[i] = 0.0
    for i in range(NXH):
        xhat[i] = xinit[i]


@nested_leaf
def null_is_zero(null):
    """1 when the null-space basis (n, k) of a mixer is all zeros (no redundant direction:
    a quadrotor, healthy or with weakened rotors), else 0."""
    for i in range(null.shape[0]):
        for j in range(null.shape[1]):
            if null[i, j] != 0.0:
                return 0
    return 1


@inline_leaf
def allocation_lane(cmd, pinv, null, theta, lo, hi, omega_cmd, u_applied):
    """:func:`mfcbench.airframe.allocation.allocation_stage` at LEVEL_U for a mixer whose null
    space is all zeros, when the exact solution of eq. (18) is within the limits (the common,
    unsaturated case): omega_cmd = sqrt(Theta^+ u) and u_applied = Theta omega_cmd^2, with
    allocate_into's operations (its null-space pass adds z null = +0.0 to each Omega^2).
    Returns 1 (not saturated), 0 (saturated: same outputs), or -1 when the exact solution
    leaves the limits, u_applied untouched and omega_cmd[:n] scratch (the caller then runs
    allocation_stage, which writes every rotor's speed)."""
    n = pinv.shape[0]
    nk = null.shape[1]
    for i in range(n):
        v = pinv[i, 0] * cmd[0] + pinv[i, 1] * cmd[1] + pinv[i, 2] * cmd[2] + pinv[i, 3] * cmd[3]
        if nk > 0:
            v += 0.0
        if v < lo[i] - 1e-9 * hi[i] or v > hi[i] * (1 + 1e-12):
            return -1
        omega_cmd[i] = v  # Theta^+ u: Omega^2, its square root below
    for i in range(n):
        omega_cmd[i] = np.sqrt(min(max(omega_cmd[i], lo[i]), hi[i]))
    nmax = omega_cmd.shape[0]
    saturated = 0
    for k in range(4):
        ua = 0.0
        for i in range(nmax):
            ua += theta[k, i] * omega_cmd[i] * omega_cmd[i]
        if abs(ua - cmd[k]) > 1e-6 * (abs(cmd[k]) + 1e-3 * (k == 0) + 1e-6):
            saturated = 1
        u_applied[k] = ua
    return 1 - saturated
