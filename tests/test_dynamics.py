"""Physics of the full model (eqs. 1-10), the simplified model (19) and the RK4 kernel."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mfcbench import Effects, Plant, initial_state, make_airframe, simulate
from mfcbench.dynamics.indices import X_OMEGA, X_RATE
from mfcbench.dynamics.plant import state_derivative

from .pure_python import pure_python

RATES = slice(X_RATE, X_RATE + 3)

ALL = Effects()
NONE = Effects.none()


def test_hover_gives_zero_acceleration(preset_name: str) -> None:
    """Omega_i = sqrt(m g / (n b)) balances gravity with no moment, every effect on (eq. 12)."""
    af = make_airframe(preset_name)
    for model in ("full", "simplified"):
        plant = Plant(af, model=model, effects=ALL)
        x = initial_state(plant)
        dx = state_derivative(plant, x, np.full(af.n_rotors, af.hover_speed_rad_s()))
        assert np.abs(dx[3:6]).max() < 1e-12
        assert np.abs(dx[RATES]).max() < 1e-12


def test_free_fall_is_exact() -> None:
    plant = Plant(make_airframe("X4"), effects=NONE)
    x0 = initial_state(plant, velocity=(1.0, -2.0, 3.0), rotor_speed=0.0)
    tr = simulate(plant, np.zeros((1, 4)), 0.01, substeps=200, x0=x0)
    t = tr.t
    assert tr.position[:, 2] == pytest.approx(3.0 * t - 0.5 * 9.81 * t**2, abs=1e-12)
    assert tr.position[:, 0] == pytest.approx(t, abs=1e-12)
    assert np.abs(tr.euler).max() == 0.0


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_differential_spin_gives_pure_yaw(model: str) -> None:
    af = make_airframe("X4")
    w = af.hover_speed_rad_s()
    spins = np.array([r.spin for r in af.rotors])
    cmd = w * np.sqrt(1.0 + 0.05 * spins)  # same thrust, CW rotors faster
    u_psi = np.sum(spins * af.drag_coeff * cmd**2)
    assert u_psi > 0
    for effects in (NONE, replace(ALL, motor_dynamics=False)):
        plant = Plant(af, model=model, effects=effects)
        tr = simulate(plant, cmd[None, :], 1e-3, substeps=1000, x0=initial_state(plant))
        assert np.abs(tr.euler[:, :2]).max() < 1e-12
        assert np.abs(tr.position).max() < 1e-12
        assert tr.euler[-1, 2] > 0.1
    # without hub moment the yaw angle is the closed form psi = u_psi t^2 / (2 Iz)
    assert tr.euler[-1, 2] <= 0.5 * u_psi / af.inertia_kgm2[2] + 1e-12
    plant = Plant(af, model=model, effects=NONE)
    tr = simulate(plant, cmd[None, :], 1e-3, substeps=1000, x0=initial_state(plant))
    assert tr.euler[-1, 2] == pytest.approx(0.5 * u_psi / af.inertia_kgm2[2], rel=1e-9)


def test_symmetric_inputs_give_no_roll_or_pitch(preset_name: str) -> None:
    af = make_airframe(preset_name)
    plant = Plant(af, effects=ALL)
    cmd = np.full((1, af.n_rotors), 1.1 * af.hover_speed_rad_s())
    tr = simulate(plant, cmd, 1e-3, substeps=1000)
    assert np.abs(tr.euler).max() < 1e-10
    assert np.abs(tr.position[:, :2]).max() < 1e-10
    assert tr.position[-1, 2] > 0.05  # climbs


def test_torque_free_body_conserves_energy_and_momentum() -> None:
    af = make_airframe("X4", inertia_kgm2=(0.01, 0.02, 0.03))
    plant = Plant(af, effects=NONE)
    x0 = initial_state(plant, rates=(0.3, 1.5, 0.4), rotor_speed=0.0)
    tr = simulate(plant, np.zeros((1, 4)), 1e-3, substeps=5000, x0=x0)
    inertia = np.array(af.inertia_kgm2)
    w = tr.rates
    energy = 0.5 * np.sum(inertia * w**2, axis=1)
    momentum = np.linalg.norm(inertia * w, axis=1)
    assert np.ptp(w[:, 0]) > 0.1  # the motion is not trivial
    assert np.abs(energy / energy[0] - 1).max() < 1e-9
    assert np.abs(momentum / momentum[0] - 1).max() < 1e-9


def _full_plant() -> tuple[Plant, np.ndarray, np.ndarray]:
    af = make_airframe("X6", "os4")
    plant = Plant(af, effects=ALL)
    w = af.hover_speed_rad_s()
    cmd = w * np.array([1.05, 0.97, 1.02, 0.99, 1.01, 0.96])
    x0 = initial_state(
        plant,
        velocity=(1.0, -0.5, 0.2),
        euler=(0.1, -0.05, 0.3),
        rates=(0.2, -0.1, 0.3),
        rotor_speed=0.9 * w,
    )
    return plant, cmd, x0


WIND = (2.0, -1.0, 0.5)


def test_rk4_converges_at_fourth_order_to_dop853() -> None:
    plant, cmd, x0 = _full_plant()
    horizon = 1.0
    ref = solve_ivp(
        lambda _t, x: state_derivative(plant, x, cmd, wind=WIND),
        (0, horizon),
        x0,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    )
    errors = []
    for n in (100, 200, 400, 800):
        tr = simulate(plant, cmd[None, :], horizon / n, substeps=n, x0=x0, wind=WIND)
        errors.append(np.abs(tr.state[-1] - ref.y[:, -1]).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 1e-8  # rotor speeds are ~200 rad/s: relative error ~1e-11
    assert np.all((orders > 3.7) & (orders < 4.3)), orders


def test_compiled_and_pure_python_paths_agree() -> None:
    plant, cmd, x0 = _full_plant()
    tr = simulate(plant, cmd[None, :], 1e-3, substeps=300, x0=x0, wind=WIND)
    pure = np.array(
        pure_python(
            "from tests.test_dynamics import _full_plant, WIND; from mfcbench import simulate; "
            "p, c, x0 = _full_plant()",
            "simulate(p, c[None, :], 1e-3, substeps=300, x0=x0, wind=WIND).state[-1].tolist()",
        )
    )
    assert np.abs(pure - tr.state[-1]).max() < 1e-12


def _accel(plant: Plant, x: np.ndarray, cmd: np.ndarray, **kw: object) -> np.ndarray:
    return state_derivative(plant, x, cmd, **kw)  # type: ignore[arg-type]


def test_hub_force_opposes_horizontal_airspeed() -> None:
    af = make_airframe("X4")
    on = Plant(af, effects=replace(NONE, hub_force=True))
    off = Plant(af, effects=NONE)
    cmd = np.full(4, af.hover_speed_rad_s())
    x = initial_state(on, velocity=(3.0, 0.0, 0.0))
    extra = _accel(on, x, cmd)[3:6] - _accel(off, x, cmd)[3:6]
    assert extra[0] < 0 and abs(extra[1]) < 1e-15
    # at rest in a wind blowing towards +y the vehicle is pushed towards +y
    x = initial_state(on)
    extra = _accel(on, x, cmd, wind=(0.0, 4.0, 0.0))[3:6]
    assert extra[1] > 0 and abs(extra[0]) < 1e-15


def test_hub_moment_opposes_yaw_rate() -> None:
    af = make_airframe("X4")
    on = Plant(af, effects=replace(NONE, hub_moment=True))
    cmd = np.full(4, af.hover_speed_rad_s())
    x = initial_state(on, rates=(0.0, 0.0, 2.0))
    assert _accel(on, x, cmd)[X_RATE + 2] < 0


def test_advancing_blade_rolling_moment_sign() -> None:
    """CW rotor (S_p = +1) flying along +X_B: its advancing blade is on the left (+Y_B), more
    lift there, rolling moment about +X_B."""
    af = make_airframe("X4")
    on = Plant(af, effects=replace(NONE, rotor_rolling_moment=True))
    spins = np.array([r.spin for r in af.rotors])
    cmd = af.hover_speed_rad_s() * np.sqrt(1.0 + 0.2 * spins)  # net CW spin, same thrust
    x = initial_state(on, velocity=(2.0, 0.0, 0.0))
    dx = _accel(on, x, cmd)
    still = _accel(on, initial_state(on), cmd)
    assert dx[X_RATE] - still[X_RATE] > 0
    x = initial_state(on, velocity=(0.0, 2.0, 0.0))
    assert _accel(on, x, cmd)[X_RATE + 1] - still[X_RATE + 1] > 0


def test_gyroscopic_moment_is_minus_w_cross_rotor_momentum() -> None:
    af = make_airframe("X4")
    on = Plant(af, effects=replace(NONE, gyroscopic=True))
    off = Plant(af, effects=NONE)
    spins = np.array([r.spin for r in af.rotors])
    cmd = af.hover_speed_rad_s() * np.sqrt(1.0 + 0.2 * spins)
    w = np.array([0.3, -0.7, 0.0])
    x = initial_state(on, rates=tuple(w))
    extra = (_accel(on, x, cmd) - _accel(off, x, cmd))[RATES] * np.array(af.inertia_kgm2)
    h = np.array([0.0, 0.0, -af.rotor_inertia_kgm2 * np.sum(spins * cmd)])  # CW: -Z momentum
    assert extra == pytest.approx(-np.cross(w, h), rel=1e-12)


def test_frame_drag_opposes_airspeed() -> None:
    af = make_airframe("X4")
    on = Plant(af, effects=replace(NONE, frame_drag=True))
    cmd = np.full(4, af.hover_speed_rad_s())
    dx = _accel(on, initial_state(on), cmd, wind=(-5.0, 0.0, 0.0))
    assert dx[3] < 0 and dx[4] == 0.0


def test_first_order_motor_response() -> None:
    af = make_airframe("X4")
    plant = Plant(af, effects=replace(NONE, motor_dynamics=True))
    x0 = initial_state(plant, rotor_speed=0.0)
    tau = af.motor_time_constant_s
    tr = simulate(plant, np.full((1, 4), 100.0), 1e-4, substeps=1000, x0=x0)
    assert tr.rotor_speed[-1, 0] == pytest.approx(100 * (1 - np.exp(-0.1 / tau)), rel=1e-9)


def test_direct_u_shortcut_matches_rotor_speeds() -> None:
    """Feeding u = Theta Omega^2 directly (paper's shortcut) gives the same motion."""
    af = make_airframe("X4")
    fx = replace(ALL, motor_dynamics=False)
    by_speed = Plant(af, effects=fx)
    by_u = Plant(af, effects=fx, inputs="u")
    from mfcbench.airframe import Mixer

    cmd = af.hover_speed_rad_s() * np.array([1.02, 0.99, 1.01, 0.98])
    u = Mixer(af).inputs(cmd)
    a = simulate(by_speed, cmd[None], 1e-3, substeps=500, wind=WIND)
    b = simulate(by_u, u[None], 1e-3, substeps=500, wind=WIND, x0=initial_state(by_u))
    assert np.abs(a.state[:, :X_OMEGA] - b.state[:, :X_OMEGA]).max() < 1e-9


def test_simplified_model_is_eq_19() -> None:
    af = make_airframe("X4")
    plant = Plant(af, model="simplified", effects=NONE)
    cmd = af.hover_speed_rad_s() * np.array([1.02, 0.99, 1.01, 0.98])
    x = initial_state(plant, euler=(0.1, 0.2, 0.3), rates=(0.1, -0.2, 0.3))
    dx = state_derivative(plant, x, cmd, force=(0.1, 0.2, 0.3))
    from mfcbench.airframe import Mixer

    uz, uphi, uth, ups = Mixer(af).inputs(cmd)
    ph, th, ps = 0.1, 0.2, 0.3
    dph, dth, dps = 0.1, -0.2, 0.3
    ix_, iy, iz = af.inertia_kgm2
    m = af.mass_kg
    c, s = np.cos, np.sin
    expected = [
        uz * (c(ps) * s(th) * c(ph) + s(ps) * s(ph)) / m + 0.1 / m,
        uz * (s(ps) * s(th) * c(ph) - c(ps) * s(ph)) / m + 0.2 / m,
        -9.81 + uz * c(th) * c(ph) / m + 0.3 / m,
        dph,
        dth,
        dps,
        0.0,
        (iy - iz) / ix_ * dth * dps + uphi / ix_,
        (iz - ix_) / iy * dph * dps + uth / iy,
        (ix_ - iy) / iz * dph * dth + ups / iz,
    ]
    assert dx[3:X_OMEGA] == pytest.approx(expected, rel=1e-12)
