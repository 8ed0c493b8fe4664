"""A batch of :class:`RunSpec` packed into the plain arrays the closed-loop kernels take (their
argument order is :func:`mfcbench.sim.loop.run_batch`'s): rotor tables padded to the largest
airframe, mixers, controller gains, the sampled references, the table of the runs'
disturbance rows (read in place, :mod:`mfcbench.sim.disturbance_rows`), sensing and
estimator parameters, the metric plan, and the output arrays the kernel fills. Mixers,
packed plants, controllers and sampled references are computed once per distinct object of
the batch (runs share them), the packed plants and references also across batches."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..airframe.allocation import Mixer
from ..airframe.geometry import Airframe
from ..control import layout as CL
from ..control.config import pack_controller
from ..control.plugin import NNOM
from ..control.plugin_config import PackedPlugin, PluginControllerConfig
from ..control.plugin_stage import null_step
from ..dynamics import indices as ix
from ..dynamics.plant import Plant, initial_state, pack_plant
from ..estimation import layout as EL
from ..estimation.config import buffer_depth, pack_estimator
from ..metrics import (
    MP_BAND,
    MP_EV,
    MP_K_SS,
    MP_NEV,
    NM,
    NMP_FIXED,
    NSE,
    default_steady_state_from,
    step_events,
)
from ..references.base import REF_POS, REF_YAW
from ..sensors import layout as SL
from ..sensors.config import pack_sensors, period_steps, ring_depth
from . import contracts as C
from .disturbance_rows import disturbance_rows
from .per_object_cache import PerObjectCache
from .run_spec import RunSpec

# run_batch's arguments that are not per run (first axis not the batch): the sampled references
# (indexed by ref_id) and the plug-in's compiled step
SHARED_ARGS = (13, 25)


def nominal_motor_tau(plant: Plant, nominal: Airframe) -> float:
    """The motor time constant [s] the controllers believe: the nominal airframe's when the
    plant simulates motors (full model, rotor-speed inputs, motor dynamics on), else 0 (the
    simplified model of eq. 19 is fed u directly). The same rule as the margin check's plant
    (scenario.models.scenario: the loop margins of a case)."""
    motor = plant.model == "full" and plant.inputs == "rotor_speeds"
    return nominal.motor_time_constant_s if motor and plant.effects.motor_dynamics else 0.0


def _pack_sensing(
    s: RunSpec, sp: NDArray[np.float64], ep: NDArray[np.float64], lim: NDArray[np.float64]
) -> None:
    """Realistic-sensor and estimator parameters of one run and the loop's sensing entries.

    ``estimation: ideal``: the ideal measurement (noise_std, noise_bias) at every controller
    sample, as the loop always did, and no realistic sensor is simulated. A filter: the
    realistic sensors; the plant stage computes the specific force at the IMU samples."""
    simplified = s.plant.model == "simplified"
    cfg = s.estimation
    suite = None if cfg.kind == "ideal" else s.sensors
    sp[:] = pack_sensors(suite, s.dt_s)
    ep[:] = pack_estimator(cfg, suite, s.dt_s, s.plant.gravity)
    lim[C.L_EST_KIND] = C.EST_NAMES.index(cfg.kind)
    lim[C.L_IDEAL_STEPS] = s.ctrl_steps
    lim[C.L_SMALL_ANGLE] = 1.0 if simplified else 0.0
    lim[C.L_RING_DEPTH] = ring_depth(suite, s.dt_s)
    lim[C.L_EB_DEPTH] = buffer_depth(cfg, suite, s.dt_s)
    if suite is not None and suite.imu is not None:
        lim[C.L_SPF_STEPS] = period_steps(suite.imu.rate_hz, s.dt_s, "imu")
        lim[C.L_NEED] = int(lim[C.L_NEED]) | C.NEED_SPF


#: The reference sampled at every simulation step, per (reference, step count, dt) (the
#: biggest item: 8 bytes x 24 columns per step), and each plant's packed arrays.
_REFERENCE_SAMPLES = PerObjectCache(4)
_PACKED_PLANTS = PerObjectCache(4096)


def _sampled_reference(spec: RunSpec) -> NDArray[np.float64]:
    """The run's reference sampled at every simulation step (read-only, shared)."""

    def make() -> NDArray[np.float64]:
        t = np.arange(spec.n_steps + 1) * spec.dt_s
        a = np.ascontiguousarray(spec.reference.sample(t).as_array())
        a.flags.writeable = False  # shared by the batches
        return a

    sampled: NDArray[np.float64] = _REFERENCE_SAMPLES.get(
        spec.reference, (spec.n_steps, spec.dt_s), make
    )
    return sampled


def _packed_plant(plant: Plant) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The plant's parameter vector and rotor table (:func:`pack_plant`), shared."""
    packed: tuple[NDArray[np.float64], NDArray[np.float64]] = _PACKED_PLANTS.get(
        plant, (), lambda: pack_plant(plant)
    )
    return packed


@dataclass
class PackedBatch:
    """The kernel's arguments for a batch (``args``, run_batch's order) and, among them, the
    arrays it fills: per run the metric vector, the history rows and the plug-in status."""

    args: tuple[Any, ...]
    metrics: NDArray[np.float64]
    history: NDArray[np.float64]
    status: NDArray[np.int64]


def pack_batch(specs: Sequence[RunSpec], plugs: Sequence[PackedPlugin | None]) -> PackedBatch:
    """The arrays of a batch of runs of one step count and dt (``plugs``: each run's packed
    plug-in controller, None for a built-in cascade)."""
    nmax = max(s.plant.airframe.n_rotors for s in specs)
    nx = ix.NX_BODY + nmax
    nb = len(specs)
    n_steps = specs[0].n_steps
    windows = max(max(s.controller.window for s in specs), 3)
    p = np.zeros((nb, ix.NP))
    rot = np.zeros((nb, nmax, ix.NRC))
    rot_fault = np.zeros((nb, nmax, ix.NRC))
    x0 = np.zeros((nb, nx))
    gains = np.zeros((nb, CL.N_CHANNELS, CL.NG))
    opts = np.zeros((nb, CL.NO))
    alg = np.zeros((nb, 2, windows))
    pinv = np.zeros((nb, 2, nmax, 4))
    theta = np.zeros((nb, 2, 4, nmax))
    null_dim = 0
    mixers = []
    # one Mixer (an SVD and a pseudo-inverse), plant vector and controller packing per distinct
    # object of the batch, not per run (runs share airframes, plants and controllers)
    mixer_cache: dict[tuple[int, tuple[float, ...] | None], Mixer] = {}

    def mixer(nominal: Airframe, eff: tuple[float, ...] | None) -> Mixer:
        key = (id(nominal), eff)
        if key not in mixer_cache:
            mixer_cache[key] = Mixer(nominal, None if eff is None else np.asarray(eff, float))
        return mixer_cache[key]

    for s in specs:
        nominal = s.nominal or s.plant.airframe
        healthy = mixer(nominal, None)
        faulty = healthy
        if s.fault_effectiveness is not None and s.reallocate:
            faulty = mixer(nominal, tuple(float(e) for e in s.fault_effectiveness))
        mixers.append((healthy, faulty))
        null_dim = max(null_dim, healthy.null3.shape[1], faulty.null3.shape[1])
    null = np.zeros((nb, 2, nmax, max(null_dim, 1)))
    null3 = np.zeros((nb, 2, nmax, max(null_dim, 1)))
    sig_lo = np.zeros((nb, 2, nmax))
    sig_hi = np.zeros((nb, 2, nmax))
    ref_cache: dict[int, int] = {}
    ref_arrays: list[NDArray[np.float64]] = []
    ref_id = np.zeros(nb, dtype=np.int64)
    ctrl_samples = max(math.ceil(n_steps / s.ctrl_steps) for s in specs)
    dist = disturbance_rows([s.dist for s in specs], ctrl_samples)
    noise_std = np.zeros((nb, 12))
    noise_bias = np.zeros((nb, 12))
    sp = np.zeros((nb, SL.NSP))
    ep = np.zeros((nb, EL.NEP))
    seeds = np.zeros(nb, dtype=np.int64)
    lim = np.zeros((nb, C.NL))
    x0_cache: dict[tuple[int, int], NDArray[np.float64]] = {}
    mixer_rows: dict[tuple[int, int], list[int]] = {}
    sensing_cache: dict[tuple[Any, ...], tuple[NDArray[np.float64], ...]] = {}
    ctrl_cache: dict[tuple[int, int, float, float, float], tuple[NDArray[np.float64], ...]] = {}
    for b, s in enumerate(specs):
        a = s.plant.airframe
        n = a.n_rotors
        p[b], rot[b, :n] = _packed_plant(s.plant)
        if s.fault_effectiveness is not None:
            eff = np.asarray(s.fault_effectiveness, float) * np.asarray(
                s.plant.effectiveness or np.ones(n)
            )
            _, rot_fault[b, :n] = pack_plant(
                Plant(
                    a, s.plant.model, s.plant.effects, s.plant.inputs, tuple(eff), s.plant.gravity
                )
            )
        else:
            rot_fault[b] = rot[b]
        key = id(s.reference)
        if key not in ref_cache:
            ref_cache[key] = len(ref_arrays)
            ref_arrays.append(_sampled_reference(s))
        ref_id[b] = ref_cache[key]
        if s.x0 is None:
            # the same plant and reference give the same start (runs share both)
            xkey = (id(s.plant), int(ref_id[b]))
            if xkey not in x0_cache:
                r0 = ref_arrays[ref_id[b]][0]
                x0_cache[xkey] = initial_state(
                    s.plant, position=r0[REF_POS : REF_POS + 3], euler=(0.0, 0.0, r0[REF_YAW])
                )
            x = x0_cache[xkey]
        else:
            x = np.asarray(s.x0, float)
        x0[b, : x.shape[0]] = x
        nominal = s.nominal or a
        healthy, faulty = mixers[b]
        cascade_cfg = s.controller
        if isinstance(cascade_cfg, PluginControllerConfig):
            cascade_cfg = cascade_cfg.inner_config()
        # keyed by the run's own (live) objects and what the packing reads of the plant (its
        # gravity and motor lag); a plug-in's inner configuration is made anew
        motor_tau = nominal_motor_tau(s.plant, nominal)
        ckey = (id(s.controller), id(nominal), s.plant.gravity, motor_tau, s.dt_s)
        if ckey not in ctrl_cache:
            max_thrust = float(np.sum(healthy.theta[0]) * nominal.omega_max_rad_s**2)
            ctrl_cache[ckey] = pack_controller(
                cascade_cfg,
                s.dt_s,
                nominal.mass_kg,
                nominal.inertia_kgm2,
                s.plant.gravity,
                max_thrust,
                windows,
                motor_tau_s=motor_tau,
            )
        gains[b], opts[b], alg[b] = ctrl_cache[ckey]
        mkey = (id(healthy), id(faulty))
        if mkey in mixer_rows:
            mixer_rows[mkey].append(b)  # the rows of the first such run, copied below
        else:
            mixer_rows[mkey] = [b]
            for k, mx in enumerate((healthy, faulty)):
                nn = mx.pinv.shape[0]
                pinv[b, k, :nn] = mx.pinv
                theta[b, k, :, :nn] = mx.theta
                null[b, k, :nn, : mx.null.shape[1]] = mx.null
                null3[b, k, :nn, : mx.null3.shape[1]] = mx.null3
                # each mixer's own bounds on Omega^2: after a re-allocation the failed rotor's
                # lower bound is 0 (with the healthy bounds, Omega_min > 0 made every allocation
                # infeasible and fall back to the degraded priorities)
                sig_lo[b, k, :nn] = mx.sigma_lo
                sig_hi[b, k, :nn] = mx.sigma_hi
        if s.noise_std is not None:
            noise_std[b] = s.noise_std
        if s.noise_bias is not None:
            noise_bias[b] = s.noise_bias
        # lim[b] is still zero here: _pack_sensing's row is the run's row so far; with
        # estimation: ideal it reads no sensor and no other estimator setting
        ideal = s.estimation.kind == "ideal"
        skey = (0 if ideal else id(s.estimation), 0 if ideal else id(s.sensors), s.dt_s,
                s.ctrl_steps, s.plant.model, s.plant.gravity)  # fmt: skip
        if skey not in sensing_cache:
            srows = (np.zeros(SL.NSP), np.zeros(EL.NEP), np.zeros(C.NL))
            _pack_sensing(s, *srows)
            sensing_cache[skey] = srows
        sp[b], ep[b], lim[b] = sensing_cache[skey]
        seeds[b] = s.seed % (2**32)
        lim[b, C.L_DT] = s.dt_s
        lim[b, C.L_NSTEPS] = n_steps
        lim[b, C.L_HIST_STRIDE] = s.history_stride
        lim[b, C.L_DIV_ANGLE] = s.divergence_angle_rad
        lim[b, C.L_DIV_POS] = s.divergence_position_m
        lim[b, C.L_T_FAULT] = s.fault_time_s if math.isfinite(s.fault_time_s) else 1e300
        lim[b, C.L_REALLOC] = 1.0 if s.reallocate else 0.0
        lim[b, C.L_CTRL_STEPS] = s.ctrl_steps
        lim[b, C.L_CTRL_FAMILY] = C.CTRL_CASCADE
        plug = plugs[b]
        if plug is not None:
            lim[b, C.L_CTRL_FAMILY] = C.CTRL_PLUGIN
            lim[b, C.L_PLUG_LEVEL] = plug.level
            lim[b, C.L_PLUG_NCMD] = plug.ncmd
        lim[b, C.L_COMPUTE_STEPS] = s.delay_steps("compute_delay_s")
        lim[b, C.L_ACTUATOR_STEPS] = s.delay_steps("actuator_delay_s")
        if s.controller.differentiator == "exact":
            if s.estimation.kind != "ideal":
                raise ValueError("the exact differentiator (an oracle) needs estimation: ideal")
            lim[b, C.L_NEED] = int(lim[b, C.L_NEED]) | C.NEED_ACC
    for same in mixer_rows.values():
        if len(same) > 1:
            for arr in (pinv, theta, null, null3, sig_lo, sig_hi):
                arr[same[1:]] = arr[same[0]]
    # step events and the default steady-state window: once per reference object
    ev_cache: dict[tuple[int, float], tuple[NDArray[np.float64], float]] = {}
    for s in specs:
        if (id(s.reference), s.duration_s) not in ev_cache:
            ev_cache[id(s.reference), s.duration_s] = (
                step_events(s.reference, s.duration_s),
                default_steady_state_from(s.reference, s.duration_s),
            )
    events = [ev_cache[id(s.reference), s.duration_s][0] for s in specs]
    mplan = np.zeros((nb, NMP_FIXED + max(e.shape[0] for e in events) * NSE))
    for b, s in enumerate(specs):
        t_ss = s.steady_state_from_s
        if t_ss is None:
            t_ss = ev_cache[id(s.reference), s.duration_s][1]
        mplan[b, MP_K_SS] = min(round(t_ss / s.dt_s), n_steps - 1)
        mplan[b, MP_BAND] = s.settling_band
        mplan[b, MP_NEV] = events[b].shape[0]
        mplan[b, MP_EV : MP_EV + events[b].size] = events[b].ravel()
    refs = np.stack(ref_arrays)
    stride = min(s.history_stride for s in specs)
    rows = n_steps // stride + 1
    out_metrics = np.zeros((nb, NM))
    out_hist = np.zeros((nb, rows, C.NH_FIXED + nmax))
    n_par = max([1] + [q.params.size for q in plugs if q is not None])
    n_state = max([1] + [q.state0.size for q in plugs if q is not None])
    plug_params = np.zeros((nb, n_par))
    plug_state0 = np.zeros((nb, n_state))
    plug_nominal = np.zeros((nb, NNOM))
    for b, q in enumerate(plugs):
        if q is not None:
            plug_params[b, : q.params.size] = q.params
            plug_state0[b, : q.state0.size] = q.state0
            plug_nominal[b] = q.nominal
    first = next((q for q in plugs if q is not None), None)
    step_fn = first.compiled.step if first is not None else null_step()
    out_status = np.zeros(nb, dtype=np.int64)
    args = (
        p,
        rot,
        rot_fault,
        x0,
        gains,
        opts,
        alg,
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
        step_fn,
        plug_params,
        plug_state0,
        plug_nominal,
        out_status,
    )
    return PackedBatch(args, out_metrics, out_hist, out_status)
