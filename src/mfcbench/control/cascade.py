"""The Fig. 6 cascade of the built-in laws (PID, iPID, R-MFC, SMC, SMC-MFC, ADRC), eqs. (20)-(22).

Controller stage of the closed loop (contracts in :mod:`mfcbench.sim.contracts`), called every
controller sample (dt_c = ctrl_steps dt). Reads only:

- xhat (NXH,): the state estimate (position [m], velocity [m/s], Euler angles [rad], body and
  Euler rates [rad/s]; the oracle accelerations for the "exact" differentiator);
- the reference ``ref`` (rows at the simulation rate, layout ``references.base.REF_*``) at row i;
- its gains (6, NG) and options (NO,) (:mod:`mfcbench.control.layout`), which hold the nominal
  model (mass, inertia, g) and the thrust and tilt limits;
- u_prev (4,): the inputs (u_z [N], u_phi, u_theta, u_psi [N m]) the allocation delivered at the
  last sample (the estimators of F must see what acted: MFC anti-windup), passed through the
  nominal motor lag for the MFC estimators (control.channel.delivered_inputs).

Writes cmd[0:4] = (u_z, u_phi, u_theta, u_psi) at LEVEL_U (or, with O_LEVEL_OUT =
LEVEL_THRUST_ATTITUDE, (thrust, phi_r, theta_r, psi_r) for :func:`attitude_stage`), and diag
(NDIAG,): phi_r, theta_r, thrust clipped, the six channel estimates and sliding variables.
Its own state: cs (6, NCS) and the algebraic estimator windows buf_y, buf_v, buf_vd (6, nw).
The cascade never knows how xhat was made. trig_memo (NTM,) lends it the cosines of xhat's angles
that the estimator computed, when it did (only as a value and its function: the same bits), and
keeps those of the reference yaw.

One sample: z channel -> u_z (clipped to the thrust limits); x and y channels -> virtual inputs
u_x, u_y (eq. 20); desired angles phi_r, theta_r (eq. 21) within the tilt limit; a second-order
command filter gives their derivatives; attitude channels (eq. 19) -> u_phi, u_theta, u_psi.
"""

from __future__ import annotations

import math

from .._jit import inline_leaf, inlined_kernel, leaf_kernel
from ..angles import memo_cos, memo_sincos, wrap_angle
from ..references.base import REF_ACC, REF_POS, REF_VEL, REF_YAW, REF_YAW_ACC, REF_YAW_RATE
from ..sim.contracts import (
    DG_FHAT,
    DG_PHI_R,
    DG_SLIDE,
    DG_THETA_R,
    DG_THRUST_CLIPPED,
    LEVEL_THRUST_ATTITUDE,
    LEVEL_U,
    T_EUL,
    TM_PHI,
    TM_PSI_R,
    TM_THETA,
    XH_ACC,
    XH_EUL,
    XH_EUL_ACC,
    XH_EUL_RATE,
    XH_POS,
    XH_VEL,
)
from .channel import algebraic_estimate, channel_step, delivered_inputs, reads_acted_input
from .layout import (
    CH_PHI,
    CH_PSI,
    CH_THETA,
    CH_X,
    CH_Y,
    CH_Z,
    DIFF_ALGEBRAIC,
    G_DIFF,
    O_G,
    O_IX,
    O_IY,
    O_IZ,
    O_KIND,
    O_LEVEL_OUT,
    O_MASS,
    O_REF_FILTER_TAU,
    O_THRUST_MAX,
    O_THRUST_MIN,
    O_TILT_MAX,
    O_WINDOW,
    S_BETA_PREV,
    S_F_FILT,
    S_FBAR_PREV,
    S_FD_FILT,
    S_FHAT,
    S_REF_D,
    S_REF_DD,
    S_REF_PREV,
    S_SLIDE,
    S_U_LAG,
    S_U_MEAS,
    S_U_PREV,
    S_YD_PREV,
    S_Z1,
    S_Z2,
    S_Z3,
)

__all__ = ["attitude_stage", "cascade_init", "cascade_step"]


@leaf_kernel
def cascade_init(truth0, uz_hold, ob, cs, cx, buf_y, buf_v, buf_vd):
    """Controller state before the first sample. The vehicle is held, before t = 0, at the
    attitude truth0[T_EUL:] with thrust uz_hold [N] (every controller gets the same held
    state): the channels' previous inputs and model terms are those of that equilibrium."""
    m_nom = ob[O_MASS]
    g_n = ob[O_G]
    for ch in range(cs.shape[0]):
        for k in range(cs.shape[1]):
            cs[ch, k] = 0.0
        for k in range(buf_y.shape[1]):
            buf_y[ch, k] = 0.0
            buf_v[ch, k] = 0.0
            buf_vd[ch, k] = 0.0
    cx[0] = 0.0  # samples pushed into the algebraic windows
    cs[CH_Z, S_U_PREV] = uz_hold
    cs[CH_Z, S_U_LAG] = uz_hold  # the nominal motor at that equilibrium
    cs[CH_Z, S_BETA_PREV] = math.cos(truth0[T_EUL]) * math.cos(truth0[T_EUL + 1]) / m_nom
    cs[CH_Z, S_FBAR_PREV] = -g_n
    cs[CH_Z, S_Z3] = -g_n
    cs[CH_Z, S_F_FILT] = -g_n
    cs[CH_Z, S_FD_FILT] = 0.0
    cs[CH_X, S_BETA_PREV] = uz_hold / m_nom
    cs[CH_Y, S_BETA_PREV] = uz_hold / m_nom


@inline_leaf
def _fill_estimates(est, ready, ch, weights, buf_y, buf_v, buf_vd, nbuf):
    """est = (ready, F_hat, F_hat_delta) of channel ch from the algebraic windows."""
    if ready:
        est[0] = 1.0
        est[1] = algebraic_estimate(ch, weights[0], weights[1], buf_y, buf_v, nbuf)
        est[2] = algebraic_estimate(ch, weights[0], weights[1], buf_y, buf_vd, nbuf)
    else:
        est[0] = 0.0


@inline_leaf
def _push(buf, ch, count, value, nw):
    """Append to the channel's sliding window of nw samples (oldest first)."""
    if count < nw:
        buf[ch, count] = value
    else:
        for j in range(nw - 1):
            buf[ch, j] = buf[ch, j + 1]
        buf[ch, nw - 1] = value


@inline_leaf
def _position_channel(kind, ch, g, cs, est, xhat, ref, i, fbar, beta, dtc, g_ff):
    """Channel x, y or z (ch is also the axis): estimated position and velocity, the oracle
    acceleration, and the reference row i with its derivatives."""
    return channel_step(
        kind,
        ch,
        g,
        cs,
        est,
        xhat[XH_POS + ch],
        xhat[XH_VEL + ch],
        xhat[XH_ACC + ch],
        ref[i, REF_POS + ch],
        ref[i, REF_VEL + ch],
        ref[i, REF_ACC + ch],
        fbar,
        beta,
        dtc,
        g_ff,
    )


@inline_leaf
def _window_state(g, ob, cx, nw):
    """(ready, nbuf) of the algebraic windows."""
    algebraic = int(g[0, G_DIFF]) == DIFF_ALGEBRAIC
    nw_run = min(int(ob[O_WINDOW]), nw) if algebraic else 1
    count = int(cx[0])
    return algebraic and count >= nw_run, min(count, nw_run)


@inline_leaf
def _attitude_loop(
    kind,
    g,
    ob,
    cs,
    est,
    alg_w,
    buf_y,
    buf_v,
    buf_vd,
    ready,
    nbuf,
    first,
    xhat,
    phi_r,
    theta_r,
    psi_r,
    psi_rd,
    psi_rdd,
    dtc,
    cmd,
):
    """Command filter on (phi_r, theta_r) and the three attitude channels (eq. 19, Fbar from the
    gyroscopic coupling of the nominal inertia) -> cmd[1:4] = u_phi, u_theta, u_psi [N m]."""
    ix_n = ob[O_IX]
    iy_n = ob[O_IY]
    iz_n = ob[O_IZ]
    dphi = xhat[XH_EUL_RATE]
    dth = xhat[XH_EUL_RATE + 1]
    dpsi = xhat[XH_EUL_RATE + 2]
    # derivatives of phi_r, theta_r: second-order command filter (critically damped,
    # w_f = 1 / tau_ref; Farrell et al. 2009, command-filtered backstepping):
    # phi_f'' = w_f^2 (phi_r - phi_f) - 2 w_f phi_f'; the inner loop tracks phi_f with these
    # derivatives instead of differencing phi_r twice (noise gain 1/dt^2).
    w_f = 1.0 / ob[O_REF_FILTER_TAU]
    for ch, val in ((CH_PHI, phi_r), (CH_THETA, theta_r)):
        if first:
            cs[ch, S_REF_PREV] = val
            cs[ch, S_REF_D] = 0.0
        acc_f = w_f * w_f * (val - cs[ch, S_REF_PREV]) - 2.0 * w_f * cs[ch, S_REF_D]
        cs[ch, S_REF_DD] = acc_f
        # exact-in-velocity semi-implicit Euler over one controller sample
        cs[ch, S_REF_D] += dtc * acc_f
        cs[ch, S_REF_PREV] += dtc * cs[ch, S_REF_D]
    for ch in range(CH_PHI, CH_PSI + 1):  # phi, theta, psi (a range: no tuple to index)
        _fill_estimates(est, ready, ch, alg_w, buf_y, buf_v, buf_vd, nbuf)
        # the channel's output, rate, oracle acceleration, reference and its derivatives,
        # Fbar from the gyroscopic coupling and beta = 1 / I (eq. 19)
        if ch == CH_PHI:
            y = xhat[XH_EUL]
            yd = dphi
            r = cs[ch, S_REF_PREV]
            rd = cs[ch, S_REF_D]
            rdd = cs[ch, S_REF_DD]
            fbar = (iy_n - iz_n) / ix_n * dth * dpsi
            beta = 1.0 / ix_n
        elif ch == CH_THETA:
            y = xhat[XH_EUL + 1]
            yd = dth
            r = cs[ch, S_REF_PREV]
            rd = cs[ch, S_REF_D]
            rdd = cs[ch, S_REF_DD]
            fbar = (iz_n - ix_n) / iy_n * dphi * dpsi
            beta = 1.0 / iy_n
        else:
            # yaw error wrapped so that the vehicle turns the short way
            y = psi_r - wrap_angle(psi_r - xhat[XH_EUL + 2])
            yd = dpsi
            r = psi_r
            rd = psi_rd
            rdd = psi_rdd
            fbar = (ix_n - iy_n) / iz_n * dphi * dth
            beta = 1.0 / iz_n
        # one call site: channel_step is inlined once (compile time), not once per channel
        cmd[ch - 2] = channel_step(
            kind,
            ch,
            g,
            cs,
            est,
            y,
            yd,
            xhat[XH_EUL_ACC + ch - CH_PHI],
            r,
            rd,
            rdd,
            fbar,
            beta,
            dtc,
            0.0,
        )


@inline_leaf
def _write_diag(cs, phi_r, theta_r, clipped, diag):
    diag[DG_PHI_R] = phi_r
    diag[DG_THETA_R] = theta_r
    diag[DG_THRUST_CLIPPED] = 1.0 if clipped else 0.0
    for ch in range(6):
        diag[DG_FHAT + ch] = cs[ch, S_FHAT]
        diag[DG_SLIDE + ch] = cs[ch, S_SLIDE]


@inlined_kernel
def cascade_sample(
    inner, j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd,
    diag, trig_memo,
):  # fmt: skip
    """One controller sample j (0, 1, ...) at reference row i; returns the level of cmd. Not
    ``inner``: the whole cascade (:func:`cascade_step`); ``inner``: the shipped inner loop on a
    LEVEL_THRUST_ATTITUDE command (:func:`attitude_stage`). One kernel for both, so that the
    attitude loop (its three channel laws) is typed and lowered once, and called without a
    call of its own (compile time: the two stages each held a copy)."""
    kind = int(ob[O_KIND])
    # skipped for PID and SMC (their numbers are the same, and the outer loop then needs no
    # sine but cos phi cos theta)
    estimating = reads_acted_input(kind)
    if inner:
        if estimating:
            delivered_inputs(cs, ob, u_prev, CH_PHI)
        if j == 0:
            for ch in range(3, 6):
                cs[ch, S_Z1] = xhat[XH_EUL + ch - 3]
                cs[ch, S_Z2] = xhat[XH_EUL_RATE + ch - 3]
                cs[ch, S_YD_PREV] = xhat[XH_EUL_RATE + ch - 3]
        ready, nbuf = _window_state(g, ob, cx, buf_y.shape[1])
        thrust = cmd[0]
        uz_c = min(max(thrust, ob[O_THRUST_MIN]), ob[O_THRUST_MAX])
        phi_r = cmd[1]
        theta_r = cmd[2]
        psi_r = cmd[3]
        cmd[0] = uz_c
        clipped = uz_c != thrust or diag[DG_THRUST_CLIPPED] > 0.5
    else:
        m_nom = ob[O_MASS]
        g_n = ob[O_G]
        tilt = ob[O_TILT_MAX]
        nw = buf_y.shape[1]
        algebraic = int(g[0, G_DIFF]) == DIFF_ALGEBRAIC
        nw_run = min(int(ob[O_WINDOW]), nw) if algebraic else 1
        if estimating:
            # ---- inputs that acted over the last interval ------------------------------------
            delivered_inputs(cs, ob, u_prev, CH_Z)
            # eq. (20) at the estimated attitude, trapezoid of its start and end values: the
            # estimates F_hat must not absorb the lag of the attitude loop (it would close a fast
            # loop through it and destabilise x, y)
            sph, cph = memo_sincos(xhat[XH_EUL], trig_memo, TM_PHI)
            sth = math.sin(xhat[XH_EUL + 1])
            sps = math.sin(xhat[XH_EUL + 2])
            cps = math.cos(xhat[XH_EUL + 2])
            ux_now = cps * sth * cph + sps * sph
            uy_now = sps * sth * cph - cps * sph
            if j == 0:
                cs[CH_X, S_U_MEAS] = ux_now
                cs[CH_Y, S_U_MEAS] = uy_now
            cs[CH_X, S_U_PREV] = 0.5 * (cs[CH_X, S_U_MEAS] + ux_now)
            cs[CH_Y, S_U_PREV] = 0.5 * (cs[CH_Y, S_U_MEAS] + uy_now)
            cs[CH_X, S_U_MEAS] = ux_now
            cs[CH_Y, S_U_MEAS] = uy_now
        # ---- algebraic estimator windows --------------------------------------------------------
        count = int(cx[0])
        if algebraic and estimating:  # the windows are read by the algebraic estimator only
            for ch in range(6):
                yd = xhat[XH_VEL + ch] if ch < 3 else xhat[XH_EUL_RATE + ch - 3]
                v = cs[ch, S_BETA_PREV] * cs[ch, S_U_PREV]
                _push(buf_y, ch, count, yd, nw_run)
                _push(buf_v, ch, count, v, nw_run)
                _push(buf_vd, ch, count, v + cs[ch, S_FBAR_PREV], nw_run)
        cx[0] = count + 1.0
        if j == 0:
            # observers start on the first estimate (no start-up transient)
            for ch in range(6):
                y = xhat[XH_POS + ch] if ch < 3 else xhat[XH_EUL + ch - 3]
                yd = xhat[XH_VEL + ch] if ch < 3 else xhat[XH_EUL_RATE + ch - 3]
                cs[ch, S_Z1] = y
                cs[ch, S_Z2] = yd
                cs[ch, S_YD_PREV] = yd
        ready, nbuf = _window_state(g, ob, cx, nw)

        # ---- z channel, then the x, y channels (virtual inputs, eq. 20, beta = u_z / m) -------
        cos_phi = memo_cos(xhat[XH_EUL], trig_memo, TM_PHI)
        cos_theta = memo_cos(xhat[XH_EUL + 1], trig_memo, TM_THETA)
        beta_z = cos_phi * cos_theta / m_nom
        uz = 0.0
        uz_c = 0.0
        clipped = False
        beta_xy = 0.0
        ux = 0.0
        uy = 0.0
        for n in range(3):  # z, then x, y (a range: no tuple to index)
            ch = CH_Z if n == 0 else (CH_X if n == 1 else CH_Y)
            if ch == CH_Z:
                fbar = -g_n
                beta = beta_z
                g_ff = g_n
            else:
                fbar = 0.0
                beta = beta_xy
                g_ff = 0.0
            _fill_estimates(est, ready, ch, alg_w, buf_y, buf_v, buf_vd, nbuf)
            # one call site: channel_step is inlined once (compile time), not once per channel
            u = _position_channel(kind, ch, g, cs, est, xhat, ref, i, fbar, beta, dtc, g_ff)
            if ch == CH_Z:
                uz = u
                uz_c = min(max(uz, ob[O_THRUST_MIN]), ob[O_THRUST_MAX])
                clipped = uz_c != uz
                cs[CH_Z, S_U_PREV] = uz_c
                beta_xy = uz_c / m_nom
            elif ch == CH_X:
                ux = u
            else:
                uy = u
        # ---- desired angles, eq. (21), tilt limit -----------------------------------------------
        psi_r = ref[i, REF_YAW]
        spr, cpr = memo_sincos(psi_r, trig_memo, TM_PSI_R)  # the reference's yaw: mostly constant
        phi_r = math.asin(min(1.0, max(-1.0, ux * spr - uy * cpr)))
        phi_r = min(tilt, max(-tilt, phi_r))
        theta_r = math.asin(min(1.0, max(-1.0, (ux * cpr + uy * spr) / math.cos(phi_r))))
        theta_r = min(tilt, max(-tilt, theta_r))
        cmd[0] = uz_c
        if int(ob[O_LEVEL_OUT]) == LEVEL_THRUST_ATTITUDE:
            cmd[1] = phi_r
            cmd[2] = theta_r
            cmd[3] = psi_r
            _write_diag(cs, phi_r, theta_r, clipped, diag)
            return LEVEL_THRUST_ATTITUDE
    # ---- attitude channels -------------------------------------------------------------------
    _attitude_loop(
        kind,
        g,
        ob,
        cs,
        est,
        alg_w,
        buf_y,
        buf_v,
        buf_vd,
        ready,
        nbuf,
        j == 0,
        xhat,
        phi_r,
        theta_r,
        psi_r,
        ref[i, REF_YAW_RATE],
        ref[i, REF_YAW_ACC],
        dtc,
        cmd,
    )
    _write_diag(cs, phi_r, theta_r, clipped, diag)
    return LEVEL_U


@leaf_kernel
def cascade_step(
    j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd, diag,
    trig_memo,
):  # fmt: skip
    """One controller sample j (0, 1, ...) at reference row i; returns the level of cmd."""
    return cascade_sample(
        False, j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd,
        diag, trig_memo,
    )  # fmt: skip


@leaf_kernel
def attitude_stage(
    j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd, diag,
    trig_memo,
):  # fmt: skip
    """The shipped inner loop for a LEVEL_THRUST_ATTITUDE command: cmd = (thrust [N], phi_r,
    theta_r, psi_r [rad]) in, cmd = u (LEVEL_U) out, with this run's attitude gains and law; the
    yaw-rate and yaw-acceleration references come from the reference row i. Thrust is clipped
    to the thrust limits (diag[DG_THRUST_CLIPPED]). Returns LEVEL_U."""
    return cascade_sample(
        True, j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd,
        diag, trig_memo,
    )  # fmt: skip


@inline_leaf
def built_in_command(
    j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd, diag,
    trig_memo,
):  # fmt: skip
    """One sample of a built-in law: :func:`cascade_step`, then the inner loop
    (:func:`attitude_stage`) when the cascade leaves cmd at thrust + attitude; returns the
    level of cmd. Arguments as :func:`cascade_step`."""
    level = cascade_sample(
        False, j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est, cmd,
        diag, trig_memo,
    )  # fmt: skip
    if level == LEVEL_THRUST_ATTITUDE:
        level = cascade_sample(
            True, j, xhat, ref, i, g, ob, alg_w, dtc, u_prev, cs, cx, buf_y, buf_v, buf_vd, est,
            cmd, diag, trig_memo,
        )  # fmt: skip
    return level
