"""From run descriptions (plain Python objects) to the closed-loop kernel's arrays and back.

A :class:`RunSpec` is one closed-loop simulation: plant, the nominal airframe the controller
believes, the controller, the reference, and the disturbance arrays. :func:`simulate_runs`
packs a list of them into batches (rotor tables padded to the largest airframe), calls a
closed loop (numba, nogil) on chunks of runs from a pool of threads, and returns one
:class:`RunResult` per spec. The loop is chosen per group of runs (:mod:`mfcbench.sim.layout`):
the vectorised loop :mod:`mfcbench.sim.vector_loop` for the runs it takes, else the staged loop
:func:`mfcbench.sim.loop.run_batch`; both give the same numbers bit for bit.

Threads: every run is simulated from its own seed with its own scratch, whatever else is in its
chunk, so the results are bit for bit the same for any thread count, chunking and batch
composition (tested).
"""

from __future__ import annotations

import math
import os
import sys
import threading
import warnings
import weakref
from collections import OrderedDict
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from numba import NumbaExperimentalFeatureWarning
from numpy.typing import NDArray

from ..airframe.allocation import Mixer
from ..airframe.geometry import Airframe
from ..control import layout as CL
from ..control.config import ControllerConfig, pack_controller
from ..control.plugin import NNOM
from ..control.plugin_config import PackedPlugin, PluginControllerConfig
from ..control.plugin_stage import STATUS_BAD_CMD, null_step
from ..control.registry import PluginError
from ..dynamics import indices as ix
from ..dynamics.plant import Plant, initial_state, pack_plant
from ..estimation import layout as EL
from ..estimation.config import EstimatorConfig, buffer_depth, pack_estimator
from ..metrics import (
    M_DIVERGED,
    M_DIVERGED_AT,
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
from ..references.base import REF_POS, REF_YAW, Reference
from ..sensors import layout as SL
from ..sensors.config import SensorSuite, pack_sensors, period_steps, ring_depth
from . import contracts as C
from .layout import LAYOUTS, Layout
from .loop import run_batch

__all__ = ["RunResult", "RunSpec", "default_threads", "history_columns", "simulate_runs"]


def nominal_motor_tau(plant: Plant, nominal: Airframe) -> float:
    """The motor time constant [s] the controllers believe: the nominal airframe's when the
    plant simulates motors (full model, rotor-speed inputs, motor dynamics on), else 0 (the
    simplified model of eq. 19 is fed u directly). The same rule as the margin check's plant
    (scenario.models.scenario: the loop margins of a case)."""
    motor = plant.model == "full" and plant.inputs == "rotor_speeds"
    return nominal.motor_time_constant_s if motor and plant.effects.motor_dynamics else 0.0


@dataclass
class RunSpec:
    """One closed-loop run.

    dist: (K, 9) wind [m/s, R_E], force [N, R_E], torque [N m, R_B] per controller sample, or
    None for none. noise_std / noise_bias: (12,) on the measured state (x y z, v, euler, rates).
    fault_time_s and fault_effectiveness: a rotor loss of effectiveness at that time;
    reallocate: the allocation switches to the weakened mixer at the fault (detection assumed).
    compute_delay_s: the controller's command is applied this long after its sample;
    actuator_delay_s: the rotor commands reach the motors this long after the allocation (both
    multiples of dt_s). sensors: the realistic sensors (IMU, position, heading, barometer), flown
    when ``estimation`` is a filter; estimation: the estimator every controller flies on (kind
    "ideal": the true state plus noise_std / noise_bias, at the controller rate, as always).
    steady_state_from_s: start of the steady-state window of the *_ss metrics (None: the
    reference's default, mfcbench.metrics.default_steady_state_from); settling_band: fraction
    of the step size for the settling time of step references (docs/metrics.md).
    """

    plant: Plant
    controller: ControllerConfig | PluginControllerConfig
    reference: Reference
    duration_s: float
    dt_s: float = 1e-3
    nominal: Airframe | None = None
    dist: NDArray[np.float64] | None = None
    noise_std: NDArray[np.float64] | None = None
    noise_bias: NDArray[np.float64] | None = None
    seed: int = 0
    fault_time_s: float = math.inf
    fault_effectiveness: tuple[float, ...] | None = None
    reallocate: bool = True
    history_stride: int = 10
    divergence_angle_rad: float = math.radians(85.0)
    divergence_position_m: float = 50.0
    x0: NDArray[np.float64] | None = None
    compute_delay_s: float = 0.0
    actuator_delay_s: float = 0.0
    sensors: SensorSuite | None = None
    estimation: EstimatorConfig = field(default_factory=EstimatorConfig)
    steady_state_from_s: float | None = None
    settling_band: float = 0.02
    label: dict[str, str] = field(default_factory=dict)

    @property
    def n_steps(self) -> int:
        return round(self.duration_s / self.dt_s)

    @property
    def ctrl_steps(self) -> int:
        return round(self.controller.dt_s / self.dt_s)

    def delay_steps(self, name: str) -> int:
        """A delay [s] (``compute_delay_s`` or ``actuator_delay_s``) in simulation steps; it must
        be a non-negative multiple of dt_s."""
        value = float(getattr(self, name))
        steps = round(value / self.dt_s)
        if (
            value < 0
            or not math.isfinite(value)
            or abs(steps * self.dt_s - value) > 1e-9 * max(1.0, value)
        ):
            raise ValueError(
                f"{name} must be a non-negative multiple of dt_s = {self.dt_s:g} s (got {value:g})"
            )
        return steps


@dataclass
class RunResult:
    spec: RunSpec
    metrics: NDArray[np.float64]  # (NM,) see mfcbench.metrics
    history: NDArray[np.float64]  # (rows, columns) see history_columns(n_rotors)
    failure: str | None = None  # why a controller plug-in stopped the run (it is diverged)


def history_columns(n_rotors: int) -> list[str]:
    """Names of the time-history columns written by the loop (contracts.H_*)."""
    return [*C.HISTORY_FIXED_COLUMNS, *(f"omega_{i + 1}" for i in range(n_rotors))]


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


class _PerObject:
    """Values derived from immutable objects (plants, references), kept across calls while
    the object lives: the batches of a study share them (a sample's plant flies under every
    controller, every run flies the same reference). Keyed by the object's identity and a
    weak reference to it (an identity reused by a new object is not a hit); at most ``size``
    values, the oldest dropped first. Only a cache: a value is what ``make`` computes."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.lock = threading.Lock()
        self.values: OrderedDict[tuple[Any, ...], tuple[weakref.ref[Any], Any]] = OrderedDict()

    def get(self, obj: Any, extra: tuple[Any, ...], make: Callable[[], Any]) -> Any:
        key = (id(obj), *extra)
        with self.lock:
            hit = self.values.get(key)
        if hit is not None and hit[0]() is obj:
            return hit[1]
        value = make()
        try:
            ref = weakref.ref(obj)
        except TypeError:  # an object without weak references: not kept
            return value
        with self.lock:
            self.values[key] = (ref, value)
            while len(self.values) > self.size:
                self.values.popitem(last=False)
        return value


#: The reference sampled at every simulation step, per (reference, step count, dt) (the
#: biggest item: 8 bytes x 24 columns per step), and each plant's packed arrays.
_REFERENCE_SAMPLES = _PerObject(4)
_PACKED_PLANTS = _PerObject(4096)


def _sampled_reference(spec: RunSpec) -> NDArray[np.float64]:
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
    packed: tuple[NDArray[np.float64], NDArray[np.float64]] = _PACKED_PLANTS.get(
        plant, (), lambda: pack_plant(plant)
    )
    return packed


def default_threads() -> int:
    """The thread count of ``simulate_runs(..., threads=None)``: every core numba may use,
    ``numba.config.NUMBA_NUM_THREADS`` (the environment variable NUMBA_NUM_THREADS, else the
    number of CPUs), at least 1."""
    n = int(getattr(numba.config, "NUMBA_NUM_THREADS", 0) or os.cpu_count() or 1)
    return max(n, 1)


def simulate_runs(
    specs: Sequence[RunSpec],
    *,
    threads: int | None = None,
    loop: Callable[..., None] | None = None,
    layout: Layout = "auto",
) -> list[RunResult]:
    """Simulate every run, one kernel call per chunk of runs; runs may differ in everything but
    the step count per history row (the history array is padded to the longest run).

    layout: which closed loop flies the runs (:mod:`mfcbench.sim.layout`), with the same
    results bit for bit whatever the choice: ``"auto"`` the vectorised loop
    (:mod:`mfcbench.sim.vector_loop`) for the runs it takes, in groups of one step count, dt
    and rotor count, when the group is large enough to pay off, the staged loop
    (:func:`mfcbench.sim.loop.run_batch`) for the others; ``"vector"`` the vectorised loop for
    every run it takes, whatever the group's size; ``"staged"`` the staged loop for all.

    loop: the kernel called with run_batch's arguments for each chunk instead (every run, as
    ``layout="staged"`` packs them; :func:`mfcbench.sim.vector_loop.vector_loop` takes the
    same).

    threads: how many threads simulate the batch in this process (the compiled loop releases
    the GIL); None: :func:`default_threads` (every core). 1 runs the whole batch in one call on
    the calling thread. The results do not depend on it (nor on the batch's size or order)."""
    if threads is None:
        threads = default_threads()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ValueError(f"threads must be a whole number >= 1 or None (got {threads!r})")
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {', '.join(LAYOUTS)} (got {layout!r})")
    if not specs:
        return []
    if loop is not None or layout == "staged":
        return _simulate(specs, threads, loop or run_batch, 1)
    from .layout import route_runs  # the vectorised loop imports this module

    out: list[RunResult | None] = [None] * len(specs)
    for idx, block in route_runs(specs, layout):
        group = [specs[i] for i in idx]
        loop_b = run_batch if block == 0 else _vector(block)
        done = _simulate(group, threads, loop_b, max(block, 1))
        for i, r in zip(idx, done, strict=True):
            out[i] = r
    return [r for r in out if r is not None]


def _vector(block: int) -> Callable[..., None]:
    from .vector_loop import vector_loop

    def loop(*args: Any) -> None:
        # _call_loop shares whole blocks of runs among its threads: one thread per chunk here
        vector_loop(*args, threads=1, block=block)

    return loop


def _simulate(
    specs: Sequence[RunSpec], threads: int, loop: Callable[..., None], block: int
) -> list[RunResult]:
    """:func:`simulate_runs` of ``specs`` through ``loop``, called on chunks of whole blocks
    of ``block`` runs (1: any chunk)."""
    if not specs:
        return []
    nmax = max(s.plant.airframe.n_rotors for s in specs)
    nx = ix.NX_BODY + nmax
    nb = len(specs)
    steps = [s.n_steps for s in specs]
    keys = [(s.n_steps, s.dt_s, _plugin_entry(s)) for s in specs]
    if len(set(keys)) != 1:
        # one kernel call per (duration, step, plug-in) group, results back in the order given
        out: list[RunResult | None] = [None] * len(specs)
        for group in dict.fromkeys(keys):
            idx = [i for i, k in enumerate(keys) if k == group]
            group_specs = [specs[i] for i in idx]
            done = _simulate(group_specs, threads, loop, block)
            for i, r in zip(idx, done, strict=True):
                out[i] = r
        return [r for r in out if r is not None]
    n_steps = steps[0]
    entry = keys[0][2]
    plugs: list[PackedPlugin | None] = [None] * nb
    if entry:
        # a plug-in group: load, compile and pack each run; a run that cannot be packed fails
        # alone (the reason names the plug-in), the others fly
        failures: dict[int, str] = {}
        for b, s in enumerate(specs):
            try:
                plugs[b] = _pack_plugin(s)
            except PluginError as exc:
                failures[b] = str(exc)
        if failures:
            ok = [b for b in range(nb) if b not in failures]
            flown_specs = [specs[b] for b in ok]
            done = _simulate(flown_specs, threads, loop, block)
            flown = dict(zip(ok, done, strict=True))
            return [flown[b] if b in flown else _failed(specs[b], failures[b]) for b in range(nb)]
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
    dist = np.zeros((nb, ctrl_samples, ix.ND))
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
        if s.dist is not None:
            d = np.asarray(s.dist, float)
            kk = min(d.shape[0], ctrl_samples)
            dist[b, :kk] = d[:kk]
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
    caught = _call_loop(
        threads,
        loop,
        (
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
        ),
        block,
    )
    reasons = _failure_reasons(specs, plugs, out_status, out_metrics, caught)
    # each result holds views of its own rows of the batch's arrays (disjoint runs, no copy:
    # copying every history cost about 15 ns per vehicle-step of a 1 kHz batch)
    results = []
    for b, s in enumerate(specs):
        n = s.plant.airframe.n_rotors
        h = out_hist[b, : n_steps // s.history_stride + 1, : C.NH_FIXED + n]
        results.append(RunResult(spec=s, metrics=out_metrics[b], history=h, failure=reasons[b]))
    return results


# run_batch's arguments that are not per run (first axis not the batch): the sampled references
# (indexed by ref_id) and the plug-in's compiled step
_SHARED_ARGS = (13, 25)


def _chunks(nb: int, threads: int, block: int = 1) -> list[tuple[int, int]]:
    """Contiguous chunks of runs [i0, i1): one for one thread, else about four per thread
    (threads take the next chunk when done, which balances runs that stop early), each a whole
    number of blocks of ``block`` runs but the last (the vectorised loop's blocks stay full)."""
    if threads <= 1 or nb <= block:
        return [(0, nb)]
    size = max(1, -(-nb // (4 * threads)))
    size = -(-size // block) * block
    return [(i, min(i + size, nb)) for i in range(0, nb, size)]


def _call_loop(
    threads: int, loop: Callable[..., None], args: tuple[Any, ...], block: int = 1
) -> list[str]:
    """The loop over the batch, in chunks of whole blocks of runs on ``threads`` threads (a
    run's numbers do not depend on its chunk: each run seeds its own generator state and
    resets its scratch). Returns the messages of the exceptions raised inside plug-in steps, in
    run order (numba reports them as unraisable, in the thread that ran the run)."""
    nb = int(args[0].shape[0])
    chunks = _chunks(nb, threads, block)
    caught: list[list[str]] = [[] for _ in range(len(chunks) + 1)]  # per chunk, then others
    local = threading.local()

    def one(c: int) -> None:
        i0, i1 = chunks[c]
        part = tuple(a if k in _SHARED_ARGS else a[i0:i1] for k, a in enumerate(args))
        local.chunk = c
        try:
            loop(*part)
        finally:
            local.chunk = None

    def hook(info: Any) -> None:
        exc = info.exc_value
        c = getattr(local, "chunk", None)
        caught[c if c is not None else len(chunks)].append(
            f"{type(exc).__name__}: {exc}" if exc is not None else "exception"
        )

    with _unraisable_hook(hook), warnings.catch_warnings():
        # first-class function arguments are an experimental numba feature: its warning is
        # not for our users
        warnings.simplefilter("ignore", NumbaExperimentalFeatureWarning)
        if len(chunks) == 1:
            one(0)
        else:
            pool = ThreadPoolExecutor(max_workers=min(threads, len(chunks)))
            try:
                for f in [pool.submit(one, c) for c in range(len(chunks))]:
                    f.result()
            except BaseException:
                # an error or Ctrl-C: the chunks not started are dropped (those running end
                # with their chunk: a compiled loop cannot be interrupted)
                pool.shutdown(wait=False, cancel_futures=True)
                raise
            pool.shutdown()
    return [m for part in caught for m in part]


@contextmanager
def _unraisable_hook(hook: Callable[[Any], None]) -> Iterator[None]:
    previous = sys.unraisablehook
    sys.unraisablehook = hook
    try:
        yield
    finally:
        sys.unraisablehook = previous


def _plugin_entry(spec: RunSpec) -> str:
    c = spec.controller
    return c.entry if isinstance(c, PluginControllerConfig) else ""


def _pack_plugin(spec: RunSpec) -> PackedPlugin:
    cfg = spec.controller
    assert isinstance(cfg, PluginControllerConfig)
    nominal = spec.nominal or spec.plant.airframe
    mixer = Mixer(nominal)
    max_thrust = float(np.sum(mixer.theta[0]) * nominal.omega_max_rad_s**2)
    return cfg.pack(spec.dt_s, nominal, mixer, spec.plant.gravity, max_thrust)


def _failed(spec: RunSpec, why: str) -> RunResult:
    """A run that could not start: diverged at t = 0, NaN history, with the reason."""
    m = np.zeros(NM)
    m[M_DIVERGED] = 1.0
    m[M_DIVERGED_AT] = 0.0
    rows = spec.n_steps // spec.history_stride + 1
    h = np.full((rows, C.NH_FIXED + spec.plant.airframe.n_rotors), np.nan)
    h[:, C.H_T] = np.arange(rows) * spec.history_stride * spec.dt_s
    return RunResult(spec=spec, metrics=m, history=h, failure=why)


def _failure_reasons(
    specs: Sequence[RunSpec],
    plugs: Sequence[PackedPlugin | None],
    status: NDArray[np.int64],
    metrics: NDArray[np.float64],
    caught: list[str],
) -> list[str | None]:
    """One line per run stopped by its plug-in. Exceptions raised inside a compiled step come
    back as messages in run order (numba reports them as unraisable; the step then left cmd
    NaN, STATUS_BAD_CMD), so the k-th message belongs to the k-th such run when the counts
    agree."""
    bad = [b for b in range(len(specs)) if status[b] == STATUS_BAD_CMD]
    out: list[str | None] = [None] * len(specs)
    for b, s in enumerate(specs):
        plug = plugs[b]
        if status[b] == 0 or plug is None:
            continue
        who = f"plug-in {plug.compiled.name!r} (controller {s.controller.name!r})"
        at = f"at t = {metrics[b, M_DIVERGED_AT]:g} s"
        if status[b] != STATUS_BAD_CMD:
            out[b] = f"{who} {at}: step returned status {int(status[b])}"
        elif len(caught) == len(bad):
            out[b] = f"{who} {at}: step raised {caught[bad.index(b)]}"
        elif caught:
            out[b] = (
                f"{who} {at}: step left NaN or an unwritten entry in cmd, or raised "
                f"({'; '.join(dict.fromkeys(caught))})"
            )
        else:
            out[b] = f"{who} {at}: step left NaN, infinity or an unwritten entry in cmd"
    return out
