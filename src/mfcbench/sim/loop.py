"""The closed loop: each stage called at its rate, over a batch of runs, and nothing else.

Per run b and simulation step k (t = k dt), in this order (array contracts in
:mod:`mfcbench.sim.contracts`; each stage's module states what it reads and writes):

    controller sample (every ctrl_steps steps): disturbance row j = k / ctrl_steps; the plant's
        accelerations for the oracle differentiator (only when a run asks for them)
    sensors      truth -> meas, fresh, stamp            (sensors/, each at its rate and latency;
                                                        ideal: at the controller rate)
    estimator    meas, fresh, stamp -> xhat             (estimation/)
    metrics      estimation error xhat - truth          (controller samples: what it is given)
    controller   xhat, ref row, nominal, u_applied -> cmd, level, diag   (controller samples;
                 dispatch on the run's controller family: the built-in cascade, room for plug-ins;
                 LEVEL_THRUST_ATTITUDE goes through the shipped inner loop)
    compute delay  cmd applied latency.compute_s after its sample (ring buffer)
    allocation   cmd (level) -> omega_cmd, u_applied; control metrics (effort, chattering,
                 saturation)
    actuators    omega_cmd -> omega_in (delay latency.actuator_s, clip to the speed limits)
    plant        rotor fault switch, RK4 step, x -> truth, rotor
    metrics      tracking errors on truth (trapezoid), over the steady-state window from its
                 first step, step response (settling, overshoot), power and energy; history
                 row every history stride; divergence check (non-finite state, tilt,
                 position error)

The loop knows nothing of scenarios or files; :mod:`mfcbench.sim.batch_arrays` builds its
arrays.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .._jit import LEAF_OPTIONS, cache_closure
from ..airframe.allocation import allocation_stage
from ..angles import memo_clear
from ..control.cascade import attitude_stage, built_in_command, cascade_init
from ..control.layout import NCS
from ..control.plugin_stage import plugin_controller
from ..dynamics import indices as ix
from ..dynamics.actuators import actuators_init, actuators_stage
from ..dynamics.indices import P_NROT
from ..dynamics.plant_stage import (
    plant_accelerations,
    plant_command_changed,
    plant_held_thrust,
    plant_step,
    plant_truth,
)
from ..estimation.ideal import ideal_estimate
from ..estimation.layout import E_KIND, EB_W, EST_IDEAL, NES
from ..estimation.oracle import oracle_accelerations
from ..estimation.stage import estimator_init, estimator_step
from ..metrics import (
    E_POS,
    M_DIVERGED,
    M_DIVERGED_AT,
    M_DURATION,
    M_ENERGY,
    M_SAT_FRACTION,
    MP_BAND,
    MP_EV,
    MP_K_SS,
    MP_NEV,
    NM,
    NMP_FIXED,
    NSE,
    NSR,
)
from ..sensors.ideal import ideal_measure
from ..sensors.layout import NSS, RING_W
from ..sensors.rng import new_states, rng_seed
from ..sensors.stage import sensors_init, sensors_step
from .contracts import (
    CTRL_PLUGIN,
    DG_THRUST_CLIPPED,
    L_ACTUATOR_STEPS,
    L_COMPUTE_STEPS,
    L_CTRL_FAMILY,
    L_CTRL_STEPS,
    L_DIV_ANGLE,
    L_DIV_POS,
    L_DT,
    L_EB_DEPTH,
    L_HIST_STRIDE,
    L_IDEAL_STEPS,
    L_NEED,
    L_NSTEPS,
    L_PLUG_LEVEL,
    L_PLUG_NCMD,
    L_REALLOC,
    L_RING_DEPTH,
    L_SMALL_ANGLE,
    L_SPF_STEPS,
    L_T_FAULT,
    LEVEL_THRUST_ATTITUDE,
    NDIAG,
    NEED_ACC,
    NEED_SPF,
    NMEAS,
    NSENS,
    NT,
    NTM,
    NXH,
    T_EUL,
    T_POS,
    T_POWER,
)
from .disturbance_rows import disturbance_row
from .history import history_fill_nan, write_history
from .metrics_stage import (
    MS_CTRL,
    MS_EST_T,
    MS_POWER_PREV,
    MS_SAT,
    NEE,
    NMS,
    control_metrics,
    estimation_errors,
    step_response_finish,
    step_response_update,
    tracking_errors,
    true_state_metrics,
)

__all__ = ["fly_kernel", "fly_variant", "run_batch"]


def _max_steps(lim: NDArray[np.float64], col: int) -> int:
    return max(0, int(lim[:, col].max())) if lim.shape[0] else 0


def run_batch(
    p: NDArray[np.float64],
    rot: NDArray[np.float64],
    rot_fault: NDArray[np.float64],
    x0: NDArray[np.float64],
    gains: NDArray[np.float64],
    opts: NDArray[np.float64],
    alg_w: NDArray[np.float64],
    pinv: NDArray[np.float64],
    null: NDArray[np.float64],
    null3: NDArray[np.float64],
    theta: NDArray[np.float64],
    sig_lo: NDArray[np.float64],
    sig_hi: NDArray[np.float64],
    refs: NDArray[np.float64],
    ref_id: NDArray[np.int64],
    dist: NDArray[np.int64],
    noise_std: NDArray[np.float64],
    noise_bias: NDArray[np.float64],
    sp: NDArray[np.float64],
    ep: NDArray[np.float64],
    seeds: NDArray[np.int64],
    lim: NDArray[np.float64],
    mplan: NDArray[np.float64],
    out_metrics: NDArray[np.float64],
    out_hist: NDArray[np.float64],
    plug_step: Any,
    plug_params: NDArray[np.float64],
    plug_state0: NDArray[np.float64],
    plug_nominal: NDArray[np.float64],
    out_status: NDArray[np.int64],
) -> None:
    """Simulate B closed-loop runs. Shapes: p (B, NP); rot, rot_fault (B, nmax, NRC); x0 (B, nx);
    gains (B, 6, NG); opts (B, NO); alg_w (B, 2, NW); pinv (B, 2, nmax, 4), null and null3
    (B, 2, nmax, k) and theta (B, 2, 4, nmax) for the healthy [0] and fault [1] mixers of the
    nominal airframe (Mixer.pinv, .null, .null3, .theta); sig_lo, sig_hi (B, 2, nmax) limits on
    Omega^2 of the same two mixers; refs (R, nsteps + 1, NREF); ref_id (B,); dist (B, 2) the
    table of each run's disturbance rows at the controller rate
    (:mod:`mfcbench.sim.disturbance_rows`); noise_std, noise_bias (B, 12) of the ideal
    measurement; sp (B, NSP) realistic sensor parameters (sensors.config.pack_sensors); ep (B, NEP)
    estimator parameters (estimation.config.pack_estimator); seeds (B,); lim (B, NL)
    (contracts.L_*); mplan (B, NMP_FIXED + K NSE) the metrics plan (mfcbench.metrics MP_*:
    first step of the steady-state window, settling band, step events of the reference);
    out_metrics (B, NM); out_hist (B, rows, NH_FIXED + nmax). Controller plug-ins
    (L_CTRL_FAMILY = CTRL_PLUGIN): plug_step the compiled step (a numba cfunc, first-class
    function of control.registry.STEP_SIGNATURE; one per call of run_batch), plug_params (B, P),
    plug_state0 (B, S) the state after init, plug_nominal (B, NNOM); out_status (B,) the
    step's failure status (0: none; the run then stops as diverged at that sample).

    Python over the runs, :func:`fly_run` (compiled, the variant of :func:`fly_variant`) for
    each: the step loop is compiled once,
    as one kernel, instead of once more inside a compiled batch loop that would link (and
    LLVM re-optimise) the whole closed loop a second time. The call costs about 20 us per run."""
    nb = x0.shape[0]
    nx = x0.shape[1]
    nmax = rot.shape[1]
    nw = alg_w.shape[2]
    ncmd = max(nmax, 4)
    # plant scratch
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xs = np.empty(nx)
    x = np.empty(nx)
    dx = np.zeros(nx)
    omega_scratch = np.empty(nmax)
    # the stages' output arrays
    truth = np.zeros(NT)
    rotor = np.zeros(nmax)
    meas = np.zeros(NMEAS)
    fresh = np.zeros(NSENS)
    stamp = np.zeros(NSENS)
    xhat = np.zeros(NXH)
    xinit = np.zeros(NXH)
    ss = np.zeros(NSS)
    rng = new_states(1)[0]
    ring = np.zeros((NSENS, max(_max_steps(lim, L_RING_DEPTH), 1), RING_W))
    es = np.zeros(NES)
    eb = np.zeros((NSENS, max(_max_steps(lim, L_EB_DEPTH), 1), EB_W))
    cmd = np.zeros(ncmd)
    cmd_due = np.zeros(ncmd)
    diag = np.zeros(NDIAG)
    omega_cmd = np.zeros(nmax)
    omega_in = np.zeros(nmax)
    omega_hold = np.zeros(nmax)
    u_applied = np.zeros(4)
    alloc_work = np.empty((4, nmax))
    # the cascade's own state
    cs = np.zeros((6, NCS))
    cx = np.zeros(1)
    buf_y = np.zeros((6, nw))
    buf_v = np.zeros((6, nw))
    buf_vd = np.zeros((6, nw))
    est = np.zeros(3)
    # a plug-in's own state
    pstate = np.zeros(plug_state0.shape[1])
    # latency lines: controller commands (cmd, level, valid, clipped) and rotor commands
    qdepth = _max_steps(lim, L_COMPUTE_STEPS) + 1
    cqueue = np.zeros((qdepth, ncmd + 3))
    aring = np.zeros((_max_steps(lim, L_ACTUATOR_STEPS) + 1, nmax))
    # metrics-stage state
    e = np.zeros(7)
    e_prev = np.zeros(7)
    ms = np.zeros(NMS)
    ee = np.zeros(NEE)
    ee_prev = np.zeros(3)
    sr = np.zeros((max((mplan.shape[1] - NMP_FIXED) // NSE, 1), NSR))
    u_last = np.zeros(4)
    db = np.zeros(ix.ND)
    trig_memo = np.full(NTM, np.nan)
    # fly_run's arguments: run_batch's own, then the scratch above, in this order
    shared = (
        p, rot, rot_fault, x0, gains, opts, alg_w, pinv, null, null3, theta, sig_lo, sig_hi,
        refs, ref_id, dist, noise_std, noise_bias, sp, ep, seeds, lim, mplan, out_metrics,
        out_hist, plug_step, plug_params, plug_state0, plug_nominal, out_status,
    )  # fmt: skip
    scratch = (
        k1, k2, k3, k4, xs, x, dx, omega_scratch, truth, rotor, meas, fresh, stamp, xhat, xinit,
        ss, rng, ring, es, eb, cmd, cmd_due, diag, omega_cmd, omega_in, omega_hold, u_applied,
        alloc_work, cs, cx, buf_y, buf_v, buf_vd, est, pstate, cqueue, aring, e, e_prev, ms, ee,
        ee_prev, sr, u_last, db, trig_memo,
    )  # fmt: skip
    fly_run = fly_kernel(*fly_variant(ep, lim))
    for b in range(nb):
        # the run's step events of the reference (a view made here: a leaf kernel cannot)
        n_ev = int(mplan[b, MP_NEV])
        steps_b = mplan[b, MP_EV : MP_EV + n_ev * NSE].reshape((n_ev, NSE))
        fly_run(b, *shared, *scratch, steps_b)


def fly_variant(ep: NDArray[np.float64], lim: NDArray[np.float64]) -> tuple[bool, bool, bool]:
    """(sensing, oracle, plugin) of :func:`fly_kernel` for a packed batch: whether any run has a
    filter estimator (realistic sensors), the exact differentiator, a controller plug-in."""
    sensing = bool(np.any(ep[:, E_KIND].astype(np.int64) != EST_IDEAL))
    oracle = bool(np.any(lim[:, L_NEED].astype(np.int64) & NEED_ACC))
    plugin = bool(np.any(lim[:, L_CTRL_FAMILY].astype(np.int64) == CTRL_PLUGIN))
    return sensing, oracle, plugin


_FLY: dict[tuple[bool, bool, bool], Any] = {}


def fly_kernel(sensing: bool = False, oracle: bool = False, plugin: bool = False) -> Any:
    """:func:`fly_run` with the stages of :func:`_make_fly` (the variant is part of the
    closure, hence of its cache key: :func:`mfcbench._jit.cache_closure`)."""
    key = (bool(sensing), bool(oracle), bool(plugin))
    if key not in _FLY:
        _FLY[key] = cache_closure(_make_fly(*key))
    return _FLY[key]


def _make_fly(sensing: bool, oracle: bool, plugin: bool) -> Any:
    """:func:`fly_run` without the stages that no run of the batch has: without ``sensing`` (no
    realistic sensors and filter estimator) the sensor, estimator and specific-force stages,
    without ``oracle`` (no exact differentiator) the oracle, without ``plugin`` the plug-in
    controller path. numba prunes the branches on these compile-time constants, so the kernels
    of the left-out stages are not even compiled."""
    accel = sensing or oracle  # a stage that asks for the plant's accelerations

    @numba.njit(**LEAF_OPTIONS)
    def fly_run(
        b,
        p,
        rot,
        rot_fault,
        x0,
        gains,
        opts,
        alg_w,
        pinv,
        null,
        null3,
        theta,
        sig_lo,
        sig_hi,
        refs,
        ref_id,
        dist,
        noise_std,
        noise_bias,
        sp,
        ep,
        seeds,
        lim,
        mplan,
        out_metrics,
        out_hist,
        plug_step,
        plug_params,
        plug_state0,
        plug_nominal,
        out_status,
        k1,
        k2,
        k3,
        k4,
        xs,
        x,
        dx,
        omega_scratch,
        truth,
        rotor,
        meas,
        fresh,
        stamp,
        xhat,
        xinit,
        ss,
        rng,
        ring,
        es,
        eb,
        cmd,
        cmd_due,
        diag,
        omega_cmd,
        omega_in,
        omega_hold,
        u_applied,
        alloc_work,
        cs,
        cx,
        buf_y,
        buf_v,
        buf_vd,
        est,
        pstate,
        cqueue,
        aring,
        e,
        e_prev,
        ms,
        ee,
        ee_prev,
        sr,
        u_last,
        db,
        trig_memo,
        steps_b,
    ):
        """Run b of :func:`run_batch` from its start to its end or divergence: the arguments of
        run_batch, then its scratch and stage arrays. A leaf kernel (no reference counting of
        arrays), so that the stage calls of the step loop cost no atomic reference-count
        traffic."""
        nx = x0.shape[1]
        nmax = rot.shape[1]
        ncmd = max(nmax, 4)
        pb = p[b]
        gb = gains[b]
        ob = opts[b]
        awb = alg_w[b]
        sp_b = sp[b]
        ep_b = ep[b]
        std_b = noise_std[b]
        bias_b = noise_bias[b]
        est_ideal = int(ep_b[E_KIND]) == EST_IDEAL
        small_angle = lim[b, L_SMALL_ANGLE] > 0.5
        n = int(pb[P_NROT])
        dt = lim[b, L_DT]
        nsteps = int(lim[b, L_NSTEPS])
        stride = int(lim[b, L_HIST_STRIDE])
        ctrl_steps = int(lim[b, L_CTRL_STEPS])
        dtc = dt * ctrl_steps
        ideal_steps = int(lim[b, L_IDEAL_STEPS])
        need = int(lim[b, L_NEED])
        acc = (need & NEED_ACC) != 0  # this run's oracle
        spf_steps = int(lim[b, L_SPF_STEPS])
        dc = int(lim[b, L_COMPUTE_STEPS])
        da = int(lim[b, L_ACTUATOR_STEPS])
        ref = refs[ref_id[b]]
        family = int(lim[b, L_CTRL_FAMILY])
        plug_level = int(lim[b, L_PLUG_LEVEL])
        plug_ncmd = int(lim[b, L_PLUG_NCMD])
        for k in range(pstate.shape[0]):
            pstate[k] = plug_state0[b, k]
        nominal_b = plug_nominal[b]
        params_b = plug_params[b]
        div_angle = lim[b, L_DIV_ANGLE]
        div_pos = lim[b, L_DIV_POS]
        out_status[b] = 0
        # the run's own generator (sensors, ideal-measurement noise); numba's per-thread one is
        # seeded alike for plug-in controllers that draw
        rng_seed(rng, seeds[b])
        np.random.seed(seeds[b])  # noqa: NPY002 (numba: per-thread legacy MT19937)
        rot_b = rot[b]
        mix = 0
        faulted = False
        # the nominal mixer's arrays as views made once per run (and once more at a
        # reallocating fault): a view made in the step loop costs reference-count traffic
        pinv_m = pinv[b, 0]
        null_m = null[b, 0]
        null3_m = null3[b, 0]
        theta_m = theta[b, 0]
        lo_m = sig_lo[b, 0]
        hi_m = sig_hi[b, 0]
        for k in range(nx):
            x[k] = x0[b, k]
            dx[k] = 0.0
        # ---- start: the vehicle is held at x0 with the rotor speeds of its motor state -------
        uz_hold = plant_held_thrust(x, pb, rot_b, omega_hold)
        for i in range(nmax):
            omega_in[i] = omega_hold[i]
            omega_cmd[i] = omega_hold[i]
        actuators_init(omega_hold, aring)
        cqueue[:, :] = 0.0
        truth[:] = 0.0
        disturbance_row(dist, b, 0, db, 0, 1)
        plant_truth(x, pb, rot_b, omega_in, db, omega_scratch, dx, truth, rotor)
        # sensors and estimator start on the held vehicle (turn-on biases drawn here)
        for k in range(NXH):
            xinit[k] = truth[k] if k < 15 else 0.0
        if sensing:
            sensors_init(sp_b, ss, ring, meas, fresh, stamp, rng)
            estimator_init(ep_b, es, eb, xinit, xhat)
        else:  # what both do for ideal estimation (nothing else reads ss, ring, es, eb)
            meas[:] = 0.0
            fresh[:] = 0.0
            stamp[:] = 0.0
            for k in range(NXH):
                xhat[k] = xinit[k]
        diag[:] = 0.0
        memo_clear(trig_memo)
        cascade_init(truth, uz_hold, ob, cs, cx, buf_y, buf_v, buf_vd)
        u_applied[:] = 0.0
        u_applied[0] = uz_hold
        for k in range(NM):
            out_metrics[b, k] = 0.0
        out_metrics[b, M_DIVERGED_AT] = np.nan
        ms[:] = 0.0
        ms[MS_EST_T] = -1.0
        ee[:] = 0.0
        u_last[:] = 0.0
        ms[MS_POWER_PREV] = truth[T_POWER]
        k_ss = int(mplan[b, MP_K_SS])
        band = mplan[b, MP_BAND]
        n_ev = int(mplan[b, MP_NEV])
        sr[:, :] = 0.0
        level = 1
        lvl_due = 1
        clipped_due = False
        t = 0.0
        t1 = 0.0
        row = 0
        diverged = False
        # phases of the step counter (step % ctrl_steps, step % spf_steps, (step + 1) %
        # stride) kept as counters: no integer division per step
        c_phase = 0
        s_phase = 0
        h_phase = 1 % stride
        j = -1
        for step in range(nsteps):
            t = step * dt
            sample = c_phase == 0
            c_phase += 1
            if c_phase == ctrl_steps:
                c_phase = 0
            if sample:
                j += 1  # = step // ctrl_steps
                disturbance_row(dist, b, j, db, 0, 1)
            # ---- plant accelerations on request (oracle differentiator, IMU) ---------------
            spf = False
            if sensing:
                spf = spf_steps > 0 and s_phase == 0
                s_phase += 1
                if s_phase == spf_steps:
                    s_phase = 0
            # dx = dx/dt at x under omega_in, db: the RK4 step below reuses it as its first
            # stage while omega_in, db and the rotor table stay as they are
            have_dx = False
            if accel:
                now_acc = oracle and acc and sample
                if now_acc or spf:
                    want = (NEED_ACC if now_acc else 0) | (NEED_SPF if spf else 0)
                    plant_accelerations(x, pb, rot_b, omega_in, db, want, omega_scratch, dx, truth)
                    have_dx = True
            # ---- sensors and estimator --------------------------------------------------------
            if sensing and not est_ideal:
                sensors_step(step, t, truth, sp_b, ss, ring, meas, fresh, stamp, rng)
                estimator_step(step, meas, fresh, stamp, ep_b, es, eb, xhat, sample)
            else:
                ideal_measure(step, ideal_steps, t, truth, std_b, bias_b, meas, fresh, stamp, rng)
                ideal_estimate(meas, fresh, small_angle, xhat, trig_memo)
            if oracle and acc and sample:
                oracle_accelerations(truth, xhat)
            if sample:
                # the error of the estimate the controller is about to use
                estimation_errors(out_metrics, b, ms, xhat, truth, t, ee, ee_prev)
            # ---- controller -----------------------------------------------------------------
            due = False
            if sample:
                # controller family dispatch (lim[b, L_CTRL_FAMILY]). CTRL_CASCADE: the
                # built-in laws. CTRL_PLUGIN: the plug-in's compiled step, same inputs (xhat, ref
                # row `step`, nominal vector, u_applied = what acted), cmd at its level; a
                # non-zero status stops this run (diverged, reason in out_status);
                # LEVEL_THRUST_ATTITUDE then goes through the shipped inner loop
                if plugin and family == CTRL_PLUGIN:
                    status = plugin_controller(
                        plug_step,
                        t,
                        xhat,
                        ref[step],
                        nominal_b,
                        params_b,
                        pstate,
                        u_applied,
                        cmd,
                        plug_ncmd,
                    )
                    if status != 0:
                        out_status[b] = status
                        diverged = True
                        t1 = t
                        out_metrics[b, M_DIVERGED] = 1.0
                        out_metrics[b, M_DIVERGED_AT] = t
                        history_fill_nan(out_hist, b, row, stride, dt)
                        break
                    level = plug_level
                    diag[:] = 0.0
                    if level == LEVEL_THRUST_ATTITUDE:
                        level = attitude_stage(
                            j,
                            xhat,
                            ref,
                            step,
                            gb,
                            ob,
                            awb,
                            dtc,
                            u_applied,
                            cs,
                            cx,
                            buf_y,
                            buf_v,
                            buf_vd,
                            est,
                            cmd,
                            diag,
                            trig_memo,
                        )
                else:
                    level = built_in_command(
                        j,
                        xhat,
                        ref,
                        step,
                        gb,
                        ob,
                        awb,
                        dtc,
                        u_applied,
                        cs,
                        cx,
                        buf_y,
                        buf_v,
                        buf_vd,
                        est,
                        cmd,
                        diag,
                        trig_memo,
                    )
                if dc == 0:
                    due = True
                    lvl_due = level
                    clipped_due = diag[DG_THRUST_CLIPPED] > 0.5
                    for i in range(ncmd):
                        cmd_due[i] = cmd[i]
            # ---- computation delay ------------------------------------------------------------
            if dc > 0:
                slot = step % (dc + 1)
                for i in range(ncmd):
                    cqueue[slot, i] = cmd[i]
                cqueue[slot, ncmd] = level if sample else 0.0
                cqueue[slot, ncmd + 1] = 1.0 if sample else 0.0
                cqueue[slot, ncmd + 2] = diag[DG_THRUST_CLIPPED]
                old = (step + 1) % (dc + 1)
                if step >= dc and cqueue[old, ncmd + 1] > 0.5:
                    due = True
                    lvl_due = int(cqueue[old, ncmd])
                    clipped_due = cqueue[old, ncmd + 2] > 0.5
                    for i in range(ncmd):
                        cmd_due[i] = cqueue[old, i]
            # ---- allocation -------------------------------------------------------------------
            if due:
                if faulted and mix == 0 and lim[b, L_REALLOC] > 0.5:
                    mix = 1
                    pinv_m = pinv[b, 1]
                    null_m = null[b, 1]
                    null3_m = null3[b, 1]
                    theta_m = theta[b, 1]
                    lo_m = sig_lo[b, 1]
                    hi_m = sig_hi[b, 1]
                saturated = allocation_stage(
                    lvl_due,
                    cmd_due,
                    pinv_m,
                    null_m,
                    null3_m,
                    theta_m,
                    lo_m,
                    hi_m,
                    alloc_work,
                    omega_cmd,
                    u_applied,
                )
                control_metrics(
                    out_metrics,
                    b,
                    ms,
                    u_applied,
                    u_last,
                    min(dtc, (nsteps - step) * dt),
                    saturated or clipped_due,
                )
            # ---- actuators --------------------------------------------------------------------
            if due or da > 0:
                actuators_stage(step, da, omega_cmd, pb, aring, omega_in)
                if accel and have_dx:
                    # dx/dt at x under the new command: its motor rows, or all of it again
                    have_dx = plant_command_changed(x, pb, omega_in, dx)
            # ---- errors at t = 0 (for the trapezoid) ------------------------------------------
            if step == 0:
                tracking_errors(truth, ref, 0, diag, e_prev)
                step_response_update(
                    sr, steps_b, n_ev, 0.0, truth[T_POS], truth[T_POS + 1], truth[T_POS + 2], band
                )
                write_history(
                    out_hist, b, 0, 0.0, truth, rotor, n, ref, 0, diag, u_applied, 0.0, ee
                )
                row = 1
            # ---- plant: rotor fault, RK4 step, truth --------------------------------------------
            if not faulted and t + 0.5 * dt >= lim[b, L_T_FAULT]:
                faulted = True
                rot_b = rot_fault[b]
                have_dx = False
            plant_step(
                x, dt, pb, rot_b, omega_in, db, have_dx, dx, k1, k2, k3, k4, xs, omega_scratch
            )
            t1 = (step + 1) * dt
            finite = plant_truth(x, pb, rot_b, omega_in, db, omega_scratch, dx, truth, rotor)
            # ---- metrics on the true state ----------------------------------------------------
            true_state_metrics(
                out_metrics,
                b,
                ms,
                truth,
                ref,
                step,
                diag,
                e,
                e_prev,
                dt,
                t,
                t1,
                k_ss,
                sr,
                steps_b,
                n_ev,
                band,
            )
            at_row = h_phase == 0
            h_phase += 1
            if h_phase == stride:
                h_phase = 0
            if at_row and row < out_hist.shape[1]:
                write_history(
                    out_hist,
                    b,
                    row,
                    t1,
                    truth,
                    rotor,
                    n,
                    ref,
                    step + 1,
                    diag,
                    u_applied,
                    out_metrics[b, M_ENERGY],
                    ee,
                )
                row += 1
            # ---- divergence -------------------------------------------------------------------
            bad = not finite
            if abs(truth[T_EUL]) > div_angle or abs(truth[T_EUL + 1]) > div_angle:
                bad = True
            if e[E_POS] > div_pos:
                bad = True
            if bad:
                diverged = True
                out_metrics[b, M_DIVERGED] = 1.0
                out_metrics[b, M_DIVERGED_AT] = t1
                history_fill_nan(out_hist, b, row, stride, dt)
                break
        step_response_finish(out_metrics, b, sr, steps_b, n_ev)
        out_metrics[b, M_SAT_FRACTION] = ms[MS_SAT] / max(ms[MS_CTRL], 1.0)
        out_metrics[b, M_DURATION] = t1 if diverged else nsteps * dt

    return fly_run
