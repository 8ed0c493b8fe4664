"""Loop margins (control.margins) against closed forms, the simulator, and the scenario check."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from mfcbench import Effects, Plant, make_airframe
from mfcbench.control.config import ChannelGains, ControllerConfig
from mfcbench.control.law_phasors import LawModel
from mfcbench.control.loop_checks import PHASE_MARGIN_MIN_DEG, _with_bandwidth, loop_margin
from mfcbench.control.margins import attitude_loop, margins_of
from mfcbench.references import ConstantYaw, SmoothStep, Trajectory3D
from mfcbench.scenario import ScenarioError, load_scenario
from mfcbench.sim.batch import RunSpec, history_columns, simulate_runs


def _pid(w: float) -> LawModel:
    g = ChannelGains.from_bandwidth(w)
    return LawModel("pid", g.kp, g.ki, g.kd)


def _continuous_pm(w: float, tau: float, delay: float) -> tuple[float, float]:
    """PM [deg] and crossover of L(s) = (K_D s^2 + K_P s + K_I) e^{-s delay} / (s^3 (1 + tau s))
    (the PID polynomial, triple pole at -w, behind a first-order motor and a pure delay)."""
    kp, ki, kd = 3 * w * w, w**3, 3 * w

    def loop(om: float) -> complex:
        s = 1j * om
        return (kd * s * s + kp * s + ki) * np.exp(-s * delay) / (s**3 * (1 + tau * s))

    wc = brentq(lambda om: abs(loop(om)) - 1.0, 0.1 * w, 100 * w)
    return 180.0 + math.degrees(np.angle(loop(wc))), wc


def test_pid_without_lag_has_the_closed_form_margin() -> None:
    """Triple pole at -w on a double integrator: crossover c w with c^6 - 9 c^4 - 3 c^2 - 1 = 0
    (c = 3.0585), phase margin 71.25 deg, minus the zero-order hold's w_c dt / 2."""
    c = math.sqrt(max(np.roots([1, -9, -3, -1]).real))
    w, dt = 5.0, 1e-4
    m = margins_of(*attitude_loop(_pid(w), dt, 0.0))
    pm0 = math.degrees(math.atan2(3 * c, 1 - 3 * c * c)) + 90.0 - 180.0
    assert m.crossover_rad_s == pytest.approx(c * w, rel=1e-3)
    assert m.phase_margin_deg == pytest.approx(pm0 - math.degrees(c * w * dt / 2), abs=0.05)
    assert pm0 == pytest.approx(71.25, abs=0.01)


@pytest.mark.parametrize(("w", "tau"), [(4.0, 0.072), (9.0, 0.015), (12.0, 0.02)])
def test_pid_with_motor_lag_matches_the_continuous_loop(w: float, tau: float) -> None:
    """At a short period the sampled loop tends to the continuous one with the hold's dt / 2
    delay (independent evaluation: brentq on |L(j w)| = 1)."""
    dt = 2e-4
    m = margins_of(*attitude_loop(_pid(w), dt, tau))
    pm, wc = _continuous_pm(w, tau, dt / 2)
    assert m.crossover_rad_s == pytest.approx(wc, rel=2e-3)
    assert m.phase_margin_deg == pytest.approx(pm, abs=0.1)


def test_input_delay_costs_w_c_times_the_delay() -> None:
    """A 3-step delay at the simulation rate (substeps) lowers the margin by w_c D."""
    law, dt = _pid(6.0), 0.005
    base = margins_of(*attitude_loop(law, dt, 0.015, substeps=5))
    late = margins_of(*attitude_loop(law, dt, 0.015, substeps=5, delay_steps=3))
    loss = math.degrees(base.crossover_rad_s * 3e-3)
    assert base.phase_margin_deg - late.phase_margin_deg == pytest.approx(loss, rel=0.1)


def _mfc(w_att: float, estimator_input: str = "commanded") -> ControllerConfig:
    gains = {ch: ChannelGains.from_bandwidth(2.0) for ch in ("x", "y", "z")}
    gains |= {ch: ChannelGains.from_bandwidth(w_att) for ch in ("phi", "theta")}
    gains["psi"] = ChannelGains.from_bandwidth(4.0)
    return ControllerConfig(
        "rmfc",
        "rmfc",
        gains,
        dt_s=0.005,
        filter_tau_s=0.005,
        estimator_input=estimator_input,  # type: ignore[arg-type]
    )


def test_margin_predicts_the_simulated_attitude_loop() -> None:
    """R-MFC on the OS4 (20 ms motor): where the linearised attitude loop has no margin the
    simulated vehicle keeps oscillating in attitude after a step; with margin it settles. The
    estimate of F on the commanded input loses its margin at 16 rad/s; on the input delivered
    through the nominal motor lag it keeps about 23 deg there and loses it only near 32 rad/s."""
    af = make_airframe("X4", "os4")
    tau = af.motor_time_constant_s
    cases = [  # (controller, stable?)
        (_mfc(16.0), False),
        (_mfc(4.0), True),
        (_mfc(16.0, "delivered"), True),
        (_mfc(40.0, "delivered"), False),
    ]
    for cfg, stable in cases:
        pm = loop_margin(cfg, "phi", tau, substeps=5).phase_margin_deg
        assert pm > 15 if stable else pm < 0, (cfg.estimator_input, cfg.gains["phi"], pm)
    ref = Trajectory3D(SmoothStep((0, 0, 1), (0.5, 0, 1.2), 1.0, 1.0), ConstantYaw(0.0))
    plant = Plant(af, effects=Effects())
    specs = [RunSpec(plant, c, ref, duration_s=6.0, dt_s=1e-3, history_stride=5) for c, _ in cases]
    cols = history_columns(4)
    for r, (cfg, stable) in zip(simulate_runs(specs), cases, strict=True):
        h = r.history
        late = h[:, 0] > 4.0
        swing = np.ptp(h[late, cols.index("theta")])  # NaN once diverged
        if stable:
            assert swing < 1e-3, (cfg.estimator_input, swing)
        else:
            assert not swing < 0.01, (cfg.estimator_input, swing)


def _write(tmp_path: Path, controller: str, params: str = "crazyflie") -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(
        textwrap.dedent(
            f"""\
            name: margins
            airframe: {{preset: X4, params: {params}}}
            simulation: {{dt_s: 0.001, duration_s: 2.0}}
            controllers:
              - {controller}
            """
        )
    )
    return path


def test_scenario_refuses_a_loop_without_margin_and_names_the_bound(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "{name: PID, kind: pid, gains: {position: {bandwidth_rad_s: 1}, "
        "attitude: {bandwidth_rad_s: 12}, yaw: {bandwidth_rad_s: 2}}}",
    )
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert "s.yaml:5:" in msg and "controllers[0].gains.attitude: attitude loop" in msg
    assert "with the 72 ms motor lag (needs >= 30 deg" in msg
    bound = float(msg.split("lower attitude.bandwidth_rad_s to <= ")[1].split()[0])
    # the bound is honest: it passes, and 10 % above it does not
    af = make_airframe("X4", "crazyflie")
    gains = {
        ch: ChannelGains.from_bandwidth(w)
        for ch, w in (("x", 1), ("y", 1), ("z", 1), ("phi", 12), ("theta", 12), ("psi", 2))
    }
    cfg = ControllerConfig("PID", "pid", gains, dt_s=0.005)
    tau = af.motor_time_constant_s
    ok = loop_margin(_with_bandwidth(cfg, "attitude", bound), "phi", tau, substeps=5)
    bad = loop_margin(_with_bandwidth(cfg, "attitude", 1.1 * bound), "phi", tau, substeps=5)
    assert ok.phase_margin_deg >= PHASE_MARGIN_MIN_DEG > bad.phase_margin_deg


def test_cli_validate_exits_2_with_the_loop_message(tmp_path: Path) -> None:
    """An estimator that no bandwidth can live with on the Crazyflie (72 ms motors) when it
    subtracts the commanded input: exit 2, one line. On the delivered input (the default) the
    same window keeps a bandwidth with the margins: exit 0."""
    import subprocess
    import sys

    est = "{kind: algebraic, window: 5, input: commanded}"
    path = _write(tmp_path, f"{{name: R, kind: rmfc, estimator: {est}}}")
    res = subprocess.run(
        [sys.executable, "-m", "mfcbench", "validate", str(path)],
        capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    line = (res.stdout + res.stderr).strip()
    assert "\n" not in line and "controllers[0]: attitude loop: no bandwidth" in line
    path.write_text(path.read_text().replace(", input: commanded", ""))
    res = subprocess.run(
        [sys.executable, "-m", "mfcbench", "validate", str(path)],
        capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr


def test_scenario_without_gains_derives_them(tmp_path: Path) -> None:
    scenario = load_scenario(_write(tmp_path, "{name: A, kind: adrc}"))
    cfg = scenario.controllers[0].config(make_airframe("X4", "crazyflie"))
    w_att = cfg.gains["phi"].kd / 3
    assert 0 < w_att < 1 / 0.072
    assert cfg.gains["phi"].observer_bandwidth == pytest.approx(6 * w_att)
