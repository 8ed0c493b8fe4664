"""Scenario files: validation, one-line error messages with positions, planning, RunSpecs.

Every malformed file in tests/scenario_cases/ starts with a line
``# expect: <line>:<col> <path>: <start of the reason>``; the test checks that loading it
raises ScenarioError with a single-line message that starts with ``<file>:<line>:<col> <path>: ``
and contains the reason.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from mfcbench.control.config import ChannelGains
from mfcbench.scenario import (
    RunTask,
    Scenario,
    ScenarioError,
    build_spec,
    load_scenario,
    loads_scenario,
    plan_tasks,
    scenario_hash,
    scenario_json_schema,
    scenario_summary,
    task_seed,
)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "scenarios" / "example.yaml"
CASES = sorted((Path(__file__).parent / "scenario_cases").glob("*.yaml"))

MINIMAL = """\
name: minimal
seed: 7
simulation: {dt_s: 0.001, duration_s: 1.0}
reference:
  position: {kind: helix, center_m: [0.0, 0.0, 2.0], radius_m: 1.0, period_s: 4.0,
             climb_rate_m_s: 0.2, ramp_time_s: 0.4}
controllers:
  - name: PID
    kind: pid
    dt_s: 0.005
    gains: &g
      position: {bandwidth_rad_s: 0.6}
      attitude: {bandwidth_rad_s: 3.0}
      yaw: {bandwidth_rad_s: 1.5}
      z: {kp: 12, ki: 8, kd: 6}
  - name: ADRC slow
    kind: adrc
    dt_s: 0.01
    gains: *g
    observer: {bandwidth_rad_s: {position: 10, attitude: 40, yaw: 20, z: 15}}
disturbances:
  wind:
    - {kind: constant, velocity_m_s: [1.0, 0.0, 0.0]}
    - {kind: gust, start_s: 0.2, length_s: 0.4, amplitude_m_s: [0.0, 2.0, 0.0]}
    - {kind: dryden, intensity: moderate, mean_wind_m_s: [1.0, 1.0, 0.0]}
  force: [{kind: step, time_s: 0.5, value: [0.0, 0.0, -1.0]}]
  torque: [{kind: sinusoid, amplitude: [0.01, 0.0, 0.0], frequency_hz: 2.0, phase_deg: 90}]
  noise: {position_std_m: 0.01, angle_std_rad: [0.001, 0.001, 0.002],
          position_bias_m: [0.0, 0.0, 0.05]}
  uncertainty: {mass_rel: 0.2, inertia_rel: 0.2, thrust_coeff_rel: 0.1, drag_coeff_rel: 0.1,
                arm_rel: 0.05}
cases:
  - name: shared
  - name: calm, fixed corner
    disturbances:
      wind: []
      force: []
      torque: []
      noise: null
      uncertainty: {mode: fixed, corner: -1.0, mass_rel: 0.3}
      fault: {time_s: 0.5, rotor: 2, effectiveness: 0.5}
    plant: {model: simplified}
monte_carlo: {samples: 3}
output: {history_samples: 1}
"""


@pytest.fixture(scope="module")
def example() -> Scenario:
    return load_scenario(EXAMPLE)


@pytest.fixture(scope="module")
def minimal() -> Scenario:
    return loads_scenario(MINIMAL, "minimal.yaml")


# --- the example file --------------------------------------------------------------------------


def test_example_validates_and_plans_every_run(example: Scenario) -> None:
    tasks = plan_tasks(example)
    kinds = ("pid", "ipid", "rmfc", "smc", "smc_mfc", "adrc")
    assert tuple(c.kind for c in example.controllers) == kinds
    assert len(example.cases) == 2 and example.monte_carlo.samples == 1
    assert len(tasks) == 2 * 6 * 1 == example.n_runs()
    assert len(plan_tasks(example, samples=4)) == 2 * 6 * 4
    assert len({t.run_id for t in tasks}) == len(tasks)
    assert all(re.fullmatch(r"[a-z0-9_-]+", t.run_id) for t in tasks)
    # PID's gains as written; every other controller's from the rule on the file's airframe:
    # a triple pole at -w (ADRC included) with w below 1 / tau_motor
    expected = ChannelGains.from_bandwidth(8.0)
    g = example.controllers[0].config().gains["phi"]
    assert (g.kp, g.ki, g.kd) == (expected.kp, expected.ki, expected.kd)
    nominal = example.airframe.build()
    for c in example.controllers[1:]:
        for ch, g in c.config(nominal).gains.items():
            w = g.kd / 3
            assert 0 < w < 1 / nominal.motor_time_constant_s, (c.name, ch)
            assert (g.kp, g.ki) == pytest.approx((3 * w * w, w**3), rel=1e-12)


def test_run_id_format() -> None:
    task = RunTask("Wind 3 m/s", 1, "SMC-MFC", 4, 3, 123)
    assert task.run_id == "c01-wind-3-m-s__k04-smc-mfc__s0003"


def test_example_specs_match_the_file(example: Scenario) -> None:
    tasks = plan_tasks(example)
    spec = build_spec(example, tasks[-1])  # wind, ADRC
    assert spec.label == {"case": "wind", "controller": "ADRC", "sample": "0"}
    assert spec.dt_s == 0.001 and spec.duration_s == 10.0 and spec.n_steps == 10_000
    assert spec.controller.kind == "adrc" and spec.controller.dt_s == 0.005
    assert spec.ctrl_steps == 5
    assert spec.controller.gains["theta"].observer_bandwidth == 20.0
    assert spec.dist is not None and spec.dist.shape == (2000, 9)
    # 2 m/s mean wind plus light turbulence (sigma_u about 1.5 m/s at 1 m, slowly correlated)
    assert abs(spec.dist[:, 0].mean() - 2.0) < 3.0 and spec.dist[:, 0].std() > 0.01
    assert np.all(spec.dist[:, 3:] == 0.0)
    calm = build_spec(example, tasks[0])
    assert calm.dist is None and calm.noise_std is None and calm.fault_effectiveness is None
    assert calm.plant.airframe == calm.nominal
    # sliding left out: K_s = 10 % of the horizontal / vertical authority (g tan 35 deg, 0.9 g),
    # 1.25 % of the roll authority, Phi = 3 K_s / w (docs/tuning.md)
    smc = build_spec(example, tasks[3]).controller
    w_x = smc.gains["x"].kd / 3
    assert smc.gains["x"].ks == pytest.approx(0.1 * 9.81 * math.tan(math.radians(35.0)))
    assert smc.gains["x"].phi == pytest.approx(3 * smc.gains["x"].ks / w_x)
    # filter_tau_s left out: 2 x the OS4's 20 ms motor lag; alpha as written on z, hover elsewhere
    ipid = build_spec(example, tasks[1]).controller
    assert ipid.differentiator == "finite_difference" and ipid.filter_tau_s == pytest.approx(0.04)
    assert ipid.gains["z"].alpha == 1.9 and ipid.gains["x"].alpha == 0.0


@pytest.mark.slow
def test_example_runs_do_not_diverge(example: Scenario) -> None:
    from mfcbench.metrics import M_DIVERGED
    from mfcbench.sim.batch import simulate_runs

    results = simulate_runs([build_spec(example, t) for t in plan_tasks(example)])
    diverged = [r.spec.label for r in results if r.metrics[M_DIVERGED] > 0.5]
    assert diverged == []


def test_summary_schema_and_hash(example: Scenario) -> None:
    text = scenario_summary(example)
    lines = text.splitlines()
    assert len(lines) < 40 and lines[0].startswith("scenario: OS4 quadrotor")
    for needle in ("X4 (os4), 4 rotors", "full model", "circle(", "SMC-MFC: smc_mfc, dt 0.005 s",
                   "wind: disturbances wind constant", "= 12"):  # fmt: skip
        assert needle in text
    schema = scenario_json_schema()
    assert schema["additionalProperties"] is False
    assert {"name", "simulation", "controllers"} <= set(schema["anyOf"][1]["required"])
    assert schema["anyOf"][0] == {"required": ["extends"]}  # a variation needs only its base
    raw = EXAMPLE.read_text(encoding="utf-8")
    assert scenario_hash(raw) == scenario_hash(raw) and len(scenario_hash(raw)) == 64
    assert scenario_hash(raw + " ") != scenario_hash(raw)


# --- seeds, determinism, uncertainty -----------------------------------------------------------


def test_seeds_common_across_controllers_distinct_across_samples_and_cases(
    minimal: Scenario,
) -> None:
    tasks = plan_tasks(minimal)
    assert len(tasks) == 2 * 2 * 3
    by_key: dict[tuple[int, int], set[int]] = {}
    for t in tasks:
        by_key.setdefault((t.case_index, t.sample), set()).add(t.seed)
    assert all(len(seeds) == 1 for seeds in by_key.values())  # same for every controller
    distinct = {next(iter(s)) for s in by_key.values()}
    assert len(distinct) == len(by_key)  # differ across cases and samples
    assert tasks[0].seed == task_seed(7, 0, 0)
    other = plan_tasks(minimal, seed=8)
    assert {t.seed for t in other}.isdisjoint({t.seed for t in tasks})
    # controllers of one (case, sample) face the same noise generator seed and plant
    a, b = (build_spec(minimal, t) for t in tasks if t.case_index == 0 and t.sample == 1)
    assert a.seed == b.seed and a.plant == b.plant


def test_build_spec_is_deterministic(minimal: Scenario) -> None:
    task = plan_tasks(minimal)[1]
    first, second = build_spec(minimal, task), build_spec(minimal, task)
    assert first.dist is not None and second.dist is not None
    np.testing.assert_array_equal(first.dist, second.dist)
    assert first.plant == second.plant and first.seed == second.seed
    other = build_spec(minimal, plan_tasks(minimal)[2])  # next sample
    assert other.dist is not None and not np.array_equal(first.dist, other.dist)


def test_build_spec_shares_what_tasks_share_and_builds_what_a_fresh_scenario_builds(
    minimal: Scenario,
) -> None:
    """build_spec keeps per scenario what does not change between tasks (per case: the
    nominal airframe, the noise, sensing; per case and sample: the plant; per case and
    controller: the configuration): each spec equals the one a scenario object of its own
    builds, and the tasks that face the same sample or fly the same controller share the
    objects (the batch then packs them once)."""
    tasks = plan_tasks(minimal)
    shared = [build_spec(minimal, t) for t in reversed(tasks)][::-1]  # any order
    for task, spec in zip(tasks, shared, strict=True):
        alone = build_spec(minimal.model_copy(deep=True), task)  # an empty memo
        assert spec.plant == alone.plant and spec.nominal == alone.nominal
        assert spec.controller == alone.controller and spec.seed == alone.seed
        assert (spec.sensors, spec.estimation) == (alone.sensors, alone.estimation)
        for a, b in ((spec.dist, alone.dist), (spec.noise_std, alone.noise_std),
                     (spec.noise_bias, alone.noise_bias)):  # fmt: skip
            assert (a is None) == (b is None)
            if a is not None:
                np.testing.assert_array_equal(a, b)
        assert spec.fault_effectiveness == alone.fault_effectiveness
    pairs = zip(tasks, shared, strict=True)
    by = {(t.case_index, t.controller_index, t.sample): s for t, s in pairs}
    assert by[0, 0, 1].plant is by[0, 1, 1].plant  # one sample, two controllers
    assert by[0, 0, 1].plant != by[0, 0, 2].plant
    assert by[0, 0, 1].controller is by[0, 0, 2].controller  # one controller, two samples
    assert by[0, 0, 1].nominal is by[0, 1, 2].nominal
    assert by[1, 0, 0].plant.model == "simplified" and by[0, 0, 0].plant.model == "full"
    noise = by[0, 0, 0].noise_std
    assert noise is not None and not noise.flags.writeable  # shared: read-only
    assert by[1, 0, 0].noise_std is None


def test_disturbance_array_layout(minimal: Scenario) -> None:
    tasks = plan_tasks(minimal)
    pid = build_spec(minimal, tasks[0])
    adrc = build_spec(minimal, tasks[3])  # same case and sample, dt 0.01 s
    assert pid.dist is not None and adrc.dist is not None
    assert pid.dist.shape == (math.ceil(1000 / 5), 9) and adrc.dist.shape == (100, 9)
    # common random numbers: the slower controller sees every other sample of the same wind
    np.testing.assert_array_equal(adrc.dist[:, :3], pid.dist[::2, :3])
    t = np.arange(200) * 0.005
    np.testing.assert_array_equal(pid.dist[:, 5], np.where(t >= 0.5, -1.0, 0.0))
    np.testing.assert_allclose(pid.dist[:, 6], 0.01 * np.cos(2 * np.pi * 2.0 * t), atol=1e-12)
    assert pid.noise_std is not None and pid.noise_bias is not None
    np.testing.assert_array_equal(pid.noise_std[:3], [0.01] * 3)
    np.testing.assert_array_equal(pid.noise_std[6:9], [0.001, 0.001, 0.002])
    assert pid.noise_bias[2] == 0.05
    assert pid.history_stride == 10
    assert build_spec(minimal, tasks[1]).history_stride == 1000  # sample 1: no history
    assert build_spec(minimal, tasks[1], history=True).history_stride == 10
    z = pid.controller.gains["z"]
    assert (z.kp, z.ki, z.kd) == (12.0, 8.0, 6.0)
    assert adrc.controller.gains["z"].observer_bandwidth == 15.0
    assert adrc.controller.gains["x"].observer_bandwidth == 10.0


def test_uncertainty_changes_the_plant_not_the_nominal(minimal: Scenario) -> None:
    tasks = [t for t in plan_tasks(minimal) if t.controller_index == 0]
    specs = [build_spec(minimal, t) for t in tasks]
    file_airframe = minimal.airframe.build()
    for spec in specs:
        assert spec.nominal == file_airframe
        assert spec.plant.airframe != file_airframe
    masses = [spec.plant.airframe.mass_kg for spec in specs]
    assert len(set(masses[:3])) == 3  # case 1, sampled: one draw per sample
    assert len(set(masses[3:])) == 1  # case 2, fixed corner: the same for every sample
    sampled = specs[0].plant.airframe
    assert 0.8 <= sampled.mass_kg / file_airframe.mass_kg <= 1.2
    ratio = sampled.rotors[0].arm_m / file_airframe.rotors[0].arm_m
    assert 0.95 <= ratio <= 1.05 and ratio != 1.0
    # case 2: fixed corner -1 with mass_rel 0.3, simplified plant, fault on rotor 2
    fixed = build_spec(minimal, tasks[3])
    assert fixed.plant.airframe.mass_kg == pytest.approx(0.7 * file_airframe.mass_kg)
    assert fixed.plant.airframe.inertia_kgm2 == file_airframe.inertia_kgm2
    assert fixed.plant.model == "simplified" and fixed.plant.effects.gyroscopic
    assert fixed.fault_time_s == 0.5 and fixed.fault_effectiveness == (1.0, 0.5, 1.0, 1.0)
    assert fixed.dist is None and fixed.noise_std is None


def test_nominal_overrides_and_case_airframe() -> None:
    text = MINIMAL.replace(
        "monte_carlo: {samples: 3}",
        "monte_carlo: {samples: 1}\nnominal: {overrides: {mass_kg: 0.6}}",
    ).replace("    plant: {model: simplified}", "    airframe: {preset: X6}")
    s = loads_scenario(text)
    shared, hexa = (build_spec(s, t) for t in plan_tasks(s) if t.controller_index == 0)
    assert shared.nominal is not None and shared.nominal.mass_kg == 0.6
    assert hexa.nominal is not None and hexa.nominal.n_rotors == 6
    assert hexa.nominal.mass_kg == 0.6 and hexa.plant.airframe.n_rotors == 6
    assert hexa.fault_effectiveness == (1.0, 0.5, 1.0, 1.0, 1.0, 1.0)


def test_margin_check_takes_each_cases_nominal_alpha_ratio() -> None:
    """iPID's alpha given in the file acts through alpha / beta of the case's nominal airframe:
    the same controller passes on the OS4 (alpha = 1 / I_x, ratio 1) and is refused on a case
    with 4.8 times its roll and pitch inertia, also after the first case was checked."""
    text = """\
name: alpha
seed: 1
simulation: {dt_s: 0.001, duration_s: 1.0}
reference:
  position: {kind: hover, point_m: [0.0, 0.0, 1.0]}
airframe: {preset: X4, params: os4}
controllers:
  - name: iPID
    kind: ipid
    dt_s: 0.005
    gains:
      position: {bandwidth_rad_s: 1.0}
      attitude: {bandwidth_rad_s: 5.0}
      yaw: {bandwidth_rad_s: 2.0}
    alpha: {theta: 160.56, phi: 160.56}
cases:
"""
    light = "  - {name: light}\n"
    heavy = (
        "  - {name: heavy, airframe: {preset: X4, params: os4,\n"
        "                             overrides: {inertia_kgm2: [0.03, 0.03, 0.01121]}}}\n"
    )
    loads_scenario(text + light, "light.yaml")
    for cases in (heavy, light + heavy):
        with pytest.raises(ScenarioError, match=r"attitude loop \(phi\): phase margin -6 deg"):
            loads_scenario(text + cases, "alpha.yaml")


def test_build_spec_refuses_a_foreign_task(minimal: Scenario) -> None:
    task = plan_tasks(minimal)[0]
    with pytest.raises(ValueError, match="is not case 0"):
        build_spec(minimal, RunTask("other", 0, task.controller, 0, 0, task.seed))


# --- malformed files ---------------------------------------------------------------------------


def _expectation(path: Path) -> tuple[int, int, str, str]:
    first = path.read_text(encoding="utf-8").splitlines()[0]
    m = re.fullmatch(r"# expect: (\d+):(\d+) (\S+): (.+)", first)
    assert m is not None, f"{path.name}: first line must be '# expect: L:C path: reason'"
    return int(m.group(1)), int(m.group(2)), m.group(3), m.group(4)


def test_there_are_enough_malformed_cases() -> None:
    assert len(CASES) >= 12


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_malformed_file_is_refused_with_position_and_path(path: Path) -> None:
    line, col, field, reason = _expectation(path)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}:{line}:{col} {field}: "), message
    assert reason in message, message
    assert (info.value.line, info.value.column) == (line, col)
    assert info.value.path == field


def test_missing_file() -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario("no/such/scenario.yaml")
    assert str(info.value) == "no/such/scenario.yaml: cannot read (No such file or directory)"


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("", "s.yaml:1:1 scenario: the file is empty"),
        ("- 1\n- 2\n", "s.yaml:1:1 scenario: must be a mapping (got a list)"),
        ("name: [\n", "s.yaml:2:1 yaml: "),
        ("name: 5\nseed: -1\n", "s.yaml:1:1 simulation: required field missing (and 3 more)"),
    ],
)
def test_loads_scenario_messages(text: str, expected: str) -> None:
    with pytest.raises(ScenarioError) as info:
        loads_scenario(text, "s.yaml")
    assert str(info.value).startswith(expected), str(info.value)


def test_strict_numbers_and_extension_keys() -> None:
    ok = loads_scenario(MINIMAL.replace("duration_s: 1.0", "duration_s: 1") + "x-note: {a: 1}\n")
    assert ok.simulation.duration_s == 1.0 and isinstance(ok.simulation.duration_s, float)
    with pytest.raises(ScenarioError, match=r"monte_carlo.samples: must be an integer \(got 2.0\)"):
        loads_scenario(MINIMAL.replace("samples: 3", "samples: 2.0"))
    with pytest.raises(ScenarioError, match=r"seed: must be an integer \(got true\)"):
        loads_scenario(MINIMAL.replace("seed: 7", "seed: yes"))


def test_exponent_without_dot_is_a_float() -> None:
    """YAML 1.1 would read 1e-3 as a string; the loader resolves it as YAML 1.2 does."""
    from pathlib import Path

    from mfcbench.scenario import loads_scenario

    text = Path(__file__).parent.parent.joinpath("scenarios", "example.yaml").read_text()
    scn = loads_scenario(text.replace("dt_s: 0.001", "dt_s: 1e-3"), "exp.yaml")
    assert scn.simulation.dt_s == 1e-3


def test_plant_effect_switches_and_aero_coefficients_reach_the_plant() -> None:
    """The aerodynamic switches and coefficients of docs/aerodynamics.md are scenario keys (and
    in the JSON Schema), e.g. to match RotorPy: gyroscopic off, RotorPy's k_flap negated."""
    text = MINIMAL.replace(
        "simulation: {dt_s: 0.001, duration_s: 1.0}\n",
        "simulation: {dt_s: 0.001, duration_s: 1.0}\n"
        "airframe: {preset: X4, params: crazyflie,\n"
        "           overrides: {aero: {flapping_coeff: -2.0e-9, translational_lift_coeff: 1.0e-4,\n"
        "                              axial_drag_coeff: 8.0e-7}}}\n"
        "plant: {effects: {gyroscopic: false, axial_drag: true, translational_lift: true,\n"
        "                  rotor_rolling_moment: true}}\n",
    )
    # the Crazyflie's 72 ms motors: its controller takes the derived gains (docs/tuning.md)
    text = re.sub(
        r"controllers:\n.*?\ndisturbances:",
        "controllers:\n  - {name: PID, kind: pid}\ndisturbances:",
        text,
        flags=re.S,
    )
    scenario = loads_scenario(text, "aero.yaml")
    spec = build_spec(scenario, plan_tasks(scenario)[0])
    fx = spec.plant.effects
    assert not fx.gyroscopic and fx.axial_drag and fx.translational_lift
    assert fx.rotor_rolling_moment
    aero = spec.plant.airframe.aero
    assert (aero.flapping_coeff, aero.translational_lift_coeff) == (-2.0e-9, 1.0e-4)
    assert aero.axial_drag_coeff == 8.0e-7
    props = scenario_json_schema()["$defs"]["EffectsSpec"]["properties"]
    assert {"axial_drag", "translational_lift", "rotor_rolling_moment"} <= set(props)
    assert not props["rotor_rolling_moment"]["default"]


def test_shared_wind_and_reference_are_the_numbers_of_a_fresh_build(tmp_path: Path) -> None:
    """build_spec keeps the wind of each (case, sample) for the other controllers and builds
    the reference once: every spec equals one built from a fresh scenario object, across two
    cases with different winds and controllers with different periods."""
    text = (ROOT / "tests" / "data" / "mc.yaml").read_text()
    text = text.replace("dt_s: 0.005, estimator", "dt_s: 0.01, estimator")
    text = text.replace(
        "  - name: turbulent\n",
        "  - name: turbulent\n  - name: steady\n    disturbances:\n"
        "      wind: [{kind: constant, velocity_m_s: [1, 0, 0]},\n"
        "             {kind: dryden, intensity: light}]\n",
    )
    path = tmp_path / "two.yaml"
    path.write_text(text)
    shared = load_scenario(path)
    tasks = plan_tasks(shared, samples=3)
    specs = [build_spec(shared, t) for t in tasks]
    assert len({id(s.reference) for s in specs}) == 1
    for t, s in zip(tasks, specs, strict=True):
        fresh = build_spec(load_scenario(path), t)
        assert s.dist is not None and fresh.dist is not None
        assert np.array_equal(s.dist, fresh.dist), t.run_id
    winds = {(t.case, t.sample): s.dist[0, :3].tobytes() for t, s in zip(tasks, specs, strict=True)}
    assert len(set(winds.values())) == len(winds)  # each (case, sample) its own realization
