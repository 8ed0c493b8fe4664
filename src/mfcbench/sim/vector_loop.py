"""The closed loop vectorised across runs: the staged loop of :mod:`mfcbench.sim.loop` for blocks
of runs stepped in lock-step, with the plant's RK4 step computed for every run of a block at
once (vehicles innermost, :func:`mfcbench.dynamics.batch.make_rk4_block`).

Per block of ``vb`` runs (:func:`vector_loop`'s ``block``; simulate_runs chooses it,
:mod:`mfcbench.sim.layout`) and per simulation step k, in the staged
loop's order:

    each run: its events of the step (controller sample and its disturbance row, specific
              force for the IMU, accelerations for the oracle differentiator)
    block:    when a run needs the accelerations, stage 0 of the RK4 step for every run first
              (its k1 is dx/dt at x: the staged loop's plant_accelerations)
    each run: specific force and accelerations from k1; realistic sensors
              (:func:`mfcbench.sensors.stage.sensors_step`) and the filter estimator
              (:func:`mfcbench.estimation.stage.estimator_step`: complementary or EKF), or the
              ideal measurement and estimate; the oracle; estimation errors; the Fig. 6
              cascade (:func:`mfcbench.control.cascade.built_in_command`, all built-in laws);
              the compute-delay queue; allocation (eq. 18), control metrics, actuators (delay,
              clip) -> the block's command rows (with k1 evaluated: its motor rows again under
              the new command, as plant_command_changed; a run without motor lag or with a
              rotor fault at this step has the whole step evaluated again)
    block:    RK4 step of eqs. (1)-(10) for all runs (vectorised, bit-identical to rk4_step),
              then the Euler angles of every run's quaternion (one loop over the lanes)
    each run: truth (plant stage), tracking metrics on the true state, history, divergence

Every stage is the staged loop's own kernel called with the same arrays, so each run's metrics
and history equal :func:`mfcbench.sim.loop.run_batch`'s bit for bit, whatever the batch size,
the block and the lane (tested in tests/test_vector_loop.py). A run that diverges stops being
processed; its lane keeps being integrated with the others and is ignored.

Sensor and ideal-measurement noise is drawn from each lane's own generator state
(mfcbench.sensors.rng), seeded with its run's seed: the staged loop's sequence. The sensor
delay lines, the estimator buffers and the compute-delay queue have the batch's largest depths,
as in the staged loop. Runs it does not take (refused by :func:`vector_support` with the
reason; the library entry point :func:`mfcbench.sim.batch.simulate_runs` sends them to the
staged loop, and chooses the block size, :mod:`mfcbench.sim.layout`): controller plug-ins, the
simplified model (eq. 19) and the direct-u plant shortcut.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np

from .._jit import LEAF_OPTIONS, cache_closure, inline_leaf
from ..airframe.allocation import allocation_stage
from ..angles import memo_clear
from ..control.cascade import built_in_command, cascade_init
from ..control.plugin_config import PluginControllerConfig
from ..dynamics import batch as bk
from ..dynamics import indices as ix
from ..dynamics.actuators import actuators_init, actuators_stage
from ..dynamics.plant_stage import plant_held_thrust, plant_truth
from ..estimation.ideal import ideal_estimate
from ..estimation.layout import E_KIND, EST_IDEAL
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
)
from ..sensors.ideal import ideal_measure
from ..sensors.rng import rng_seed
from ..sensors.stage import sensors_init, sensors_step
from . import batch as sb
from . import vector_stages as vs
from .contracts import (
    DG_THRUST_CLIPPED,
    L_ACTUATOR_STEPS,
    L_COMPUTE_STEPS,
    L_CTRL_STEPS,
    L_DIV_ANGLE,
    L_DIV_POS,
    L_DT,
    L_EB_DEPTH,
    L_HIST_STRIDE,
    L_IDEAL_STEPS,
    L_NEED,
    L_NSTEPS,
    L_REALLOC,
    L_RING_DEPTH,
    L_SMALL_ANGLE,
    L_SPF_STEPS,
    L_T_FAULT,
    LEVEL_U,
    NEED_ACC,
    NEED_EUL_RATE,
    NXH,
    S_POS,
    T_EUL,
    T_POS,
    T_POWER,
)
from .disturbance_rows import disturbance_row
from .history import history_fill_nan, write_history
from .loop import fly_variant
from .metrics_stage import (
    MS_CTRL,
    MS_EST_T,
    MS_POWER_PREV,
    MS_SAT,
    control_metrics,
    estimation_errors,
    step_response_finish,
    step_response_update,
    tracking_errors,
)
from .vector_stages import LF_ACTIVE, LF_DIVERGED, LF_FAULTED, LF_MIX, LF_ROW, LF_T1

__all__ = ["simulate_runs_vector", "vector_loop", "vector_support"]


def _make(nr: int, vb: int, sensing: bool, oracle: bool) -> Any:
    """The lock-step closed loop for ``nr`` rotor slots and blocks of ``vb`` lanes; without
    ``sensing`` (no run of the batch has realistic sensors and a filter estimator) or ``oracle``
    (none has the exact differentiator) those stages are left out of the kernel: numba prunes
    the branches on these compile-time constants, so their kernels are not even compiled."""
    nx = ix.NX_BODY + nr
    s_x, s_xs, _, _, _, s_c, s_d = bk.scratch_layout(nr)
    rk4_block = bk.make_rk4_block(nr, vb)
    rk4_stage, rk4_finish = bk.make_rk4_parts(nr, vb)
    load_rotors, load_params = vs.make_loaders(nr, vb)
    euler_block, truth_lane = vs.make_truth_lane(nr, vb)
    spf_lane, acc_lane, motor_rows_lane = vs.make_accel_lanes(nr, vb)
    ncmd = max(nr, 4)
    # a stage that needs stage 0 of the RK4 step (k1) before the lanes' stages: the events of
    # every lane first; else each lane's events at the start of its own stages (one pass)
    early = sensing or oracle

    @inline_leaf
    def lane_events(step, j, b, li, dist, s):
        """This step's events of lane j (run b): NOW_SAMPLE (the controller sample, its
        disturbance row into the block's rows), NOW_ACC (the oracle's accelerations at it),
        NOW_SPF (the IMU's specific force)."""
        now = 0
        if step == li[j, vs.LI_NEXT_CTRL]:
            now = vs.NOW_SAMPLE
            jj = li[j, vs.LI_SAMPLE]
            li[j, vs.LI_NEXT_CTRL] = step + li[j, vs.LI_CTRL]
            li[j, vs.LI_SAMPLE] = jj + 1
            # the block's disturbance rows (db: the start's)
            disturbance_row(dist, b, jj, s, s_d * vb + j, vb)
            if oracle and li[j, vs.LI_ORACLE] == 1:
                now |= vs.NOW_ACC
        if li[j, vs.LI_SPF] > 0 and step == li[j, vs.LI_NEXT_SPF]:
            li[j, vs.LI_NEXT_SPF] = step + li[j, vs.LI_SPF]
            now |= vs.NOW_SPF
        return now

    @numba.njit(**LEAF_OPTIONS)
    def blocks(
        first,
        last,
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
        s,
        lf,
        li,
        xl,
        dxl,
        truth,
        rotor,
        meas,
        fresh,
        stamp,
        xhat,
        cmd,
        diag,
        omega_cmd,
        omega_in,
        omega_hold,
        omega_scratch,
        u_applied,
        u_last,
        alloc_work,
        cs,
        cx,
        buf_y,
        buf_v,
        buf_vd,
        est,
        aring,
        e,
        e_prev,
        ms,
        ee,
        ee_prev,
        sr,
        db,
        rng,
        ss,
        ring,
        es,
        eb,
        xinit,
        cqueue,
        cmd_due,
        eul,
        trig_memo,
    ):
        """Simulate the runs of blocks first .. last - 1 (block c: runs c vb .. c vb + vb - 1;
        lanes past the batch repeat its last run and are not processed). Arguments as
        :func:`mfcbench.sim.loop.run_batch`, then the block's scratch s and the per-lane
        stage arrays (leading dimension vb)."""
        nb = x0.shape[0]
        nd = db.shape[1]
        for blk in range(first, last):
            j0 = blk * vb
            nj = min(vb, nb - j0)
            # ---- start of every run of the block (run_batch's start, lane by lane) ---------
            for j in range(vb):
                b = min(j0 + j, nb - 1)
                pb = p[b]
                n = int(pb[ix.P_NROT])
                x = xl[j]
                for k in range(nx):
                    x[k] = x0[b, k]
                    dxl[j, k] = 0.0
                load_params(s, j, pb)
                load_rotors(s, j, rot[b], n)
                for k in range(nx):
                    s[(s_x + k) * vb + j] = x[k]
                    s[(s_xs + k) * vb + j] = x[k]
                lf[j, LF_ACTIVE] = 1.0 if j < nj else 0.0
                lf[j, LF_FAULTED] = 0.0
                lf[j, LF_MIX] = 0.0
                lf[j, LF_ROW] = 0.0
                lf[j, LF_T1] = 0.0
                lf[j, LF_DIVERGED] = 0.0
                ctrl_b = int(lim[b, L_CTRL_STEPS])
                li[j, vs.LI_CTRL] = ctrl_b
                li[j, vs.LI_NEXT_CTRL] = 0
                li[j, vs.LI_SAMPLE] = 0
                li[j, vs.LI_MEAS] = int(lim[b, L_IDEAL_STEPS])
                li[j, vs.LI_NEXT_MEAS] = 0
                li[j, vs.LI_DA] = int(lim[b, L_ACTUATOR_STEPS])
                li[j, vs.LI_STRIDE] = int(lim[b, L_HIST_STRIDE])
                li[j, vs.LI_NEXT_HIST] = int(lim[b, L_HIST_STRIDE])
                li[j, vs.LI_NEV] = int(mplan[b, MP_NEV])
                li[j, vs.LI_KSS] = int(mplan[b, MP_K_SS])
                li[j, vs.LI_NROT] = n
                li[j, vs.LI_MOTOR] = 1 if int(pb[ix.P_FLAGS]) & ix.EFFECT_MOTOR else 0
                li[j, vs.LI_NULL0] = vs.null_is_zero(null[b, 0])
                li[j, vs.LI_NULL0 + 1] = vs.null_is_zero(null[b, 1])
                li[j, vs.LI_SPF] = int(lim[b, L_SPF_STEPS])
                li[j, vs.LI_NEXT_SPF] = 0
                li[j, vs.LI_DC] = int(lim[b, L_COMPUTE_STEPS])
                li[j, vs.LI_FILTER] = 0 if int(ep[b, E_KIND]) == EST_IDEAL else 1
                li[j, vs.LI_ORACLE] = 1 if int(lim[b, L_NEED]) & NEED_ACC else 0
                li[j, vs.LI_RATES] = 1 if int(lim[b, L_NEED]) & (NEED_ACC | NEED_EUL_RATE) else 0
                li[j, vs.LI_NOW] = 0
                rng_seed(rng[j], seeds[b])
                uz_hold = plant_held_thrust(x, pb, rot[b], omega_hold[j])
                for i in range(nr):
                    omega_in[j, i] = omega_hold[j, i]
                    omega_cmd[j, i] = omega_hold[j, i]
                actuators_init(omega_hold[j], aring[j])
                truth[j, :] = 0.0
                disturbance_row(dist, b, 0, db[j], 0, 1)
                plant_truth(
                    x, pb, rot[b], omega_in[j], db[j], omega_scratch[j], dxl[j], truth[j], rotor[j]
                )
                # the block's command and disturbance rows at the start (stage 0 of the first
                # step may be evaluated before the lane loop writes them)
                for i in range(nr):
                    s[(s_c + i) * vb + j] = omega_in[j, i]
                for k in range(nd):
                    s[(s_d + k) * vb + j] = db[j, k]
                meas[j, :] = 0.0
                for k in range(NXH):
                    xinit[j, k] = truth[j, k] if k < 15 else 0.0
                if sensing:
                    sensors_init(sp[b], ss[j], ring[j], meas[j], fresh[j], stamp[j], rng[j])
                    estimator_init(ep[b], es[j], eb[j], xinit[j], xhat[j])
                else:  # what both do for ideal estimation (nothing else reads ss, ring, es, eb)
                    vs.ideal_sensing_init(fresh[j], stamp[j], xinit[j], xhat[j])
                diag[j, :] = 0.0
                memo_clear(trig_memo[j])
                cmd[j, :] = 0.0
                cqueue[j, :, :] = 0.0
                cascade_init(
                    truth[j], uz_hold, opts[b], cs[j], cx[j], buf_y[j], buf_v[j], buf_vd[j]
                )
                u_applied[j, :] = 0.0
                u_applied[j, 0] = uz_hold
                if j < nj:
                    for k in range(NM):
                        out_metrics[b, k] = 0.0
                    out_metrics[b, M_DIVERGED_AT] = np.nan
                ms[j, :] = 0.0
                ms[j, MS_EST_T] = -1.0
                ee[j, :] = 0.0
                u_last[j, :] = 0.0
                ms[j, MS_POWER_PREV] = truth[j, T_POWER]
                sr[j, :, :] = 0.0
            nsteps = int(lim[j0, L_NSTEPS])
            dt = lim[j0, L_DT]
            for step in range(nsteps):
                t = step * dt
                # ---- this step's events; with sensing or the oracle those of every lane first,
                # then stage 0 of the RK4 step when a lane needs the accelerations (IMU specific
                # force, oracle): its k1 is the staged loop's plant_accelerations, and the step
                # goes on from it ----------------------------------------------------------------
                need_k1 = False
                if early:
                    for j in range(nj):
                        if lf[j, LF_ACTIVE] < 0.5:
                            continue
                        now = lane_events(step, j, j0 + j, li, dist, s)
                        li[j, vs.LI_NOW] = now
                        if now & (vs.NOW_SPF | vs.NOW_ACC):
                            need_k1 = True
                if need_k1:
                    rk4_stage(s, dt, 0)
                redo = False  # a lane's k1 no longer holds: the whole RK4 step again
                for j in range(nj):
                    if lf[j, LF_ACTIVE] < 0.5:
                        continue
                    b = j0 + j
                    pb = p[b]
                    ctrl_steps = li[j, vs.LI_CTRL]
                    dtc = dt * ctrl_steps
                    now = li[j, vs.LI_NOW] if early else lane_events(step, j, b, li, dist, s)
                    sample = (now & vs.NOW_SAMPLE) != 0
                    jj = li[j, vs.LI_SAMPLE] - 1
                    ref = refs[ref_id[b]]
                    tj = truth[j]
                    xh = xhat[j]
                    if sensing and now & vs.NOW_SPF:
                        spf_lane(s, j, pb[ix.P_G], tj)
                    if oracle and now & vs.NOW_ACC:
                        acc_lane(s, j, pb, dxl[j], tj)
                    if sensing and li[j, vs.LI_FILTER] == 1:
                        sensors_step(
                            step, t, tj, sp[b], ss[j], ring[j], meas[j], fresh[j], stamp[j], rng[j]
                        )
                        estimator_step(
                            step, meas[j], fresh[j], stamp[j], ep[b], es[j], eb[j], xh, sample
                        )
                    elif step == li[j, vs.LI_NEXT_MEAS]:
                        li[j, vs.LI_NEXT_MEAS] = step + li[j, vs.LI_MEAS]
                        ideal_measure(
                            step,
                            li[j, vs.LI_MEAS],
                            t,
                            tj,
                            noise_std[b],
                            noise_bias[b],
                            meas[j],
                            fresh[j],
                            stamp[j],
                            rng[j],
                        )
                        ideal_estimate(
                            meas[j], fresh[j], lim[b, L_SMALL_ANGLE] > 0.5, xh, trig_memo[j]
                        )
                    else:
                        fresh[j, S_POS] = 0.0
                    if oracle and now & vs.NOW_ACC:
                        oracle_accelerations(tj, xh)
                    nsteps_b = nsteps
                    cj = cmd[j]
                    dj = diag[j]
                    dc = li[j, vs.LI_DC]
                    due = False
                    level = 0
                    clipped_due = False
                    cd = cj
                    if sample:
                        estimation_errors(out_metrics, b, ms[j], xh, tj, t, ee[j], ee_prev[j])
                        level = built_in_command(
                            jj,
                            xh,
                            ref,
                            step,
                            gains[b],
                            opts[b],
                            alg_w[b],
                            dtc,
                            u_applied[j],
                            cs[j],
                            cx[j],
                            buf_y[j],
                            buf_v[j],
                            buf_vd[j],
                            est[j],
                            cj,
                            dj,
                            trig_memo[j],
                        )
                        if dc == 0:
                            due = True
                            clipped_due = dj[DG_THRUST_CLIPPED] > 0.5
                    if dc > 0:
                        # the staged loop's compute-delay queue (cmd, level, valid, clipped)
                        cq = cqueue[j]
                        slot = step % (dc + 1)
                        for i in range(ncmd):
                            cq[slot, i] = cj[i]
                        cq[slot, ncmd] = level if sample else 0.0
                        cq[slot, ncmd + 1] = 1.0 if sample else 0.0
                        cq[slot, ncmd + 2] = dj[DG_THRUST_CLIPPED]
                        old = (step + 1) % (dc + 1)
                        if step >= dc and cq[old, ncmd + 1] > 0.5:
                            due = True
                            level = int(cq[old, ncmd])
                            clipped_due = cq[old, ncmd + 2] > 0.5
                            cd = cmd_due[j]
                            for i in range(ncmd):
                                cd[i] = cq[old, i]
                    if due:
                        if lf[j, LF_FAULTED] > 0.5 and lim[b, L_REALLOC] > 0.5:
                            lf[j, LF_MIX] = 1.0
                        mix = int(lf[j, LF_MIX])
                        fast = -1
                        if level == LEVEL_U and li[j, vs.LI_NULL0 + mix] == 1:
                            fast = vs.allocation_lane(
                                cd, pinv[b, mix], null[b, mix], theta[b, mix], sig_lo[b, mix],
                                sig_hi[b, mix], omega_cmd[j], u_applied[j],
                            )  # fmt: skip
                        if fast >= 0:
                            saturated = fast == 0
                        else:
                            saturated = allocation_stage(
                                level,
                                cd,
                                pinv[b, mix],
                                null[b, mix],
                                null3[b, mix],
                                theta[b, mix],
                                sig_lo[b, mix],
                                sig_hi[b, mix],
                                alloc_work[j],
                                omega_cmd[j],
                                u_applied[j],
                            )
                        control_metrics(
                            out_metrics,
                            b,
                            ms[j],
                            u_applied[j],
                            u_last[j],
                            min(dtc, (nsteps_b - step) * dt),
                            saturated or clipped_due,
                        )
                    da = li[j, vs.LI_DA]
                    if due or da > 0:
                        actuators_stage(step, da, omega_cmd[j], pb, aring[j], omega_in[j])
                        if need_k1:
                            if li[j, vs.LI_MOTOR] == 1:
                                motor_rows_lane(s, j, omega_in[j], dt)
                            else:
                                redo = True
                    if step == 0:
                        tracking_errors(tj, ref, 0, diag[j], e_prev[j])
                        n_ev = li[j, vs.LI_NEV]
                        if n_ev > 0:
                            steps_b = mplan[b, MP_EV : MP_EV + n_ev * NSE].reshape((n_ev, NSE))
                            step_response_update(
                                sr[j],
                                steps_b,
                                n_ev,
                                0.0,
                                tj[T_POS],
                                tj[T_POS + 1],
                                tj[T_POS + 2],
                                mplan[b, MP_BAND],
                            )
                        write_history(
                            out_hist,
                            b,
                            0,
                            0.0,
                            tj,
                            rotor[j],
                            int(pb[ix.P_NROT]),
                            ref,
                            0,
                            diag[j],
                            u_applied[j],
                            0.0,
                            ee[j],
                        )
                        lf[j, LF_ROW] = 1.0
                    if lf[j, LF_FAULTED] < 0.5 and t + 0.5 * dt >= lim[b, L_T_FAULT]:
                        lf[j, LF_FAULTED] = 1.0
                        load_rotors(s, j, rot_fault[b], li[j, vs.LI_NROT])
                        redo = True
                    # the block's command rows for this step
                    for i in range(nr):
                        s[(s_c + i) * vb + j] = omega_in[j, i]
                # ---- plant: one RK4 step of every lane ---------------------------------------
                if need_k1 and not redo:
                    for st in range(1, 4):
                        rk4_stage(s, dt, st)
                    rk4_finish(s, dt)
                else:
                    if need_k1:
                        # stage 0 moved xs: back to x, and the step from its start
                        for k in range(nx):
                            for j in range(vb):
                                s[(s_xs + k) * vb + j] = s[(s_x + k) * vb + j]
                    rk4_block(s, dt)
                # parked lanes (past the batch, or diverged) restart from their run's start
                # state and hold command at every step: left alone they fall without command,
                # their numbers decay into subnormals, and those slow every lane of the block
                # several times over (lanes are independent: the others' numbers are the same)
                for j in range(vb):
                    if lf[j, LF_ACTIVE] < 0.5:
                        bp = min(j0 + j, nb - 1)
                        for k in range(nx):
                            s[(s_x + k) * vb + j] = x0[bp, k]
                            s[(s_xs + k) * vb + j] = x0[bp, k]
                        for i in range(nr):
                            s[(s_c + i) * vb + j] = omega_hold[j, i]
                t1 = (step + 1) * dt
                euler_block(s, eul)
                alive = 0
                for j in range(nj):
                    if lf[j, LF_ACTIVE] < 0.5:
                        continue
                    b = j0 + j
                    rot_b = rot_fault[b] if lf[j, LF_FAULTED] > 0.5 else rot[b]
                    tj = truth[j]
                    finite = truth_lane(
                        s, j, li[j, vs.LI_NROT], li[j, vs.LI_MOTOR] == 1, rot_b, omega_in[j],
                        eul, tj, rotor[j], li[j, vs.LI_RATES] == 1,
                    )  # fmt: skip
                    ref = refs[ref_id[b]]
                    ej = e[j]
                    lf[j, LF_T1] = t1
                    vs.tracking_lane(
                        out_metrics, b, ms[j], tj, ref, step + 1, diag[j], ej, e_prev[j], dt, t,
                        t1, step >= li[j, vs.LI_KSS],
                    )  # fmt: skip
                    n_ev = li[j, vs.LI_NEV]
                    if n_ev > 0:
                        steps_b = mplan[b, MP_EV : MP_EV + n_ev * NSE].reshape((n_ev, NSE))
                        step_response_update(
                            sr[j], steps_b, n_ev, t1, tj[T_POS], tj[T_POS + 1], tj[T_POS + 2],
                            mplan[b, MP_BAND],
                        )  # fmt: skip
                    stride = li[j, vs.LI_STRIDE]
                    row = int(lf[j, LF_ROW])
                    if step + 1 == li[j, vs.LI_NEXT_HIST]:
                        li[j, vs.LI_NEXT_HIST] = step + 1 + stride
                        if row < out_hist.shape[1]:
                            write_history(
                                out_hist,
                                b,
                                row,
                                t1,
                                tj,
                                rotor[j],
                                li[j, vs.LI_NROT],
                                ref,
                                step + 1,
                                diag[j],
                                u_applied[j],
                                out_metrics[b, M_ENERGY],
                                ee[j],
                            )
                            row += 1
                            lf[j, LF_ROW] = row
                    div_angle = lim[b, L_DIV_ANGLE]
                    bad = not finite
                    if abs(tj[T_EUL]) > div_angle or abs(tj[T_EUL + 1]) > div_angle:
                        bad = True
                    if ej[E_POS] > lim[b, L_DIV_POS]:
                        bad = True
                    if bad:
                        lf[j, LF_DIVERGED] = 1.0
                        lf[j, LF_ACTIVE] = 0.0
                        out_metrics[b, M_DIVERGED] = 1.0
                        out_metrics[b, M_DIVERGED_AT] = t1
                        history_fill_nan(out_hist, b, row, stride, dt)
                    else:
                        alive += 1
                if alive == 0:
                    break
            # ---- end of every run ------------------------------------------------------------
            for j in range(nj):
                b = j0 + j
                n_ev = int(mplan[b, MP_NEV])
                steps_b = mplan[b, MP_EV : MP_EV + n_ev * NSE].reshape((n_ev, NSE))
                step_response_finish(out_metrics, b, sr[j], steps_b, n_ev)
                out_metrics[b, M_SAT_FRACTION] = ms[j, MS_SAT] / max(ms[j, MS_CTRL], 1.0)
                diverged = lf[j, LF_DIVERGED] > 0.5
                out_metrics[b, M_DURATION] = lf[j, LF_T1] if diverged else nsteps * dt

    return blocks


_CACHE: dict[tuple[int, int, bool, bool], Any] = {}


def _kernel(nr: int, vb: int, sensing: bool = False, oracle: bool = False) -> Any:
    """The kernel for ``nr`` rotor slots, blocks of ``vb`` lanes and the stages of
    :func:`_make` (the variant is part of the closure, hence of its cache key)."""
    key = (nr, vb, bool(sensing), bool(oracle))
    if key not in _CACHE:
        _CACHE[key] = cache_closure(_make(*key))
    return _CACHE[key]


def spec_variant(spec: sb.RunSpec) -> tuple[bool, bool]:
    """(sensing, oracle) of :func:`_kernel` for a batch of runs like ``spec`` (before packing;
    :func:`mfcbench.sim.loop.fly_variant` of the packed arrays)."""
    exact = getattr(spec.controller, "differentiator", None) == "exact"
    return spec.estimation.kind != "ideal", exact


def vector_loop(*args: Any, threads: int | None = None, block: int | None = None) -> None:
    """:func:`mfcbench.sim.loop.run_batch`'s arguments (the plug-in arguments are ignored) for
    runs that :func:`vector_support` accepts, every run with the same step count and dt; fills
    out_metrics and out_hist as run_batch does. Blocks are shared among ``threads`` threads
    (default numba.get_num_threads()); ``block``: runs per block (default 16, 1 for a single
    run)."""
    (p, rot, rot_fault, x0, gains, opts, alg_w, pinv, null, null3, theta, sig_lo, sig_hi, refs,
     ref_id, dist, noise_std, noise_bias, sp, ep, seeds, lim, mplan, out_metrics,
     out_hist) = args[:25]  # fmt: skip
    nb = x0.shape[0]
    if nb == 0:
        return
    if np.any(lim[:, L_NSTEPS] != lim[0, L_NSTEPS]) or np.any(lim[:, L_DT] != lim[0, L_DT]):
        raise ValueError("the vectorised loop needs one step count and dt for the batch")
    nmax = rot.shape[1]
    vb = block or (bk.BLOCK if nb > 1 else 1)
    run = _kernel(nmax, vb, *fly_variant(ep, lim)[:2])  # no plug-ins here
    nblocks = (nb + vb - 1) // vb
    nt = max(1, min(threads or numba.get_num_threads(), nblocks))
    cuts = [nblocks * t // nt for t in range(nt + 1)]
    nev = max((mplan.shape[1] - NMP_FIXED) // NSE, 1)
    depth = int(np.max(lim[:, L_ACTUATOR_STEPS])) + 1
    # the staged loop's depths: the batch's largest
    depths = (
        int(np.max(lim[:, L_RING_DEPTH])),
        int(np.max(lim[:, L_EB_DEPTH])),
        int(np.max(lim[:, L_COMPUTE_STEPS])) + 1,
    )

    def work(t: int) -> None:
        scratch = np.zeros(bk.scratch_rows(nmax) * vb)
        lanes = vs.lane_arrays(vb, x0.shape[1], nmax, alg_w.shape[2], nev, depth, ix.ND, *depths)
        run(
            cuts[t], cuts[t + 1], p, rot, rot_fault, x0, gains, opts, alg_w, pinv, null, null3,
            theta, sig_lo, sig_hi, refs, ref_id, dist, noise_std, noise_bias, sp, ep, seeds, lim,
            mplan, out_metrics, out_hist, scratch, *lanes,
        )  # fmt: skip

    if nt == 1:
        work(0)
        return
    with ThreadPoolExecutor(nt) as pool:
        list(pool.map(work, range(nt)))


def vector_support(spec: sb.RunSpec) -> str | None:
    """None when the vectorised loop takes this run, else the reason it does not."""
    if isinstance(spec.controller, PluginControllerConfig):
        return "controller plug-ins run in the staged loop"
    if spec.plant.model != "full" or spec.plant.inputs != "rotor_speeds":
        return (
            f"the vectorised loop flies the full model with rotor-speed inputs "
            f"(got model={spec.plant.model!r}, inputs={spec.plant.inputs!r})"
        )
    if spec.plant.airframe.n_rotors > bk.MAX_ROTORS:
        return f"at most {bk.MAX_ROTORS} rotors"
    return None


def simulate_runs_vector(
    specs: Sequence[sb.RunSpec], *, fallback: bool = True, threads: int | None = None
) -> list[sb.RunResult]:
    """:func:`mfcbench.sim.batch.simulate_runs` with ``layout="vector"``: every run the
    vectorised loop takes flies in it, whatever the size of its group. Runs it does not take
    (:func:`vector_support`) go to the staged loop when ``fallback``, else raise ValueError
    naming the first such run and the reason."""
    if not fallback:
        for i, s in enumerate(specs):
            reason = vector_support(s)
            if reason is not None:
                raise ValueError(f"run {i} ({s.controller.name!r}): {reason}")
    return sb.simulate_runs(specs, threads=threads, layout="vector")
