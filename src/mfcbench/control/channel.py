"""One SISO channel of eq. (22), q'' = Fbar_q + F_delta_q + beta_q u_q, under each control law.

All laws share the tracking error e = y_r - y, its rate e' = y_r' - y', the integral int e
and the PID polynomial s^3 + K_D s^2 + K_P s + K_I, so that a fair comparison changes only what
each law knows or estimates (derivations in docs/theory.md):

- PID       u = (y_r'' + g_ff + K_P e + K_I int e + K_D e') / beta      (g_ff = g on z only)
- iPID      u = (-F_hat + y_r'' + K_P e + K_I int e + K_D e') / alpha    eqs. (23), (24), (27)
            (alpha constant: the nominal hover value of beta unless the scenario sets it)
- R-MFC     u = (-Fbar - F_hat_delta + y_r'' + PID) / beta               eqs. (29)-(33)
- SMC       u = (-Fbar + y_r'' + PID + K_s sat(s / Phi)) / beta
- SMC-MFC   u = (-Fbar - F_hat_delta + y_r'' + PID + K_s sat(s / Phi)) / beta
            with s = e' + K_D e + K_P int e + K_I int int e, so that s' = F_tilde - K_s sat(s/Phi)
- ADRC      u = (-z3 + y_r'' + K_P e + K_I int e + K_D e') / beta, z3 the total disturbance
            from the reduced-order linear ESO on the measured rate (the same y, y' as the others),
            its b0 u term (b0 = beta) fed the same input as the MFC estimates (below)

(R-MFC's beta_delta cancels: u = (ubar + beta_delta u_delta)/beta with ubar = -Fbar and
u_delta = (...)/beta_delta gives the expression above.)

The estimate of eq. (24)/(31) uses data up to the previous sample: F_hat(t) = y''(t - dt) -
beta u(t - dt) [- Fbar(t - dt)] (alpha for iPID), with y'' from the selected estimator. The u
of that estimate is, by default, the input delivered through the nominal motor lag
(:func:`delivered_inputs`), not the command: the acceleration measured over the last interval
responds to the lagged input, and the difference would enter F_hat and be fed back within one
sample (docs/tuning.md, "The input of the model-free estimate"). ADRC's observer predicts
y'_k = y'_{k-1} + T (z3 + beta u) with the same u (``observer.input``, default delivered): with
the command, the lag u_c - u_d would enter its disturbance estimate as -beta (u_c - u_d).
"""

from __future__ import annotations

from .._jit import inline_leaf, leaf_kernel
from .layout import (
    CH_Z,
    DIFF_ALGEBRAIC,
    DIFF_EXACT,
    G_ALPHA,
    G_DIFF,
    G_ESO,
    G_FILTER_TAU,
    G_ILIM,
    G_KD,
    G_KI,
    G_KP,
    G_KS,
    G_PHI,
    KIND_ADRC,
    KIND_IPID,
    KIND_PID,
    KIND_RMFC,
    KIND_SMC,
    KIND_SMC_MFC,
    O_LAG_C,
    O_LAG_P,
    S_BETA_PREV,
    S_F_FILT,
    S_FBAR_PREV,
    S_FD_FILT,
    S_FHAT,
    S_INT,
    S_INT2,
    S_SLIDE,
    S_U_LAG,
    S_U_PREV,
    S_YD_PREV,
    S_Z1,
    S_Z2,
    S_Z3,
)


@inline_leaf
def sat(v):
    """Unit saturation, the boundary-layer replacement of sign()."""
    return min(1.0, max(-1.0, v))


@inline_leaf
def estimates_f(kind):
    """True for the laws whose input uses the estimate of F, eqs. (24) and (31): iPID, R-MFC,
    SMC-MFC (the others never read its filter states)."""
    return kind == KIND_IPID or kind == KIND_RMFC or kind == KIND_SMC_MFC


@inline_leaf
def reads_acted_input(kind):
    """True for the laws whose estimates take the input that acted (:func:`delivered_inputs`):
    those of :func:`estimates_f` and ADRC's observer. PID and SMC read neither it nor the
    cascade's eq. (20) inputs and algebraic windows."""
    return estimates_f(kind) or kind == KIND_ADRC


@inline_leaf
def delivered_inputs(cs, ob, u_prev, first_channel):
    """Store in cs[ch, S_U_PREV] the input the estimators take as acted over the last controller
    interval, for the channels z, phi, theta, psi from ``first_channel`` on (u_prev[k - 2] is
    channel k's held command: u_z [N], u_phi, u_theta, u_psi [N m]).

    The nominal motor, tau_m a' = u - a about hover (thrust b Omega^2 lags with the rotor's tau_m),
    under the zero-order hold of the controller period T has the exact solution (ZOH equivalent:
    Franklin, Powell and Workman, *Digital Control of Dynamic Systems*, 3rd ed., 1998, sec. 4.3.3)
    a(t_{k-1} + s) = u + (a_{k-1} - u) exp(-s / tau_m); hence the state at the sample
    a_k = p a_{k-1} + (1 - p) u, p = exp(-T / tau_m), and the mean over the interval, which is
    what the first difference (y'_k - y'_{k-1}) / T of the rate measures,
    u + (a_{k-1} - u) c, c = (tau_m / T)(1 - p). ob[O_LAG_P] = p, ob[O_LAG_C] = c; p = c = 0
    gives the command itself (``estimator.input: commanded`` of the MFC laws, ``observer.input:
    commanded`` of ADRC, and the laws whose estimator subtracts no input: control.config)."""
    p = ob[O_LAG_P]
    c = ob[O_LAG_C]
    for ch in range(first_channel, 6):
        u = u_prev[ch - 2]
        a_prev = cs[ch, S_U_LAG]
        cs[ch, S_U_PREV] = u + (a_prev - u) * c
        cs[ch, S_U_LAG] = p * a_prev + (1.0 - p) * u


@inline_leaf
def algebraic_estimate(ch, wy, wv, buf_yd, buf_v, nbuf):
    """Fliess-Join windowed estimate of F in y'' = F + v over the last nbuf samples of the
    measured rate y' and of the held input v (weights from control.config.algebraic_weights):
    the window average of F, a delay of about T/2."""
    f = 0.0
    for j in range(nbuf):
        f += wy[j] * buf_yd[ch, j] - wv[j] * buf_v[ch, j]
    return f


@inline_leaf
def channel_step(kind, ch, g, cs, est, y, yd, ydd_true, r, rd, rdd, fbar, beta, dt, g_ff):
    """Advance channel ``ch`` by one controller sample and return its input u_q.

    g: gains (6, NG); cs: channel states (6, NCS); est: (ready, F_alg, F_alg_delta) from the
    algebraic estimator when selected; y, yd: measured output and rate; ydd_true: oracle
    acceleration (DIFF_EXACT only); r, rd, rdd: reference and derivatives; fbar, beta: nominal
    model terms of eq. (22) now; dt: controller sample time [s]; g_ff: gravity feed-forward."""
    kp = g[ch, G_KP]
    ki = g[ch, G_KI]
    kd = g[ch, G_KD]
    e = r - y
    ed = rd - yd
    # integral of e (rectangle rule at the controller rate), clamped for anti-windup
    ilim = g[ch, G_ILIM]
    ie = min(ilim, max(-ilim, cs[ch, S_INT] + e * dt))
    cs[ch, S_INT] = ie
    cs[ch, S_INT2] += ie * dt
    pid = kp * e + ki * ie + kd * ed

    # estimate of F over the last interval (under u_prev), eqs. (24) and (31), for the laws that
    # use it (the others never read these filter states: skipped, two divisions a channel). The
    # low-pass filter acts on F_raw = y'' - beta u (not on y'' alone): filtering y'' only would
    # leave the lagged y'' against the fresh beta u and close a fast unstable loop through the
    # estimator.
    f_hat = 0.0
    f_hat_delta = 0.0
    if estimates_f(kind):
        diff = int(g[ch, G_DIFF])
        if diff == DIFF_EXACT:
            ydd = ydd_true
        else:
            ydd = (yd - cs[ch, S_YD_PREV]) / dt
        f_raw = ydd - cs[ch, S_BETA_PREV] * cs[ch, S_U_PREV]
        a_f = dt / (g[ch, G_FILTER_TAU] + dt)
        cs[ch, S_F_FILT] += a_f * (f_raw - cs[ch, S_F_FILT])
        cs[ch, S_FD_FILT] += a_f * (f_raw - cs[ch, S_FBAR_PREV] - cs[ch, S_FD_FILT])
        f_hat = cs[ch, S_F_FILT]
        f_hat_delta = cs[ch, S_FD_FILT]
        if diff == DIFF_ALGEBRAIC and est[0] > 0.5:
            f_hat = est[1]
            f_hat_delta = est[2]

    slide = ed + kd * e + kp * ie + ki * cs[ch, S_INT2]
    cs[ch, S_SLIDE] = slide
    if kind == KIND_PID:
        u = (rdd + g_ff + pid) / beta
        cs[ch, S_FHAT] = 0.0
    elif kind == KIND_IPID:
        # eq. (23): the constant, user-chosen alpha (not the model's beta); F_hat of eq. (24)
        # is then y'' - alpha u, through S_BETA_PREV below
        beta = g[ch, G_ALPHA]
        u = (-f_hat + rdd + pid) / beta
        cs[ch, S_FHAT] = f_hat
    elif kind == KIND_RMFC:
        u = (-fbar - f_hat_delta + rdd + pid) / beta
        cs[ch, S_FHAT] = f_hat_delta
    elif kind == KIND_SMC:
        u = (-fbar + rdd + pid + g[ch, G_KS] * sat(slide / g[ch, G_PHI])) / beta
        cs[ch, S_FHAT] = 0.0
    elif kind == KIND_ADRC:
        # reduced-order linear ESO on the measured rate (docs/theory.md), current estimator
        # (Ad, Bv, By precomputed): (z2, z3)_k = Ad (z2, z3) + Bv v + By y'
        z2 = cs[ch, S_Z2]
        z3 = cs[ch, S_Z3]
        v = cs[ch, S_BETA_PREV] * cs[ch, S_U_PREV]
        o = G_ESO
        n2 = g[ch, o] * z2 + g[ch, o + 1] * z3 + g[ch, o + 4] * v + g[ch, o + 6] * yd
        n3 = g[ch, o + 2] * z2 + g[ch, o + 3] * z3 + g[ch, o + 5] * v + g[ch, o + 7] * yd
        cs[ch, S_Z1] = y
        cs[ch, S_Z2] = n2
        cs[ch, S_Z3] = n3
        u = (-n3 + rdd + pid) / beta
        cs[ch, S_FHAT] = n3
    else:  # KIND_SMC_MFC
        u = (-fbar - f_hat_delta + rdd + pid + g[ch, G_KS] * sat(slide / g[ch, G_PHI])) / beta
        cs[ch, S_FHAT] = f_hat_delta

    cs[ch, S_YD_PREV] = yd
    cs[ch, S_BETA_PREV] = beta
    cs[ch, S_FBAR_PREV] = fbar
    cs[ch, S_U_PREV] = u
    return u


@leaf_kernel
def channel_gravity_ff(ch, g_nominal):
    """The PID baseline's only model knowledge: gravity on the z channel."""
    return g_nominal if ch == CH_Z else 0.0
