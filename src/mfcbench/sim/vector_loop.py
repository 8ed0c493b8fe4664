"""The closed loop vectorised across runs: the staged loop of :mod:`mfcbench.sim.loop` for blocks
of runs stepped in lock-step, with the plant's RK4 step computed for every run of a block at
once (vehicles innermost, :func:`mfcbench.dynamics.batch.make_rk4_block`).

Per block of ``vb`` runs (16, or 1 for a batch of one) and per simulation step k, in the staged
loop's order:

    each run: disturbance row, ideal measurement and estimate, estimation errors, the Fig. 6
              cascade (:func:`mfcbench.control.cascade.built_in_command`, all built-in laws),
              allocation (eq. 18), control metrics, actuators (delay, clip) -> the block's
              command rows
    block:    RK4 step of eqs. (1)-(10) for all runs (vectorised, bit-identical to rk4_step)
    each run: truth (plant stage), tracking metrics on the true state, history, divergence

Every stage is the staged loop's own kernel called with the same arrays, so each run's metrics
and history equal :func:`mfcbench.sim.loop.run_batch`'s bit for bit, whatever the batch size,
the block and the lane (tested in tests/test_vector_loop.py). A run that diverges stops being
processed; its lane keeps being integrated with the others and is ignored.

Ideal-measurement noise is drawn from each lane's own generator state (mfcbench.sensors.rng),
seeded with its run's seed: the staged loop's sequence. Runs it does not take (refused by
:func:`vector_support` with the reason; the library entry point :func:`simulate_runs_vector`
sends them to the staged loop): controller plug-ins, a filter estimator or realistic sensors,
the oracle differentiator, a controller compute delay,
the simplified model (eq. 19) and the direct-u plant shortcut.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np

from ..airframe.allocation import allocation_stage
from ..control.cascade import built_in_command, cascade_init
from ..control.plugin_config import PluginControllerConfig
from ..dynamics import batch as bk
from ..dynamics import indices as ix
from ..dynamics.actuators import actuators_init, actuators_stage
from ..dynamics.plant_stage import plant_held_thrust, plant_truth
from ..estimation.ideal import ideal_estimate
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
from . import batch as sb
from . import vector_stages as vs
from .contracts import (
    DG_THRUST_CLIPPED,
    L_ACTUATOR_STEPS,
    L_CTRL_STEPS,
    L_DIV_ANGLE,
    L_DIV_POS,
    L_DT,
    L_HIST_STRIDE,
    L_IDEAL_STEPS,
    L_NSTEPS,
    L_REALLOC,
    L_SMALL_ANGLE,
    L_T_FAULT,
    LEVEL_U,
    NXH,
    S_POS,
    T_EUL,
    T_POS,
    T_POWER,
)
from .history import history_fill_nan, write_history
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

_LEAF: dict[str, Any] = {"cache": True, "error_model": "numpy", "nogil": True, "_nrt": False}


def _make(nr: int, vb: int) -> Any:
    """The lock-step closed loop for ``nr`` rotor slots and blocks of ``vb`` lanes."""
    nx = ix.NX_BODY + nr
    s_x, s_xs, _, _, _, s_c, s_d = bk.scratch_layout(nr)
    rk4_block = bk.make_rk4_block(nr, vb)
    load_rotors, load_params = vs.make_loaders(nr, vb)
    truth_lane = vs.make_truth_lane(nr, vb)

    @numba.njit(**_LEAF)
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
                uz_hold = plant_held_thrust(x, pb, rot[b], omega_hold[j])
                for i in range(nr):
                    omega_in[j, i] = omega_hold[j, i]
                    omega_cmd[j, i] = omega_hold[j, i]
                actuators_init(omega_hold[j], aring[j])
                truth[j, :] = 0.0
                for k in range(nd):
                    db[j, k] = dist[b, 0, k]
                plant_truth(
                    x, pb, rot[b], omega_in[j], db[j], omega_scratch[j], dxl[j], truth[j], rotor[j]
                )
                meas[j, :] = 0.0
                fresh[j, :] = 0.0
                stamp[j, :] = 0.0
                for k in range(NXH):
                    xhat[j, k] = truth[j, k] if k < 15 else 0.0
                diag[j, :] = 0.0
                cmd[j, :] = 0.0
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
                rng_seed(rng[j], seeds[b])
            nsteps = int(lim[j0, L_NSTEPS])
            dt = lim[j0, L_DT]
            for step in range(nsteps):
                t = step * dt
                for j in range(nj):
                    if lf[j, LF_ACTIVE] < 0.5:
                        continue
                    b = j0 + j
                    pb = p[b]
                    ctrl_steps = li[j, vs.LI_CTRL]
                    dtc = dt * ctrl_steps
                    sample = step == li[j, vs.LI_NEXT_CTRL]
                    jj = li[j, vs.LI_SAMPLE]
                    if sample:
                        li[j, vs.LI_NEXT_CTRL] = step + ctrl_steps
                        li[j, vs.LI_SAMPLE] = jj + 1
                    ref = refs[ref_id[b]]
                    dbj = db[j]
                    if sample:
                        for k in range(nd):
                            dbj[k] = dist[b, jj, k]
                    tj = truth[j]
                    xh = xhat[j]
                    if step == li[j, vs.LI_NEXT_MEAS]:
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
                        ideal_estimate(meas[j], fresh[j], lim[b, L_SMALL_ANGLE] > 0.5, xh)
                    else:
                        fresh[j, S_POS] = 0.0
                    nsteps_b = nsteps
                    if sample:
                        estimation_errors(out_metrics, b, ms[j], xh, tj, t, ee[j], ee_prev[j])
                        cj = cmd[j]
                        dj = diag[j]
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
                        )
                        clipped_due = dj[DG_THRUST_CLIPPED] > 0.5
                        if lf[j, LF_FAULTED] > 0.5 and lim[b, L_REALLOC] > 0.5:
                            lf[j, LF_MIX] = 1.0
                        mix = int(lf[j, LF_MIX])
                        fast = -1
                        if level == LEVEL_U and li[j, vs.LI_NULL0 + mix] == 1:
                            fast = vs.allocation_lane(
                                cj, pinv[b, mix], null[b, mix], theta[b, mix], sig_lo[b, mix],
                                sig_hi[b, mix], omega_cmd[j], u_applied[j],
                            )  # fmt: skip
                        if fast >= 0:
                            saturated = fast == 0
                        else:
                            saturated = allocation_stage(
                                level,
                                cj,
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
                    if sample or da > 0:
                        actuators_stage(step, da, omega_cmd[j], pb, aring[j], omega_in[j])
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
                    # the block's command and disturbance rows for this step
                    for i in range(nr):
                        s[(s_c + i) * vb + j] = omega_in[j, i]
                    for k in range(nd):
                        s[(s_d + k) * vb + j] = dbj[k]
                # ---- plant: one RK4 step of every lane ---------------------------------------
                rk4_block(s, dt)
                t1 = (step + 1) * dt
                alive = 0
                for j in range(nj):
                    if lf[j, LF_ACTIVE] < 0.5:
                        continue
                    b = j0 + j
                    rot_b = rot_fault[b] if lf[j, LF_FAULTED] > 0.5 else rot[b]
                    tj = truth[j]
                    finite = truth_lane(
                        s, j, li[j, vs.LI_NROT], li[j, vs.LI_MOTOR] == 1, rot_b, omega_in[j], tj,
                        rotor[j],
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


_CACHE: dict[tuple[int, int], Any] = {}


def _kernel(nr: int, vb: int) -> Any:
    if (nr, vb) not in _CACHE:
        _CACHE[nr, vb] = _make(nr, vb)
    return _CACHE[nr, vb]


def vector_loop(*args: Any, threads: int | None = None, block: int | None = None) -> None:
    """:func:`mfcbench.sim.loop.run_batch`'s arguments (the plug-in arguments are ignored) for
    runs that :func:`vector_support` accepts, every run with the same step count and dt; fills
    out_metrics and out_hist as run_batch does. Blocks are shared among ``threads`` threads
    (default numba.get_num_threads()); ``block``: runs per block (default 16, 1 for a single
    run)."""
    (p, rot, rot_fault, x0, gains, opts, alg_w, pinv, null, null3, theta, sig_lo, sig_hi, refs,
     ref_id, dist, noise_std, noise_bias, _sp, _ep, seeds, lim, mplan, out_metrics,
     out_hist) = args[:25]  # fmt: skip
    nb = x0.shape[0]
    if nb == 0:
        return
    if np.any(lim[:, L_NSTEPS] != lim[0, L_NSTEPS]) or np.any(lim[:, L_DT] != lim[0, L_DT]):
        raise ValueError("the vectorised loop needs one step count and dt for the batch")
    nmax = rot.shape[1]
    vb = block or (bk.BLOCK if nb > 1 else 1)
    run = _kernel(nmax, vb)
    nblocks = (nb + vb - 1) // vb
    nt = max(1, min(threads or numba.get_num_threads(), nblocks))
    cuts = [nblocks * t // nt for t in range(nt + 1)]
    nev = max((mplan.shape[1] - NMP_FIXED) // NSE, 1)
    depth = int(np.max(lim[:, L_ACTUATOR_STEPS])) + 1

    def work(t: int) -> None:
        scratch = np.zeros(bk._scratch_rows(nmax) * vb)
        lanes = vs.lane_arrays(vb, x0.shape[1], nmax, alg_w.shape[2], nev, depth, dist.shape[2])
        run(
            cuts[t], cuts[t + 1], p, rot, rot_fault, x0, gains, opts, alg_w, pinv, null, null3,
            theta, sig_lo, sig_hi, refs, ref_id, dist, noise_std, noise_bias, seeds, lim, mplan,
            out_metrics, out_hist, scratch, *lanes,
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
    if spec.estimation.kind != "ideal":
        return f"the vectorised loop takes estimation: ideal (got {spec.estimation.kind!r})"
    if spec.controller.differentiator == "exact":
        return "the exact (oracle) differentiator runs in the staged loop"
    if spec.compute_delay_s != 0.0:
        return "a controller compute delay runs in the staged loop"
    if spec.plant.airframe.n_rotors > bk.MAX_ROTORS:
        return f"at most {bk.MAX_ROTORS} rotors"
    return None


def simulate_runs_vector(
    specs: Sequence[sb.RunSpec], *, fallback: bool = True, threads: int | None = None
) -> list[sb.RunResult]:
    """:func:`mfcbench.sim.batch.simulate_runs` through the vectorised loop: the same results,
    bit for bit (``threads`` as there: chunks of runs on threads of this process). Runs it does
    not take (:func:`vector_support`) go to the staged loop when ``fallback``, else raise
    ValueError naming the first such run and the reason."""
    reasons = [vector_support(s) for s in specs]
    bad = [i for i, r in enumerate(reasons) if r is not None]
    if bad and not fallback:
        i = bad[0]
        raise ValueError(f"run {i} ({specs[i].controller.name!r}): {reasons[i]}")
    out: list[sb.RunResult | None] = [None] * len(specs)
    ok = [i for i, r in enumerate(reasons) if r is None]

    def loop(*args: Any) -> None:
        # simulate_runs shares chunks of runs among its threads: one thread per chunk here
        vector_loop(*args, threads=1)

    for idx, runner in ((ok, loop), (bad, None)):
        if idx:
            res = sb.simulate_runs([specs[i] for i in idx], threads=threads, loop=runner)
            for i, r in zip(idx, res, strict=True):
                out[i] = r
    return [r for r in out if r is not None]
