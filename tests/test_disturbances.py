"""Disturbance generators: wind, Dryden turbulence statistics, profiles, sensor noise, uncertainty.

The Dryden references are recomputed here from the MIL-F-8785C formulas (h in ft), not taken
from the module, so a wrong scale length, unit or variance fails.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
import scipy.linalg
from numpy.typing import NDArray
from scipy import integrate, signal, stats

from mfcbench.disturbances import (
    FACTOR_KEYS,
    CompositeWind,
    ConstantProfile,
    ConstantWind,
    DrydenTurbulence,
    OneMinusCosineGust,
    ParametricUncertainty,
    Profile,
    SensorNoise,
    SinusoidProfile,
    StepProfile,
    SumProfile,
    WindModel,
    WindSteps,
    dryden_psd,
)
from mfcbench.disturbances.dryden_discretisation import _second_order

KNOT = 0.514444  # m/s
FOOT = 0.3048  # m
NO_FLIGHT = {"airspeed_m_s": 5.0, "altitude_m": 50.0}


def mil_reference(altitude_m: float, w20_m_s: float) -> dict[str, float]:
    """MIL-F-8785C low-altitude scales [m] and intensities [m/s], h in feet."""
    h = altitude_m / FOOT
    k = 0.177 + 0.000823 * h
    sigma_w = 0.1 * w20_m_s
    return {
        "L_u": h / k**1.2 * FOOT,
        "L_w": h * FOOT,
        "sigma_u": sigma_w / k**0.4,
        "sigma_w": sigma_w,
    }


# --- deterministic wind models -----------------------------------------------------------------


def test_one_minus_cosine_gust_peak_and_zero_outside() -> None:
    amplitude = np.array([2.0, -1.0, 0.5])
    gust = OneMinusCosineGust(start_s=3.0, length_s=4.0, amplitude=amplitude)
    t = np.linspace(0.0, 10.0, 1001)
    v = gust.sample(t, np.random.default_rng(0), **NO_FLIGHT)
    assert v.shape == (t.size, 3)
    np.testing.assert_allclose(v[t == 5.0][0], amplitude, rtol=1e-12)  # peak at start + length/2
    np.testing.assert_allclose(np.abs(v).max(axis=0), np.abs(amplitude), rtol=1e-12)
    np.testing.assert_allclose(v[np.isclose(t, 4.0)][0], amplitude / 2.0, rtol=1e-9)
    outside = (t <= 3.0) | (t >= 7.0)
    np.testing.assert_allclose(v[outside], 0.0, atol=1e-15)
    assert np.all(v[(t > 3.0) & (t < 7.0)] * np.sign(amplitude) > 0.0)
    with pytest.raises(ValueError):
        OneMinusCosineGust(start_s=0.0, length_s=0.0, amplitude=(1.0, 0.0, 0.0))


def test_wind_steps_piecewise_constant_zero_before_first() -> None:
    steps = WindSteps(times=[1.0, 3.0], velocities=[(1.0, 2.0, 0.0), (-4.0, 0.0, 1.0)])
    t = np.array([0.0, 0.999, 1.0, 2.5, 2.999, 3.0, 100.0])
    v = steps.sample(t, np.random.default_rng(0), **NO_FLIGHT)
    expected = [[0, 0, 0], [0, 0, 0], [1, 2, 0], [1, 2, 0], [1, 2, 0], [-4, 0, 1], [-4, 0, 1]]
    np.testing.assert_array_equal(v, expected)
    with pytest.raises(ValueError):
        WindSteps(times=[2.0, 1.0], velocities=[(0, 0, 0), (1, 0, 0)])
    with pytest.raises(ValueError):
        WindSteps(times=[1.0], velocities=[(0, 0, 0), (1, 0, 0)])


def test_constant_and_composite_wind() -> None:
    t = np.arange(0.0, 20.0, 0.01)
    parts: list[WindModel] = [
        ConstantWind((3.0, -1.0, 0.0)),
        OneMinusCosineGust(5.0, 2.0, (0.0, 0.0, 4.0)),
        DrydenTurbulence("moderate", mean_wind=(1.0, 1.0, 0.0)),
    ]
    composite = CompositeWind(parts)
    assert isinstance(composite, WindModel)
    a = composite.sample(t, np.random.default_rng(7), **NO_FLIGHT)
    b = composite.sample(t, np.random.default_rng(7), **NO_FLIGHT)
    np.testing.assert_array_equal(a, b)
    rng = np.random.default_rng(7)
    expected = sum(p.sample(t, rng, **NO_FLIGHT) for p in parts)
    np.testing.assert_allclose(a, expected, rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(
        ConstantWind((3.0, -1.0, 0.0)).sample(t, np.random.default_rng(0), **NO_FLIGHT)[-1],
        [3.0, -1.0, 0.0],
    )


@dataclass(frozen=True)
class _Drawing:
    """A wind model of a user's that draws from the generator (one normal per sample)."""

    def sample(self, t: Any, rng: np.random.Generator, **_: Any) -> NDArray[np.float64]:
        return np.outer(rng.standard_normal(np.size(t)), (0.0, 1.0, 0.0))


@pytest.mark.parametrize("varying", [False, True])
def test_prepared_wind_draws_what_sample_draws(varying: bool) -> None:
    """CompositeWind.prepare computes what every draw shares once (deterministic parts,
    Dryden filters); each realization then equals sample's with the same generator, bit for
    bit, on both Dryden paths, with a drawing model between the Dryden parts, draw after draw."""
    t = np.arange(0.0, 30.0, 0.01)
    speed = 3.0 + np.sin(t) if varying else 3.0  # the time-varying recursion, or lfilter
    flight = {"airspeed_m_s": speed, "altitude_m": 20.0 + 0.1 * t if varying else 20.0}
    composite = CompositeWind(
        [
            ConstantWind((2.0, 0.0, 0.0)),
            DrydenTurbulence("moderate", mean_wind=(2.0, 0.0, 0.0)),
            _Drawing(),
            OneMinusCosineGust(5.0, 2.0, (0.0, 0.0, 4.0)),
            DrydenTurbulence("light"),
        ]
    )
    prepared = composite.prepare(t, **flight)
    direct, reused = np.random.default_rng(3), np.random.default_rng(3)
    for _ in range(3):
        expected = composite.sample(t, direct, **flight)
        np.testing.assert_array_equal(prepared.sample(reused), expected)


# --- Dryden turbulence -------------------------------------------------------------------------

DT = 0.1  # s
SPEED = 5.0  # m/s
ALTITUDE = 50.0  # m


@pytest.fixture(scope="module")
def long_run() -> NDArray[np.float64]:
    """80 000 s at 10 Hz (2000 L_u/V) of light turbulence at 50 m, 5 m/s, zero mean wind:
    long enough that the sample std of u is within ~1.6 % (1 sigma) of sigma_u."""
    t = np.arange(0.0, 80_000.0, DT)
    return DrydenTurbulence("light").sample(
        t, np.random.default_rng(2018), airspeed_m_s=SPEED, altitude_m=ALTITUDE
    )


def test_dryden_seed_reproducible() -> None:
    model = DrydenTurbulence("moderate")
    t = np.arange(0.0, 30.0, 0.01)
    a = model.sample(t, np.random.default_rng(42), **NO_FLIGHT)
    b = model.sample(t, np.random.default_rng(42), **NO_FLIGHT)
    c = model.sample(t, np.random.default_rng(43), **NO_FLIGHT)
    assert a.shape == (t.size, 3)
    np.testing.assert_array_equal(a, b)
    assert np.all(np.abs(a - c).max(axis=0) > 0.1)


def test_dryden_std_matches_mil_intensities(long_run: NDArray[np.float64]) -> None:
    ref = mil_reference(ALTITUDE, 15.0 * KNOT)
    np.testing.assert_allclose(long_run.mean(axis=0), 0.0, atol=0.15)
    std = long_run.std(axis=0)
    expected = [ref["sigma_u"], ref["sigma_u"], ref["sigma_w"]]
    np.testing.assert_allclose(std, expected, rtol=0.05)
    assert ref["sigma_u"] / ref["sigma_w"] > 1.5  # the u/v vs w difference is resolved


def test_dryden_u_lag_one_autocorrelation(long_run: NDArray[np.float64]) -> None:
    u = long_run[:, 0]
    rho = float(u[:-1] @ u[1:] / (u @ u))
    expected = math.exp(-SPEED * DT / mil_reference(ALTITUDE, 15.0 * KNOT)["L_u"])
    assert 1.0 - rho == pytest.approx(1.0 - expected, rel=0.12)


def test_dryden_w_autocorrelation_shape(long_run: NDArray[np.float64]) -> None:
    """MIL-F-8785C: R_w(xi) = sigma_w^2 (1 - xi/(2 L_w)) exp(-xi/L_w), xi = V tau."""
    w = long_run[:, 2]
    l_w = mil_reference(ALTITUDE, 15.0 * KNOT)["L_w"]
    var = float(w @ w) / w.size
    for xi_over_l in (0.5, 1.0, 2.0, 3.0):
        lag = round(xi_over_l * l_w / SPEED / DT)
        r = float(w[:-lag] @ w[lag:]) / (w.size - lag) / var
        assert r == pytest.approx((1.0 - xi_over_l / 2.0) * math.exp(-xi_over_l), abs=0.04)


@pytest.mark.parametrize(("column", "scale"), [(0, "L_u"), (2, "L_w")])
def test_dryden_psd_matches_analytic(
    long_run: NDArray[np.float64], column: int, scale: str
) -> None:
    ref = mil_reference(ALTITUDE, 15.0 * KNOT)
    length = ref[scale]
    sigma = ref["sigma_u"] if column == 0 else ref["sigma_w"]
    f, s_welch = signal.welch(long_run[:, column], fs=1.0 / DT, nperseg=2**15)  # one-sided, /Hz
    omega = 2.0 * np.pi * f
    x2 = (length * omega / SPEED) ** 2
    if column == 0:  # Phi(omega) one-sided in rad/s: int_0^inf Phi d omega = sigma^2
        phi = sigma**2 * 2.0 * length / (np.pi * SPEED) / (1.0 + x2)
    else:
        phi = sigma**2 * length / (np.pi * SPEED) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2
    s_analytic = 2.0 * np.pi * phi  # per Hz
    f_corner = SPEED / (2.0 * np.pi * length)
    band = (f >= 0.5 * f_corner) & (f <= 5.0 * f_corner)
    assert band.sum() > 50
    ratio = s_welch / s_analytic
    assert float(np.mean(ratio[band])) == pytest.approx(1.0, abs=0.1)
    edges = np.geomspace(0.5 * f_corner, 5.0 * f_corner, 4)  # three log-spaced sub-bands
    for lo, hi in itertools.pairwise(edges):
        sub = (f >= lo) & (f < hi)
        assert float(np.mean(ratio[sub])) == pytest.approx(1.0, abs=0.2)
    module_phi = dryden_psd(
        omega, altitude_m=ALTITUDE, airspeed_m_s=SPEED, wind_speed_20ft_m_s=15.0 * KNOT
    )
    np.testing.assert_allclose(module_phi[column], phi, rtol=1e-4)


def test_dryden_innovations_are_gaussian_white(long_run: NDArray[np.float64]) -> None:
    """Invert the exact AR(1) of u: e_k = (x_{k+1} - a x_k)/sqrt(1 - a^2), x = u/sigma_u."""
    ref = mil_reference(ALTITUDE, 15.0 * KNOT)
    x = long_run[:, 0] / ref["sigma_u"]
    a = math.exp(-SPEED * DT / ref["L_u"])
    e = (x[1:] - a * x[:-1]) / math.sqrt(1.0 - a * a)
    assert float(np.mean(e)) == pytest.approx(0.0, abs=0.01)
    assert float(np.std(e)) == pytest.approx(1.0, abs=0.02)
    assert float(stats.kurtosis(e, fisher=False)) == pytest.approx(3.0, abs=0.1)  # uniform: 1.8
    assert abs(float(stats.skew(e))) < 0.05
    assert abs(float(e[:-1] @ e[1:]) / e.size) < 0.01


def test_dryden_psd_integrates_to_variance() -> None:
    ref = mil_reference(120.0, 30.0 * KNOT)
    for i, sigma in enumerate((ref["sigma_u"], ref["sigma_u"], ref["sigma_w"])):
        total, _ = integrate.quad(
            lambda w, i=i: float(
                dryden_psd(w, altitude_m=120.0, airspeed_m_s=12.0, wind_speed_20ft_m_s=30 * KNOT)[i]
            ),
            0.0,
            np.inf,
            limit=200,
        )
        assert total == pytest.approx(sigma**2, rel=1e-6)


def test_dryden_stationary_start_no_transient() -> None:
    """Ensemble over seeds: the first samples already have variance sigma^2."""
    model = DrydenTurbulence("severe")
    ref = mil_reference(30.0, 45.0 * KNOT)
    t = np.array([0.0, 0.01, 0.02])
    runs = np.array(
        [
            model.sample_components(
                t, np.random.default_rng(seed), airspeed_m_s=3.0, altitude_m=30.0
            )
            for seed in range(4000)
        ]
    )
    std = runs.std(axis=0)  # (3 samples, 3 components)
    expected = np.array([ref["sigma_u"], ref["sigma_u"], ref["sigma_w"]])
    np.testing.assert_allclose(std, np.broadcast_to(expected, std.shape), rtol=0.05)


def test_dryden_intensity_scaling() -> None:
    t = np.arange(0.0, 50.0, 0.02)
    runs = {
        name: DrydenTurbulence(name).sample(t, np.random.default_rng(5), **NO_FLIGHT)
        for name in ("light", "moderate", "severe")
    }
    np.testing.assert_allclose(runs["moderate"], 2.0 * runs["light"], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(runs["severe"], 3.0 * runs["light"], rtol=1e-12, atol=1e-14)
    sigma_w = [float(DrydenTurbulence(n).sigmas(50.0)[2]) for n in ("light", "moderate", "severe")]
    np.testing.assert_allclose(sigma_w, [1.5 * KNOT, 3.0 * KNOT, 4.5 * KNOT], rtol=1e-5)
    by_w20 = DrydenTurbulence(wind_speed_20ft_m_s=30.0 * KNOT)
    by_sigma = DrydenTurbulence(3.0 * KNOT)
    assert by_w20.w20_m_s == pytest.approx(DrydenTurbulence("moderate").w20_m_s, rel=1e-5)
    assert by_sigma.w20_m_s == pytest.approx(by_w20.w20_m_s)
    assert DrydenTurbulence().w20_m_s == DrydenTurbulence("light").w20_m_s


def test_dryden_scales_and_clamping() -> None:
    model = DrydenTurbulence("light")
    s_u, s_v, s_w = model.sigmas(1000.0 * FOOT)  # the low-altitude model meets medium altitude
    assert float(s_u) == pytest.approx(float(s_w)) and float(s_v) == pytest.approx(float(s_w))
    ref = mil_reference(50.0, model.w20_m_s)
    assert float(model.sigmas(50.0)[0]) == pytest.approx(ref["sigma_u"], rel=1e-12)
    t = np.arange(0.0, 20.0, 0.05)

    def run(speed: float, altitude: float) -> NDArray[np.float64]:
        return model.sample(t, np.random.default_rng(3), airspeed_m_s=speed, altitude_m=altitude)

    np.testing.assert_array_equal(run(5.0, 0.0), run(5.0, 10.0 * FOOT))
    np.testing.assert_array_equal(run(5.0, 5000.0), run(5.0, 1000.0 * FOOT))
    np.testing.assert_array_equal(run(0.0, 50.0), run(0.5, 50.0))
    assert not np.array_equal(run(5.0, 50.0), run(5.0, 100.0))


def test_dryden_mean_wind_axes() -> None:
    """u along the horizontal mean wind, v 90 deg left of it, w along Z_E."""
    t = np.arange(0.0, 10.0, 0.01)
    comps = DrydenTurbulence("light").sample_components(t, np.random.default_rng(9), **NO_FLIGHT)
    along_y = DrydenTurbulence("light", mean_wind=(0.0, 5.0, 1.0))
    out = along_y.sample(t, np.random.default_rng(9), **NO_FLIGHT)
    expected = np.column_stack([-comps[:, 1], comps[:, 0], comps[:, 2]]) + np.array([0.0, 5.0, 1.0])
    np.testing.assert_allclose(out, expected, rtol=0.0, atol=1e-12)
    zero = DrydenTurbulence("light").sample(t, np.random.default_rng(9), **NO_FLIGHT)
    np.testing.assert_array_equal(zero, comps)  # zero mean wind: u along X_E


def test_dryden_time_varying_path_agrees_with_constant_path() -> None:
    model = DrydenTurbulence("moderate")
    t = np.arange(0.0, 200.0, 0.01)
    speed = 5.0 * (1.0 + 1e-9 * np.sin(t))  # forces the per-sample recursion
    varying = model.sample(t, np.random.default_rng(11), airspeed_m_s=speed, altitude_m=50.0)
    constant = model.sample(t, np.random.default_rng(11), airspeed_m_s=5.0, altitude_m=50.0)
    np.testing.assert_allclose(varying, constant, rtol=0.0, atol=1e-6)


def test_dryden_time_varying_altitude_variance() -> None:
    """An altitude step halfway: each half has the variance of its own altitude."""
    model = DrydenTurbulence("light")
    dt, speed, n = 0.5, 20.0, 100_000
    t = np.arange(n) * dt
    altitude = np.where(np.arange(n) < n // 2, 20.0, 150.0)
    out = model.sample(t, np.random.default_rng(21), airspeed_m_s=speed, altitude_m=altitude)
    for half, h in ((slice(0, n // 2), 20.0), (slice(n // 2, n), 150.0)):
        ref = mil_reference(h, 15.0 * KNOT)
        expected = [ref["sigma_u"], ref["sigma_u"], ref["sigma_w"]]
        np.testing.assert_allclose(out[half].std(axis=0), expected, rtol=0.07)
    low, high = mil_reference(20.0, 1.0), mil_reference(150.0, 1.0)
    assert low["sigma_u"] / high["sigma_u"] > 1.3  # the two halves really differ


@pytest.mark.parametrize("tau", [1e-6, 1e-3, 0.1, 1.0, 3.0])
def test_second_order_discretisation_matches_van_loan(tau: float) -> None:
    a = np.array([[0.0, 1.0], [-1.0, -2.0]])
    b = np.array([[0.0], [1.0]])
    m = np.zeros((4, 4))
    m[:2, :2], m[:2, 2:], m[2:, 2:] = -a, b @ b.T, a.T
    e = scipy.linalg.expm(m * tau)
    phi_ref = e[2:, 2:].T
    q_ref = phi_ref @ e[:2, 2:]
    phi, chol = (x[0] for x in _second_order(np.array([tau])))
    np.testing.assert_allclose(phi, scipy.linalg.expm(a * tau), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(chol @ chol.T, q_ref, rtol=1e-8, atol=1e-14 * tau**3)
    p = np.eye(2) / 4.0  # stationary covariance, output C P C^T = 1 with C = [1, sqrt3]
    np.testing.assert_allclose(phi @ p @ phi.T + chol @ chol.T, p, rtol=0.0, atol=1e-12)


def test_dryden_validation() -> None:
    with pytest.raises(ValueError):
        DrydenTurbulence("extreme")
    with pytest.raises(ValueError):
        DrydenTurbulence("light", wind_speed_20ft_m_s=5.0)
    with pytest.raises(ValueError):
        DrydenTurbulence(-1.0)
    model = DrydenTurbulence("light")
    with pytest.raises(ValueError):
        model.sample([0.0, 0.0, 1.0], np.random.default_rng(0), **NO_FLIGHT)
    with pytest.raises(ValueError):
        model.sample([0.0, 1.0], np.random.default_rng(0), airspeed_m_s=[1, 2, 3], altitude_m=5)
    assert model.sample([], np.random.default_rng(0), **NO_FLIGHT).shape == (0, 3)
    assert model.sample([0.0], np.random.default_rng(0), **NO_FLIGHT).shape == (1, 3)


# --- profiles ----------------------------------------------------------------------------------


def test_profiles() -> None:
    t = np.array([0.0, 0.25, 1.0, 2.0])
    const = ConstantProfile((1.0, 2.0, 3.0))
    step = StepProfile(1.0, (0.0, 0.0, -5.0))
    sine = SinusoidProfile((1.0, 0.0, 2.0), frequency_hz=1.0, phase_rad=0.0, offset=(0.0, 1.0, 0))
    for p in (const, step, sine):
        assert isinstance(p, Profile)
        assert p.sample(t).shape == (4, 3)
    np.testing.assert_array_equal(step.sample(t)[:, 2], [0.0, 0.0, -5.0, -5.0])
    np.testing.assert_allclose(sine.sample(t)[1], [1.0, 1.0, 2.0], atol=1e-12)  # quarter period
    np.testing.assert_allclose(sine.sample(t)[2], [0.0, 1.0, 0.0], atol=1e-12)
    cosine = SinusoidProfile((1.0, 1.0, 1.0), frequency_hz=0.5, phase_rad=math.pi / 2)
    np.testing.assert_allclose(cosine.sample(t)[:, 0], np.cos(math.pi * t), atol=1e-12)
    total = SumProfile([const, step, sine])
    np.testing.assert_allclose(total.sample(t), const.sample(t) + step.sample(t) + sine.sample(t))
    assert const.sample(3.0).shape == (1, 3)


# --- sensor noise ------------------------------------------------------------------------------


def test_sensor_noise_mean_is_bias_and_std() -> None:
    noise = SensorNoise(
        position_std_m=0.02,
        velocity_std_m_s=(0.05, 0.05, 0.1),
        angle_std_rad=0.01,
        rate_std_rad_s=0.03,
        position_bias=(0.1, -0.2, 0.3),
        velocity_bias=(0.0, 0.0, 0.0),
        angle_bias=(0.01, 0.0, -0.02),
        rate_bias=(0.0, 0.005, 0.0),
    )
    out = noise.sample(200_000, np.random.default_rng(1))
    assert out.shape == (200_000, 12)
    std = np.array([0.02] * 3 + [0.05, 0.05, 0.1] + [0.01] * 3 + [0.03] * 3)
    bias = np.array([0.1, -0.2, 0.3, 0, 0, 0, 0.01, 0, -0.02, 0, 0.005, 0])
    np.testing.assert_allclose(noise.std, std)
    np.testing.assert_allclose(out.std(axis=0), std, rtol=0.01)
    assert np.all(np.abs(out.mean(axis=0) - bias) < 4.0 * std / math.sqrt(out.shape[0]))
    assert float(stats.kurtosis(out[:, 0], fisher=False)) == pytest.approx(3.0, abs=0.05)
    assert abs(np.corrcoef(out[:-1, 3], out[1:, 3])[0, 1]) < 0.01  # white
    np.testing.assert_array_equal(
        SensorNoise(position_bias=(1, 2, 3)).sample(5, np.random.default_rng(0))[:, :3],
        [[1, 2, 3]] * 5,
    )
    with pytest.raises(ValueError):
        SensorNoise(angle_std_rad=-0.1)


# --- parametric uncertainty --------------------------------------------------------------------


def test_uncertainty_uniform_ranges() -> None:
    unc = ParametricUncertainty(
        mass_rel=0.2, inertia_rel=0.1, thrust_coeff_rel=0.05, drag_coeff_rel=0.3, arm_rel=0.0
    )
    rng = np.random.default_rng(4)
    draws = [unc.sample(rng) for _ in range(4000)]
    assert set(draws[0]) == set(FACTOR_KEYS)
    rel = unc.relative()
    for key in FACTOR_KEYS:
        values = np.array([d[key] for d in draws])
        r = rel[key]
        assert np.all((values >= 1.0 - r) & (values <= 1.0 + r))
        if r > 0.0:
            assert values.min() < 1.0 - 0.95 * r and values.max() > 1.0 + 0.95 * r
            assert float(values.std()) == pytest.approx(r / math.sqrt(3.0), rel=0.05)
        else:
            np.testing.assert_array_equal(values, 1.0)
    ix, iy = np.array([d["inertia_x"] for d in draws]), np.array([d["inertia_y"] for d in draws])
    assert abs(np.corrcoef(ix, iy)[0, 1]) < 0.06  # independent axes
    assert unc.sample(np.random.default_rng(8)) == unc.sample(np.random.default_rng(8))
    with pytest.raises(ValueError):
        ParametricUncertainty(mass_rel=1.0)


def test_uncertainty_normal_clipped_positive() -> None:
    unc = ParametricUncertainty(mass_rel=0.1, arm_rel=0.5, distribution="normal")
    rng = np.random.default_rng(6)
    draws = [unc.sample(rng) for _ in range(20_000)]
    mass = np.array([d["mass"] for d in draws])
    arm = np.array([d["arm"] for d in draws])
    assert float(mass.std()) == pytest.approx(0.1, rel=0.05)
    assert mass.min() >= 0.7 and mass.max() <= 1.3
    assert mass.min() < 0.75 and mass.max() > 1.25  # the tails reach about 3 std
    assert arm.min() > 0.0 and arm.max() <= 2.5


def test_uncertainty_fixed_corners() -> None:
    unc = ParametricUncertainty(
        mass_rel=0.2, inertia_rel=0.1, thrust_coeff_rel=0.05, drag_coeff_rel=0.3, arm_rel=0.02
    )
    plus = unc.fixed()
    assert plus == pytest.approx(
        {
            "mass": 1.2,
            "inertia_x": 1.1,
            "inertia_y": 1.1,
            "inertia_z": 1.1,
            "thrust_coeff": 1.05,
            "drag_coeff": 1.3,
            "arm": 1.02,
        }
    )
    assert unc.fixed(-1.0)["drag_coeff"] == pytest.approx(0.7)
    assert unc.fixed(0.0) == dict.fromkeys(FACTOR_KEYS, 1.0)
    mixed = unc.fixed({"mass": 1.0, "thrust_coeff": -1.0})
    assert mixed["mass"] == pytest.approx(1.2) and mixed["thrust_coeff"] == pytest.approx(0.95)
    assert mixed["arm"] == 1.0
    with pytest.raises(ValueError):
        unc.fixed({"masss": 1.0})
