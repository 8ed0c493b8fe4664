"""Metric quadratures against closed forms (docs/metrics.md)."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from mfcbench.angles import attitude_error_angle
from mfcbench.metrics import (
    ERROR_CHANNELS,
    EST_CHANNELS,
    M_DIVERGED,
    M_DIVERGED_AT,
    M_DURATION,
    M_FINAL,
    M_IAE,
    M_ISE,
    M_ITAE,
    M_MAXABS,
    N_TRACK,
    NM,
    WINDOWED,
    tidy_rows,
)
from mfcbench.sim.metrics_stage import accumulate_tracking


def _accumulate(e0: float, a: float, horizon: float, h: float) -> np.ndarray:
    metrics = np.zeros((1, NM))
    t = np.arange(round(horizon / h) + 1) * h
    e = e0 * np.exp(-a * t)
    prev = np.full(len(ERROR_CHANNELS), e[0])
    cur = np.empty(len(ERROR_CHANNELS))
    for k in range(1, t.size):
        cur[:] = e[k]
        accumulate_tracking(metrics, 0, prev, cur, t[k - 1], t[k])
    metrics[0, M_DURATION] = horizon
    return metrics[0]


@pytest.mark.parametrize(("e0", "a"), [(1.0, 2.0), (-0.3, 0.5)])
def test_tracking_metrics_match_closed_forms(e0: float, a: float) -> None:
    horizon = 6.0
    m = _accumulate(e0, a, horizon, 1e-3)
    decay = np.exp(-a * horizon)
    ise = e0**2 / (2 * a) * (1 - decay**2)
    iae = abs(e0) / a * (1 - decay)
    itae = abs(e0) * (1 - decay * (1 + a * horizon)) / a**2
    assert m[M_ISE] == pytest.approx(ise, rel=1e-5)
    assert m[M_IAE] == pytest.approx(iae, rel=1e-5)
    assert m[M_ITAE] == pytest.approx(itae, rel=1e-5)
    assert m[M_MAXABS] == pytest.approx(abs(e0))
    assert m[M_FINAL] == pytest.approx(abs(e0) * decay)
    rows = {(c, k): v for c, k, v in tidy_rows(m)}
    assert rows[("x", "rmse")] == pytest.approx(np.sqrt(ise / horizon), rel=1e-5)


def test_trapezoid_converges_at_second_order() -> None:
    exact = 1.0 / 4.0 * (1 - np.exp(-4.0 * 3.0))
    errs = [abs(_accumulate(1.0, 2.0, 3.0, h)[M_ISE] - exact) for h in (0.02, 0.01, 0.005)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1)


def test_diverged_run_reports_nan_but_keeps_flag_and_time() -> None:
    m = np.zeros(NM)
    m[M_DIVERGED] = 1.0
    m[M_DIVERGED_AT] = 2.5
    m[M_DURATION] = 2.5
    rows = {(c, k): v for c, k, v in tidy_rows(m)}
    assert np.isnan(rows[("pos3d", "ise")])
    assert rows[("run", "diverged")] == 1.0
    assert rows[("run", "diverged_at_s")] == 2.5
    assert np.isnan(rows[("est_pos", "rmse")])
    windowed = len(ERROR_CHANNELS) * (len(WINDOWED) + 1)  # *_ss and rmse_ss
    assert len(rows) == (len(ERROR_CHANNELS) + len(EST_CHANNELS)) * (N_TRACK + 1) + 8 + 5 + windowed


# ---- steady-state window and step response --------------------------------------------------


def test_window_metrics_match_closed_forms_from_t_ss() -> None:
    from mfcbench.metrics import M_SS, M_SS_DURATION, N_SS
    from mfcbench.sim.metrics_stage import accumulate_window

    e0, a, horizon, h, t_ss = 0.8, 1.5, 6.0, 1e-3, 2.0
    metrics = np.zeros((1, NM))
    t = np.arange(round(horizon / h) + 1) * h
    e = e0 * np.exp(-a * t)
    k_ss = round(t_ss / h)
    prev = np.full(len(ERROR_CHANNELS), e[0])
    cur = np.empty(len(ERROR_CHANNELS))
    for k in range(1, t.size):
        cur[:] = e[k]
        if k - 1 >= k_ss:
            accumulate_window(metrics, 0, prev, cur, t[k - 1], t[k])
        accumulate_tracking(metrics, 0, prev, cur, t[k - 1], t[k])
    metrics[0, M_DURATION] = horizon
    m = metrics[0]
    d0, d1 = np.exp(-a * t_ss), np.exp(-a * horizon)
    ise = e0**2 / (2 * a) * (d0**2 - d1**2)
    iae = e0 / a * (d0 - d1)
    itae = e0 * ((t_ss / a + 1 / a**2) * d0 - (horizon / a + 1 / a**2) * d1)
    for c in range(len(ERROR_CHANNELS)):
        base = M_SS + c * N_SS
        assert m[base] == pytest.approx(ise, rel=1e-5)
        assert m[base + 1] == pytest.approx(iae, rel=1e-5)
        assert m[base + 2] == pytest.approx(itae, rel=1e-5)
        assert m[base + 3] == pytest.approx(e0 * d0)
    assert m[M_SS_DURATION] == pytest.approx(horizon - t_ss)
    rows = {(c, k): v for c, k, v in tidy_rows(m)}
    assert rows[("pos3d", "rmse_ss")] == pytest.approx(np.sqrt(ise / (horizon - t_ss)), rel=1e-5)
    assert rows[("pos3d", "rmse_ss")] < rows[("pos3d", "rmse")]  # the transient is left out
    assert ("pos3d", "settling_time_s") not in rows  # no step in this run


def _second_order(zeta: float, wn: float, t: np.ndarray) -> np.ndarray:
    """Unit step response of wn^2 / (s^2 + 2 zeta wn s + wn^2) (underdamped)."""
    wd = wn * np.sqrt(1 - zeta**2)
    return 1 - np.exp(-zeta * wn * t) * (
        np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)
    )


def _step_metrics(zeta: float, wn: float, horizon: float, h: float, band: float) -> np.ndarray:
    from mfcbench.metrics import NSE, NSR
    from mfcbench.sim.metrics_stage import step_response_finish, step_response_update

    t0 = 1.0
    p0, p1 = np.array([0.0, 0.0, 1.0]), np.array([2.0, -1.0, 3.0])
    steps = np.array([[t0, horizon, *p0, *p1]]).reshape(1, NSE)
    sr = np.zeros((1, NSR))
    metrics = np.zeros((1, NM))
    for tk in np.arange(round(horizon / h) + 1) * h:
        s = _second_order(zeta, wn, np.array([max(tk - t0, 0.0)]))[0]
        p = p0 + (p1 - p0) * s
        step_response_update(sr, steps, 1, tk, p[0], p[1], p[2], band)
    step_response_finish(metrics, 0, sr, steps, 1)
    return metrics[0]


def test_step_response_overshoot_and_settling_of_second_order() -> None:
    from scipy.optimize import brentq

    from mfcbench.metrics import M_HAS_STEP, M_OVERSHOOT, M_SETTLING, SETTLING_BAND

    zeta, wn, h = 0.3, 4.0, 1e-3
    m = _step_metrics(zeta, wn, 12.0, h, SETTLING_BAND)
    # peak overshoot exp(-pi zeta / sqrt(1 - zeta^2)) (Ogata, Modern Control Engineering, 5.3)
    assert m[M_OVERSHOOT] == pytest.approx(np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), rel=1e-4)
    assert m[M_HAS_STEP] == 1.0
    # settling: the last crossing of |y - 1| = 2 %, found on the continuous response
    t = np.arange(0.0, 11.0, 1e-4)
    out = np.abs(_second_order(zeta, wn, t) - 1) > SETTLING_BAND
    last = t[np.nonzero(out)[0][-1]]
    exact = brentq(
        lambda s: abs(_second_order(zeta, wn, np.array([s]))[0] - 1) - 0.02,
        last - 1e-3,
        last + 1e-3,
    )
    assert abs(m[M_SETTLING] - exact) <= h
    # 4 / (zeta wn) is the usual envelope estimate of the 2 % settling time
    assert m[M_SETTLING] < 4 / (zeta * wn)


def test_step_not_settled_is_inf_and_rows_present() -> None:
    from mfcbench.metrics import M_DURATION, M_SETTLING

    m = _step_metrics(0.05, 1.0, 5.0, 1e-2, 0.02)  # lightly damped, short run: still ringing
    assert m[M_SETTLING] == np.inf
    m[M_DURATION] = 5.0
    rows = {(c, k): v for c, k, v in tidy_rows(m)}
    assert rows[("pos3d", "settling_time_s")] == np.inf
    assert rows[("pos3d", "overshoot")] > 0.5


def test_step_events_and_default_window() -> None:
    from mfcbench.metrics import default_steady_state_from, step_events
    from mfcbench.references import (
        Circle,
        Hover,
        SmoothStep,
        StepSequence,
        Trajectory3D,
        YawRate,
    )

    seq = Trajectory3D(StepSequence([[0, 0, 1], [1, 0, 1], [1, 1, 1], [1, 1, 2]], [1, 4, 12], 2))
    ev = step_events(seq, 10.0)
    assert ev.shape == (2, 8)  # the step at 12 s lies beyond the run
    assert ev[0, :2].tolist() == [1.0, 4.0] and ev[1, :2].tolist() == [4.0, 10.0]
    assert ev[1, 2:].tolist() == [1, 0, 1, 1, 1, 1]
    assert step_events(Trajectory3D(Hover([0, 0, 1])), 10.0).shape == (0, 8)
    assert default_steady_state_from(Trajectory3D(SmoothStep([0, 0, 1], [1, 0, 1], 1, 2)), 10) == 3
    circ = Trajectory3D(Circle([0, 0, 1], 1.0, 4.0, ramp_time=3.0, t0=0.5), YawRate(0.1, 5.0))
    assert default_steady_state_from(circ, 20.0) == 5.0  # yaw ramp ends after the speed ramp
    assert default_steady_state_from(circ, 8.0) == 4.0  # capped at half the run


def test_kernel_windowed_and_step_metrics_match_the_history() -> None:
    """The loop's steady-state and step-response metrics against the same quantities computed
    here from the full-rate time history of the true state."""
    from dataclasses import replace

    from mfcbench.scenario import build_spec, loads_scenario, plan_tasks
    from mfcbench.sim.batch import simulate_runs

    scn = loads_scenario(
        """
name: step metrics
simulation: {dt_s: 0.001, duration_s: 4.0}
reference:
  position: {kind: step, start_m: [0, 0, 1], end_m: [1, 0.5, 1.5], t0_s: 0.5, duration_s: 1.0}
controllers:
  - {name: PID, kind: pid, dt_s: 0.005, gains: {position: {bandwidth_rad_s: 2.5},
     attitude: {bandwidth_rad_s: 12}, yaw: {bandwidth_rad_s: 6}}}
metrics: {steady_state_from_s: 2.5}
""",
        "step.yaml",
    )
    spec = replace(build_spec(scn, plan_tasks(scn)[0]), history_stride=1)
    res = simulate_runs([spec])[0]
    rows = {(c, k): v for c, k, v in tidy_rows(res.metrics)}
    h = res.history
    t, p = h[:, 0], h[:, 1:4]
    p0, p1 = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.5, 1.5])
    amp = np.linalg.norm(p1 - p0)
    e = np.linalg.norm(h[:, 13:16] - p, axis=1)  # |p_ref - p|
    w = t >= 2.5 - 1e-9
    ise_ss = np.trapezoid(e[w] ** 2, t[w])
    assert rows[("pos3d", "ise_ss")] == pytest.approx(ise_ss, rel=1e-9)
    assert rows[("pos3d", "rmse_ss")] == pytest.approx(np.sqrt(ise_ss / 1.5), rel=1e-9)
    assert rows[("pos3d", "maxabs_ss")] == pytest.approx(e[w].max(), rel=1e-12)
    after = t >= 0.5 - 1e-9
    outside = after & (np.linalg.norm(p - p1, axis=1) > 0.02 * amp)
    assert rows[("pos3d", "settling_time_s")] == pytest.approx(t[outside][-1] - 0.5, abs=1e-9)
    over = ((p[after] - p1) @ (p1 - p0)).max() / amp**2
    assert over > 0.005 and t[outside][-1] - 0.5 > 1.0  # a real overshoot, after the ramp
    assert rows[("pos3d", "overshoot")] == pytest.approx(max(over, 0.0), rel=1e-9, abs=1e-15)


@numba.njit(cache=True)
def _attitude_errors(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    for k in range(a.shape[0]):
        out[k] = attitude_error_angle(a[k, 0], a[k, 1], a[k, 2], b[k, 0], b[k, 1], b[k, 2])


def test_attitude_error_angle_is_the_rotation_between_the_attitudes() -> None:
    """Equal angles (zeros of either sign on either side) are one attitude: exactly 0. A yaw
    step d after the eq. (1) rotation R = R_z(psi) R_y(theta) R_x(phi) is a rotation by |d|
    about the world z axis; a roll step d is one by |d| about the body x axis: the angle is |d|
    whatever the attitude (to rounding, relative 1e-9 down to d = 1e-6 rad)."""
    rng = np.random.default_rng(3)
    a = np.concatenate(
        [
            rng.uniform(-0.3, 0.3, (2000, 3)),
            rng.uniform(-1.4, 1.4, (2000, 3)),
            rng.choice([0.0, -0.0, 1e-300, np.pi, -np.pi / 2], (200, 3)),
        ]
    )
    b = a.copy()
    b[a == 0.0] = -a[a == 0.0]
    out = np.empty(a.shape[0])
    _attitude_errors(a, b, out)
    assert np.all(out == 0.0)
    a = a[:4000]
    d = rng.choice([-1.0, 1.0], a.shape[0]) * 10.0 ** rng.uniform(-6, 0, a.shape[0])
    for axis in (0, 2):  # roll (body x) and yaw (world z)
        b = a.copy()
        b[:, axis] += d
        out = np.empty(a.shape[0])
        _attitude_errors(a, b, out)
        np.testing.assert_allclose(out, np.abs(d), rtol=1e-9)
