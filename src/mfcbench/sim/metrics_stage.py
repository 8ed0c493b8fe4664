"""The metrics stage of the closed loop: every metric on the TRUE state (docs/metrics.md).

Reads truth (NT,) from the plant stage, the reference rows (references.base REF_*), the
controller's diag (NDIAG,) (inner-loop references phi_r, theta_r), the applied inputs u (4,),
xhat (NXH,) from the estimator. Writes the run's row of the metric vector (mfcbench.metrics)
and its own state ms (NMS,). Rates: tracking errors, power and energy every simulation step
(trapezoid), control metrics at every allocation, estimation errors at every controller sample
(the error of the estimate the controller is given, against the truth at that instant);
the steady-state block every step whose start lies in the window [t_ss, T], the step response
(settling time, overshoot) of the true position every step and once at the run's end.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, inlined_kernel, leaf_kernel
from ..angles import attitude_error_angle, wrap_angle
from ..metrics import (
    E_PHI,
    E_POS,
    E_PSI,
    E_THETA,
    E_X,
    E_Y,
    E_Z,
    EST_ATT,
    EST_POS,
    EST_VEL,
    M_CHATTER,
    M_EFFORT,
    M_ENERGY,
    M_EST,
    M_FINAL,
    M_HAS_STEP,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_MAXABS,
    M_OVERSHOOT,
    M_PEAK_POWER,
    M_SETTLING,
    M_SS,
    M_SS_DURATION,
    N_SS,
    N_TRACK,
    SE_P0,
    SE_P1,
    SE_T0,
    SE_T1,
    SR_LAST_OUT,
    SR_OUT_NOW,
    SR_OVER,
    SR_SEEN,
)
from ..references.base import REF_POS, REF_YAW
from .contracts import DG_PHI_R, DG_THETA_R, T_EUL, T_POS, T_POWER, T_VEL, XH_EUL, XH_POS, XH_VEL

__all__ = [
    "accumulate_tracking",
    "accumulate_window",
    "control_metrics",
    "estimation_errors",
    "power_metrics",
    "step_response_finish",
    "step_response_update",
    "tracking_errors",
]

# --- metrics-stage state ms (NMS,) ------------------------------------------------------------
MS_SAT = 0  # controller samples with a saturated input
MS_CTRL = 1  # controller samples (allocations)
MS_POWER_PREV = 2  # rotor power at the previous step [W]
MS_EST_T = 3  # time of the previous estimation-error evaluation [s] (-1: none yet)
NMS = 4
# estimation error vector ee (NEE,): what the history shows and the metrics integrate
EE_POS = 0  # xhat - truth position [m] (3)
EE_VEL = 3  # xhat - truth velocity [m/s] (3)
EE_ATT = 6  # attitude error angle [rad]
EE_NORM = 7  # |position|, |velocity|, attitude angle (3)
NEE = 10


@inline_leaf
def _accumulate(metrics, b, base0, e_prev, e, t0, t1):
    half = 0.5 * (t1 - t0)
    for c in range(e.shape[0]):
        base = base0 + c * N_TRACK
        a0 = abs(e_prev[c])
        a1 = abs(e[c])
        metrics[b, base + M_ISE] += half * (e_prev[c] * e_prev[c] + e[c] * e[c])
        metrics[b, base + M_IAE] += half * (a0 + a1)
        metrics[b, base + M_ITAE] += half * (t0 * a0 + t1 * a1)
        if max(a0, a1) > metrics[b, base + M_MAXABS]:
            metrics[b, base + M_MAXABS] = max(a0, a1)
        metrics[b, base + M_FINAL] = a1
        e_prev[c] = e[c]


@inline_leaf
def accumulate_tracking(metrics, b, e_prev, e, t0, t1):
    """Trapezoid on [t0, t1] of e^2, |e|, t|e| for each error channel, running max and final
    value (docs/metrics.md); e_prev takes the new values."""
    _accumulate(metrics, b, 0, e_prev, e, t0, t1)


@leaf_kernel
def tracking_errors(truth, ref, i, diag, e):
    """Tracking errors (reference - output) at reference row i: x, y, z, psi (wrapped), |3-D|,
    phi and theta (against the inner-loop references of diag)."""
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


@inline_leaf
def power_metrics(metrics, b, ms, truth, dt):
    """Rotor energy (trapezoid over the step of length dt [s]) and peak power [W]."""
    pw = truth[T_POWER]
    metrics[b, M_ENERGY] += 0.5 * dt * (pw + ms[MS_POWER_PREV])
    ms[MS_POWER_PREV] = pw
    if pw > metrics[b, M_PEAK_POWER]:
        metrics[b, M_PEAK_POWER] = pw


@inline_leaf
def control_metrics(metrics, b, ms, u, u_last, weight, saturated):
    """Effort int u^2 dt (u held for ``weight`` seconds), chattering sum |u_k - u_k-1| and the
    count of saturated samples; u_last takes u."""
    for k in range(4):
        metrics[b, M_EFFORT + k] += u[k] * u[k] * weight
        if ms[MS_CTRL] > 0:
            metrics[b, M_CHATTER + k] += abs(u[k] - u_last[k])
        u_last[k] = u[k]
    ms[MS_CTRL] += 1.0
    if saturated:
        ms[MS_SAT] += 1.0


@inlined_kernel
def estimation_errors(metrics, b, ms, xhat, truth, t, ee, ee_prev):
    """Estimation error of xhat against truth at time t [s] into ee (NEE,), and its norms
    accumulated (trapezoid from the previous evaluation) into the est_* metrics."""
    for k in range(3):
        ee[EE_POS + k] = xhat[XH_POS + k] - truth[T_POS + k]
        ee[EE_VEL + k] = xhat[XH_VEL + k] - truth[T_VEL + k]
    ee[EE_ATT] = attitude_error_angle(
        xhat[XH_EUL], xhat[XH_EUL + 1], xhat[XH_EUL + 2], truth[T_EUL], truth[T_EUL + 1],
        truth[T_EUL + 2],
    )  # fmt: skip
    n_pos = 0.0
    n_vel = 0.0
    for k in range(3):
        n_pos += ee[EE_POS + k] * ee[EE_POS + k]
        n_vel += ee[EE_VEL + k] * ee[EE_VEL + k]
    ee[EE_NORM + EST_POS] = math.sqrt(n_pos)
    ee[EE_NORM + EST_VEL] = math.sqrt(n_vel)
    ee[EE_NORM + EST_ATT] = ee[EE_ATT]
    t0 = ms[MS_EST_T]
    if t0 < 0.0:  # the first evaluation: nothing to integrate yet
        t0 = t
        for c in range(3):
            ee_prev[c] = ee[EE_NORM + c]
    half = 0.5 * (t - t0)
    for c in range(3):
        base = M_EST + c * N_TRACK
        e0 = ee_prev[c]
        e1 = ee[EE_NORM + c]
        metrics[b, base + M_ISE] += half * (e0 * e0 + e1 * e1)
        metrics[b, base + M_IAE] += half * (e0 + e1)
        metrics[b, base + M_ITAE] += half * (t0 * e0 + t * e1)
        if max(e0, e1) > metrics[b, base + M_MAXABS]:
            metrics[b, base + M_MAXABS] = max(e0, e1)
        metrics[b, base + M_FINAL] = e1
        ee_prev[c] = e1
    ms[MS_EST_T] = t


# --- steady-state window and step response ---------------------------------------------------


@leaf_kernel
def accumulate_window(metrics, b, e_prev, e, t0, t1):
    """Steady-state block: trapezoid on [t0, t1] of e^2, |e|, t |e| and the running max of |e|
    per error channel (as the whole-run metrics), and the window length. Call it, before
    e_prev takes the new values, for every step whose start t0 lies in the window."""
    half = 0.5 * (t1 - t0)
    for c in range(e.shape[0]):
        base = M_SS + c * N_SS
        a0 = abs(e_prev[c])
        a1 = abs(e[c])
        metrics[b, base] += half * (e_prev[c] * e_prev[c] + e[c] * e[c])
        metrics[b, base + 1] += half * (a0 + a1)
        metrics[b, base + 2] += half * (t0 * a0 + t1 * a1)
        if max(a0, a1) > metrics[b, base + 3]:
            metrics[b, base + 3] = max(a0, a1)
    metrics[b, M_SS_DURATION] += t1 - t0


@leaf_kernel
def step_response_update(sr, steps, n_events, t, px, py, pz, band):
    """One sample of the true position (px, py, pz) [m] at time t [s] for every step event
    whose window [SE_T0, SE_T1] holds t: outside the band when |p - p1| > band |p1 - p0|;
    overshoot is the projection of p - p1 on the step direction, in step sizes."""
    for k in range(n_events):
        if t < steps[k, SE_T0] or t > steps[k, SE_T1]:
            continue
        dx = steps[k, SE_P1] - steps[k, SE_P0]
        dy = steps[k, SE_P1 + 1] - steps[k, SE_P0 + 1]
        dz = steps[k, SE_P1 + 2] - steps[k, SE_P0 + 2]
        amp2 = dx * dx + dy * dy + dz * dz
        ex = px - steps[k, SE_P1]
        ey = py - steps[k, SE_P1 + 1]
        ez = pz - steps[k, SE_P1 + 2]
        if sr[k, SR_SEEN] < 0.5:
            sr[k, SR_SEEN] = 1.0
            sr[k, SR_LAST_OUT] = steps[k, SE_T0]
            sr[k, SR_OVER] = 0.0
        if ex * ex + ey * ey + ez * ez > band * band * amp2:
            sr[k, SR_LAST_OUT] = t
            sr[k, SR_OUT_NOW] = 1.0
        else:
            sr[k, SR_OUT_NOW] = 0.0
        over = (ex * dx + ey * dy + ez * dz) / amp2
        if over > sr[k, SR_OVER]:
            sr[k, SR_OVER] = over


@leaf_kernel
def step_response_finish(metrics, b, sr, steps, n_events):
    """Settling time (last time outside the band minus the step start; inf when the window
    ended outside the band) and overshoot of the worst observed step into the metric vector."""
    settle = 0.0
    over = 0.0
    for k in range(n_events):
        if sr[k, SR_SEEN] < 0.5:
            continue
        ts = math.inf if sr[k, SR_OUT_NOW] > 0.5 else sr[k, SR_LAST_OUT] - steps[k, SE_T0]
        settle = max(settle, ts)
        over = max(over, sr[k, SR_OVER])
    metrics[b, M_SETTLING] = settle
    metrics[b, M_OVERSHOOT] = over
    metrics[b, M_HAS_STEP] = 1.0 if n_events > 0 else 0.0


@inline_leaf
def true_state_metrics(
    metrics, b, ms, truth, ref, step, diag, e, e_prev, dt, t0, t1, k_ss, sr, steps, n_events, band
):
    """Every metric of the true state after simulation step ``step`` (on [t0, t1] [s]): the
    tracking errors at reference row step + 1 into e, power and energy, the steady-state window
    from step k_ss on, the whole-run trapezoids (e_prev then takes e), the step responses."""
    tracking_errors(truth, ref, step + 1, diag, e)
    power_metrics(metrics, b, ms, truth, dt)
    if step >= k_ss:  # before e_prev takes the new values
        accumulate_window(metrics, b, e_prev, e, t0, t1)
    accumulate_tracking(metrics, b, e_prev, e, t0, t1)
    step_response_update(
        sr, steps, n_events, t1, truth[T_POS], truth[T_POS + 1], truth[T_POS + 2], band
    )
