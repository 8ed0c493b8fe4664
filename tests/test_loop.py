"""The staged closed loop: baselines reproduced, latency, command levels, estimation errors."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

from mfcbench import Plant, initial_state, make_airframe
from mfcbench.control import config as control_config
from mfcbench.control.layout import O_LEVEL_OUT
from mfcbench.estimation.config import EstimatorConfig
from mfcbench.metrics import EST_CHANNELS, M_DIVERGED, M_EST, M_ISE, N_TRACK, tidy_rows
from mfcbench.references import ConstantYaw, Hover, Trajectory3D
from mfcbench.scenario import build_spec, load_scenario, plan_tasks
from mfcbench.sensors.config import HEADING_PRESETS, IMU_PRESETS, POSITION_PRESETS, SensorSuite
from mfcbench.sim import batch_arrays
from mfcbench.sim.batch import RunSpec, history_columns, simulate_runs
from mfcbench.sim.contracts import LEVEL_THRUST_ATTITUDE

from .control_helpers import controller

ROOT = Path(__file__).resolve().parents[1]
AF = make_airframe("X4")
SIMPLIFIED = Plant(AF, model="simplified")
COLS = history_columns(4)
KEYS = ["case", "controller", "sample", "channel", "metric"]


@pytest.mark.parametrize("study", ["paper-study"])
def test_the_loop_reproduces_the_committed_baseline(study: str) -> None:
    """Every case of the study (ideal and realistic sensing) gives the committed baseline
    metrics (reports/<study>/baseline, written by `make baseline`) to rtol 1e-6, atol 1e-12:
    the staged loop's numbers do not move unless a reviewed change regenerates the baseline."""
    folder = ROOT / "reports" / study / "baseline"
    gz = folder / "metrics.csv.gz"
    base = pd.read_csv(gz if gz.exists() else folder / "metrics.csv")
    tuned = ROOT / "scenarios" / f"{study}-tuned.yaml"  # what `make study` flies
    scenario = load_scenario(tuned if tuned.exists() else ROOT / "scenarios" / f"{study}.yaml")
    tasks = [t for t in plan_tasks(scenario) if t.case in set(base["case"])]
    results = simulate_runs([build_spec(scenario, t, history=False) for t in tasks])
    rows = [
        (t.case, t.controller, t.sample, ch, m, v)
        for t, r in zip(tasks, results, strict=True)
        for ch, m, v in tidy_rows(r.metrics)
    ]
    cur = pd.DataFrame(rows, columns=[*KEYS, "value"])
    merged = base.merge(cur, on=KEYS, how="left", suffixes=("_base", "_new"))
    assert len(merged) == len(base)
    b = merged["value_base"].to_numpy()
    c = merged["value_new"].to_numpy()
    same = np.isclose(c, b, rtol=1e-6, atol=1e-12) | (np.isnan(b) & np.isnan(c))
    assert same.all(), merged[~same].head().to_string()


def _hover_run(**kw: float) -> np.ndarray:
    """Simplified model (no motor lag) held at the origin, asked to hover 1 m higher: the first
    controller sample already commands a climb. History at every step."""
    ref = Trajectory3D(Hover((0.0, 0.0, 1.0)), ConstantYaw(0.0))
    spec = RunSpec(
        SIMPLIFIED,
        controller("pid", dt_s=0.005),
        ref,
        duration_s=0.1,
        dt_s=1e-3,
        x0=initial_state(SIMPLIFIED),
        history_stride=1,
        **kw,
    )
    (res,) = simulate_runs([spec])
    return res.history


def _acting(h: np.ndarray, name: str) -> np.ndarray:
    """What acted over each simulation step k (history row k + 1 ends step k)."""
    return h[1:, COLS.index(name)]


def _changes(v: np.ndarray) -> np.ndarray:
    return 1 + np.flatnonzero(v[1:] != v[:-1])


@pytest.mark.parametrize("delay_steps", [3, 7])  # within and beyond one controller period
def test_compute_delay_shifts_the_commands_by_exactly_the_delay(delay_steps: int) -> None:
    """Commands every 5 steps; with a computation delay of d steps each acts d steps later, the
    first one being the same number (issued on the same estimate)."""
    ref = _acting(_hover_run(), "u_z")
    late = _acting(_hover_run(compute_delay_s=delay_steps * 1e-3), "u_z")
    assert _changes(ref)[:2].tolist() == [5, 10]
    assert ref[0] != late[0]  # the held thrust until the first command arrives
    assert _changes(late)[:2].tolist() == [delay_steps, delay_steps + 5]
    assert late[delay_steps] == ref[0]


def test_actuator_delay_shifts_the_rotor_speeds_by_exactly_the_delay() -> None:
    d = 4
    run_ref = _hover_run()
    run_late = _hover_run(actuator_delay_s=d * 1e-3)
    ref = _acting(run_ref, "omega_1")
    late = _acting(run_late, "omega_1")
    assert late[0] == pytest.approx(AF.hover_speed_rad_s())  # held speed until then
    assert _changes(late)[0] == d
    assert late[d] == ref[0]  # the same first command, d steps later
    # the allocation's output (u) is not delayed by the actuators
    assert _acting(run_late, "u_z")[0] == _acting(run_ref, "u_z")[0]


def test_delays_must_be_multiples_of_the_step() -> None:
    with pytest.raises(ValueError, match=r"compute_delay_s must be a non-negative multiple"):
        _hover_run(compute_delay_s=0.0015)
    with pytest.raises(ValueError, match=r"actuator_delay_s must be a non-negative multiple"):
        _hover_run(actuator_delay_s=-0.001)


def test_thrust_attitude_level_through_the_shipped_inner_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The cascade's outer loop emitting (thrust, phi_r, theta_r, psi_r) at
    LEVEL_THRUST_ATTITUDE, turned into u by the loop's level dispatch, flies exactly as the
    cascade at LEVEL_U (same inner loop, same order of operations)."""
    ref = Trajectory3D(Hover((1.0, -0.5, 1.5)), ConstantYaw(0.3))
    specs = [
        RunSpec(SIMPLIFIED, controller(k), ref, duration_s=3.0, dt_s=1e-3)
        for k in ("pid", "smc_mfc")
    ]
    direct = simulate_runs(specs)
    pack = control_config.pack_controller

    def pack_level2(*a, **kw):  # type: ignore[no-untyped-def]
        gains, opts, w = pack(*a, **kw)
        opts[O_LEVEL_OUT] = LEVEL_THRUST_ATTITUDE
        return gains, opts, w

    monkeypatch.setattr(batch_arrays, "pack_controller", pack_level2)
    level2 = simulate_runs(specs)
    for a, b in zip(direct, level2, strict=True):
        assert a.metrics[M_DIVERGED] == 0
        np.testing.assert_array_equal(a.metrics, b.metrics)
        np.testing.assert_array_equal(a.history, b.history)


def test_estimation_errors_measure_the_noise_of_the_estimate() -> None:
    """Ideal estimation with white noise of std s on each axis: the position error norm has an
    RMS of sqrt(3) s, the attitude error angle (small angles) sqrt(3) s_angle; a noise-free
    velocity has no error at all. Without noise the estimate is the true state (attitude error
    at round-off level)."""
    ref = Trajectory3D(Hover((0.0, 0.0, 1.0)), ConstantYaw(0.0))
    std = np.zeros(12)
    std[0:3] = 0.01
    std[6:9] = 0.002

    def spec(noise: np.ndarray | None) -> RunSpec:
        return RunSpec(SIMPLIFIED, controller("pid"), ref, 10.0, noise_std=noise, seed=3)

    noisy, clean = simulate_runs([spec(std), spec(None)])
    rows = {(c, k): v for c, k, v in tidy_rows(noisy.metrics)}
    assert rows[("est_pos", "rmse")] == pytest.approx(np.sqrt(3) * 0.01, rel=0.05)
    assert rows[("est_att", "rmse")] == pytest.approx(np.sqrt(3) * 0.002, rel=0.05)
    assert rows[("est_vel", "maxabs")] == 0.0
    est = clean.metrics[M_EST : M_EST + len(EST_CHANNELS) * N_TRACK]
    assert np.all(np.abs(est) < 1e-15)
    h = noisy.history
    ex = h[1:, COLS.index("est_err_x")]
    assert np.std(ex) == pytest.approx(0.01, rel=0.1)
    assert noisy.metrics[M_EST + M_ISE] > 0


def test_scenario_latency_reaches_the_run_and_delays_it() -> None:
    """``latency`` at the top level applies to every case; a case replaces the keys it gives."""
    text = """
name: latency
simulation: {dt_s: 0.001, duration_s: 0.05, history_stride: 1}
plant: {model: simplified}
reference: {position: {kind: step, start_m: [0, 0, 1], end_m: [0, 0, 1.1], t0_s: 0.0,
                       duration_s: 0.01}}
controllers:
  - {name: PID, kind: pid, dt_s: 0.005,
     gains: {position: {bandwidth_rad_s: 2}, attitude: {bandwidth_rad_s: 12},
             yaw: {bandwidth_rad_s: 6}}}
latency: {compute_s: 0.002, actuator_s: 0.001}
cases:
  - name: shared
  - name: slow ESC
    latency: {actuator_s: 0.004}
  - name: none
    latency: {compute_s: 0, actuator_s: 0}
"""
    from mfcbench.scenario import loads_scenario

    s = loads_scenario(text)
    specs = [build_spec(s, t) for t in plan_tasks(s)]
    assert [(sp.compute_delay_s, sp.actuator_delay_s) for sp in specs] == [
        (0.002, 0.001),
        (0.002, 0.004),
        (0.0, 0.0),
    ]
    runs = simulate_runs(specs)
    assert all(r.metrics[M_DIVERGED] == 0 for r in runs)
    shared, slow, none = (_acting(r.history, "omega_1") for r in runs)
    # the first rotor command reaches the motors 2 + 1 and 2 + 4 steps after its sample; until
    # then they keep the speed the vehicle was held at
    hold = AF.hover_speed_rad_s()
    assert np.all(shared[:3] == pytest.approx(hold)) and shared[3] == none[0]
    assert np.all(slow[:6] == pytest.approx(hold)) and slow[6] == none[0]
    assert _changes(none)[0] == 5 and _changes(shared)[1] == 8


def test_motion_capture_ekf_flies_and_its_estimation_error_is_measured() -> None:
    """IMU + motion capture (0.5 mm, 200 Hz, 5 ms) + yaw through the EKF: the estimate is within
    a few millimetres of the truth, the controller tracks on it; realistic sensors given with
    ``estimation: ideal`` are not simulated (bit-identical to none)."""
    suite = SensorSuite(
        imu=IMU_PRESETS["adis16448"],
        position=POSITION_PRESETS["vicon"],
        heading=HEADING_PRESETS["mocap-yaw"],
    )
    full = Plant(AF)
    ref = Trajectory3D(Hover((0.5, -0.5, 1.5)), ConstantYaw(0.2))

    def spec(**kw: Any) -> RunSpec:
        return RunSpec(full, controller("pid"), ref, duration_s=6.0, seed=4, **kw)

    ekf, ideal, ideal_with_sensors = simulate_runs(
        [spec(sensors=suite, estimation=EstimatorConfig(kind="ekf")), spec(), spec(sensors=suite)]
    )
    rows = {(c, k): v for c, k, v in tidy_rows(ekf.metrics)}
    assert rows[("run", "diverged")] == 0
    assert 0 < rows[("est_pos", "rmse")] < 0.003
    assert rows[("est_att", "rmse")] < 0.02
    assert rows[("pos3d", "final")] < 0.02
    np.testing.assert_array_equal(ideal.metrics, ideal_with_sensors.metrics)


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_specific_force_for_the_imu_equals_the_truth_accessor(model: str) -> None:
    """The plant stage's specific force R^T (a + g e3) (rotation from the state itself) equals
    the one of dynamics.truth.truth_into (rotation from the Euler angles) to round-off."""
    from mfcbench.dynamics.plant import pack_plant
    from mfcbench.dynamics.plant_stage import plant_accelerations
    from mfcbench.dynamics.truth import truth_into
    from mfcbench.sim.contracts import NEED_SPF, NT, T_SPF

    plant = Plant(AF, model=model)  # type: ignore[arg-type]
    p, rot = pack_plant(plant)
    x = initial_state(
        plant, euler=(0.2, -0.1, 0.7), velocity=(1.0, 0.5, -0.2), rates=(0.3, -0.2, 0.1)
    )
    omega = np.full(4, 1.1 * AF.hover_speed_rad_s())
    dist = np.zeros(9)
    dist[0] = 2.0
    a, b, dx, scratch = np.zeros(NT), np.zeros(NT), np.zeros(x.size), np.zeros(4)
    truth_into(x, p, rot, omega, dist, scratch, dx, a, True)
    plant_accelerations(x, p, rot, omega, dist, NEED_SPF, scratch, dx, b)
    assert abs(a[T_SPF + 2]) > 9.0
    np.testing.assert_allclose(b[T_SPF : T_SPF + 3], a[T_SPF : T_SPF + 3], rtol=0, atol=1e-12)
