"""Estimators against theory: the ideal estimator reproduces truth, the position Kalman filter's
steady-state covariance equals the discrete Riccati solution, biases are estimated, and a
delayed measurement is fused at its time of validity."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.linalg
from numpy.typing import NDArray

from mfcbench.estimation import layout as EL
from mfcbench.estimation.config import EstimatorConfig, pack_estimator
from mfcbench.estimation.replay import Replay, replay, truth_from_motion
from mfcbench.sensors.config import (
    HEADING_PRESETS,
    IMU_PRESETS,
    HeadingSpec,
    ImuSpec,
    PositionSpec,
    SensorSuite,
)

from .pure_python import pure_python

DT = 1e-3
G = 9.80665


def circle_truth(n: int, radius: float = 2.0, w: float = 0.5, yaw_rate: float = 0.3):
    """A helix-like motion with tilt oscillations: every state moves, all exact derivatives."""
    t = np.arange(n) * DT
    c, s = np.cos(w * t), np.sin(w * t)
    pos = np.column_stack([radius * c, radius * s, 1.0 + 0.1 * t])
    vel = np.column_stack([-radius * w * s, radius * w * c, 0.1 + 0 * t])
    acc = np.column_stack([-radius * w * w * c, -radius * w * w * s, 0 * t])
    eul = np.column_stack(
        [0.05 * np.sin(t), 0.03 * np.cos(0.7 * t), np.angle(np.exp(1j * yaw_rate * t))]
    )
    de = np.column_stack([0.05 * np.cos(t), -0.021 * np.sin(0.7 * t), yaw_rate + 0 * t])
    return truth_from_motion(t, pos, eul, velocity=vel, acceleration=acc, euler_rates=de)


def errors(r: Replay, truth: NDArray[np.float64]) -> NDArray[np.float64]:
    e = r.xhat - truth[:, : EL.NXH]
    e[:, 8] = np.angle(np.exp(1j * e[:, 8]))
    return e


@pytest.mark.parametrize(
    ("kind", "tol_att_rad"),
    [("ekf", 2e-4), ("complementary", 1e-2)],  # the latter: lag of its acceleration compensation
)
def test_filters_follow_the_truth_with_perfect_sensors(kind: str, tol_att_rad: float) -> None:
    """Noise-free sensors, every state moving: the estimate stays on the truth within the
    discretisation error of the strapdown (and, for the complementary filter, the lag of its
    acceleration compensation)."""
    truth = circle_truth(10_000)
    suite = SensorSuite(
        imu=ImuSpec(), position=PositionSpec(rate_hz=100.0), heading=HeadingSpec(rate_hz=100.0)
    )
    r = replay(truth, DT, suite, EstimatorConfig(kind=kind))  # type: ignore[arg-type]
    e = np.abs(errors(r, truth))
    assert e[:, 0:3].max() < 1e-4
    assert e[:, 3:6].max() < 5 * tol_att_rad
    assert e[:, 6:9].max() < tol_att_rad
    assert e[:, 9:15].max() < tol_att_rad


def test_position_filter_covariance_is_the_riccati_solution() -> None:
    """Complementary filter's per-axis (p, v) Kalman filter, IMU at 1 kHz, position at 200 Hz:
    the posterior covariance after an update is the steady-state posterior of the lifted
    system x+ = F^5 x, Q5 = sum F^i Q F^iT, from scipy.linalg.solve_discrete_are."""
    n = 4001  # the last step, 4000, is a position sample: P is a posterior
    t = np.arange(n) * DT
    z3 = np.zeros((n, 3))
    pos = z3 + np.array([0.0, 0.0, 1.0])
    truth = truth_from_motion(t, pos, z3, velocity=z3, acceleration=z3, rates=z3, euler_rates=z3)
    std = 0.002
    suite = SensorSuite(
        imu=ImuSpec(acc_noise_density_m_s2_sqrt_hz=0.01),
        position=PositionSpec(rate_hz=200.0, noise_std_m=std),
    )
    cfg = EstimatorConfig(kind="complementary", position_filter_acc_density_m_s2_sqrt_hz=0.4)
    r = replay(truth, DT, suite, cfg, seed=2)
    q = pack_estimator(cfg, suite, DT, G)[EL.E_Q_ACC]
    T = DT
    f = np.array([[1.0, T], [0.0, 1.0]])
    qd = q * np.array([[T**3 / 3, T**2 / 2], [T**2 / 2, T]])
    phi = np.linalg.matrix_power(f, 5)
    q5 = sum(np.linalg.matrix_power(f, i) @ qd @ np.linalg.matrix_power(f, i).T for i in range(5))
    h = np.array([[1.0, 0.0]])
    prior = scipy.linalg.solve_discrete_are(phi.T, h.T, q5, np.array([[std**2]]))
    post = prior - prior @ h.T @ np.linalg.inv(h @ prior @ h.T + std**2) @ h @ prior
    for axis in range(3):
        kf = r.state[EL.ES_KF + 3 * axis : EL.ES_KF + 3 * axis + 3]
        np.testing.assert_allclose(kf, [post[0, 0], post[0, 1], post[1, 1]], rtol=1e-9)


def biased_suite(latency_s: float = 0.0) -> SensorSuite:
    imu = ImuSpec(
        gyro_noise_density_rad_s_sqrt_hz=1e-3,
        gyro_bias_rad_s=(0.02, -0.015, 0.01),
        acc_noise_density_m_s2_sqrt_hz=1e-2,
        acc_bias_m_s2=(0.15, -0.1, 0.2),
    )
    return SensorSuite(
        imu=imu,
        position=PositionSpec(rate_hz=100.0, latency_s=latency_s, noise_std_m=0.002),
        heading=HeadingSpec(rate_hz=100.0, latency_s=latency_s, noise_std_rad=0.002),
    )


def test_ekf_estimates_constant_gyro_and_accelerometer_biases() -> None:
    """The biases converge: each estimate is within 4 sigma of the true bias and the filter's
    sigma has shrunk well below its initial value (tilt and horizontal accelerometer bias are
    told apart only as the vehicle turns: a yaw rate of 1 rad/s); the position error's spread
    agrees with the filter's own covariance."""
    truth = circle_truth(60_000, yaw_rate=1.0)
    suite = biased_suite()
    cfg = EstimatorConfig(kind="ekf")
    r = replay(truth, DT, suite, cfg, seed=3)
    assert suite.imu is not None
    sigma = np.sqrt(np.diag(r.state[EL.ES_COV : EL.ES_COV + 225].reshape(15, 15)))
    err_bg = r.state[EL.ES_BG : EL.ES_BG + 3] - suite.imu.gyro_bias_rad_s
    err_ba = r.state[EL.ES_BA : EL.ES_BA + 3] - suite.imu.acc_bias_m_s2
    assert np.all(np.abs(err_bg) < 4 * sigma[9:12]) and np.all(np.abs(err_ba) < 4 * sigma[12:15])
    assert np.all(sigma[9:12] < cfg.init_gyro_bias_std_rad_s / 3)
    assert np.all(sigma[12:15] < cfg.init_acc_bias_std_m_s2 / 5)
    e = errors(r, truth)[-10_000:]
    np.testing.assert_allclose(e[:, 0:3].std(axis=0), sigma[0:3], rtol=0.3)


def test_complementary_filter_estimates_the_gyro_bias() -> None:
    """Gyro bias only: the complementary filter has no accelerometer bias state (one would
    tilt its attitude by b_a / g)."""
    truth = circle_truth(60_000)
    s = biased_suite()
    assert s.imu is not None
    suite = SensorSuite(
        imu=replace(s.imu, acc_bias_m_s2=(0.0, 0.0, 0.0)), position=s.position, heading=s.heading
    )
    cfg = EstimatorConfig(kind="complementary", gyro_bias_gain=0.2)
    r = replay(truth, DT, suite, cfg, seed=3)
    assert suite.imu is not None
    np.testing.assert_allclose(
        r.state[EL.ES_BG : EL.ES_BG + 3], suite.imu.gyro_bias_rad_s, rtol=0, atol=2e-3
    )


@pytest.mark.parametrize("kind", ["ekf", "complementary"])
def test_delayed_measurement_is_fused_at_its_time_of_validity(kind: str) -> None:
    """Position and heading at 10 Hz, 40 ms late: once a sample has arrived (and before the
    next one is due) the estimate equals that of the same filter fed the same samples without
    delay; fusing them on arrival instead would be off by the motion of 40 ms."""
    truth = circle_truth(3000, radius=3.0, w=1.0)
    period, lag = 100, 40

    def suite(latency_s: float) -> SensorSuite:
        s = biased_suite(latency_s)
        assert s.position is not None and s.heading is not None
        return SensorSuite(
            imu=s.imu,
            position=PositionSpec(rate_hz=10.0, latency_s=latency_s, noise_std_m=0.01),
            # the complementary attitude takes a delayed heading on arrival: none here
            heading=HeadingSpec(rate_hz=10.0, latency_s=latency_s, noise_std_rad=0.01)
            if kind == "ekf"
            else None,
        )

    # the complementary attitude uses the position filter's acceleration, which a delayed
    # correction reaches later: the comparison is on the position filter alone
    cfg = EstimatorConfig(kind=kind, acc_compensation_tau_s=0.0)  # type: ignore[arg-type]
    now = replay(truth, DT, suite(0.0), cfg, seed=4)
    late = replay(truth, DT, suite(lag * DT), cfg, seed=4)
    k = np.arange(truth.shape[0])
    settled = (k % period >= lag) & (k >= period)
    np.testing.assert_allclose(late.xhat[settled, :6], now.xhat[settled, :6], rtol=0, atol=1e-9)
    np.testing.assert_allclose(late.xhat[settled, 6:9], now.xhat[settled, 6:9], rtol=0, atol=1e-9)
    # and the difference is not trivial: before the delayed sample arrives they differ
    pending = (k % period > 0) & (k % period < lag) & (k >= period)
    assert np.max(np.abs(late.xhat[pending, :3] - now.xhat[pending, :3])) > 1e-4


def test_ekf_tracks_with_realistic_sensors_at_the_right_scale() -> None:
    """ADIS16448 IMU, motion capture and its yaw: errors of the order of the sensors' noise."""
    truth = circle_truth(20_000)
    suite = SensorSuite(
        imu=IMU_PRESETS["adis16448"],
        position=PositionSpec(rate_hz=200.0, latency_s=0.005, noise_std_m=0.0005),
        heading=HEADING_PRESETS["mocap-yaw"],
    )
    r = replay(truth, DT, suite, EstimatorConfig(kind="ekf", cov_period_s=0.005), seed=6)
    e = errors(r, truth)[5000:]
    rms = np.sqrt(np.mean(e**2, axis=0))
    assert np.all(rms[0:3] < 1e-3) and np.all(rms[3:6] < 5e-3) and np.all(rms[6:9] < 1e-2)
    assert math.isfinite(float(r.state[EL.ES_COV]))


def short_run(kind: str) -> NDArray[np.float64]:
    """400 steps with biases, latency and every sensor, no random draw (noise-free)."""
    truth = circle_truth(400)
    suite = SensorSuite(
        imu=ImuSpec(gyro_bias_rad_s=0.01, acc_bias_m_s2=0.1),
        position=PositionSpec(rate_hz=100.0, latency_s=0.02, velocity=True),
        heading=HeadingSpec(rate_hz=50.0, latency_s=0.01),
        baro=None,
    )
    cfg = EstimatorConfig(kind=kind)  # type: ignore[arg-type]
    return replay(truth, DT, suite, cfg, seed=1).xhat


@pytest.mark.parametrize("kind", ["ekf", "complementary"])
def test_compiled_and_pure_python_paths_agree(kind: str) -> None:
    pure = pure_python(
        "from tests.test_estimation import short_run", f"short_run('{kind}').tolist()"
    )
    np.testing.assert_allclose(np.array(pure), short_run(kind), rtol=0, atol=1e-12)
