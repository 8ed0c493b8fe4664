"""The mixer of eq. (18), allocation with saturation priority, rank checks, re-allocation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mfcbench.airframe import AllocationError, Mixer, make_airframe, mixer_matrix


def test_mixer_rank_four_for_every_preset(preset_name: str) -> None:
    theta = mixer_matrix(make_airframe(preset_name))
    assert theta.shape[0] == 4
    assert np.linalg.matrix_rank(theta / np.linalg.norm(theta, axis=1, keepdims=True)) == 4


def test_mixer_rows_follow_eq_18() -> None:
    af = make_airframe("+4")
    theta = mixer_matrix(af)
    for i, r in enumerate(af.rotors):
        x, y = r.position_m
        assert theta[:, i] == pytest.approx(
            [af.thrust_coeff, af.thrust_coeff * y, -af.thrust_coeff * x, af.drag_coeff * r.spin]
        )


def test_allocation_round_trip(preset_name: str) -> None:
    af = make_airframe(preset_name)
    mixer = Mixer(af)
    rng = np.random.default_rng(1)
    for _ in range(20):
        # inputs well inside the feasible set: hover thrust and small moments
        u = np.array(
            [
                af.weight_n * rng.uniform(0.8, 1.2),
                *rng.uniform(-0.02, 0.02, 2),
                rng.uniform(-2e-3, 2e-3),
            ]
        )
        omega = mixer.allocate(u)
        assert np.all(omega <= af.omega_max_rad_s) and np.all(omega >= af.omega_min_rad_s)
        assert mixer.inputs(omega) == pytest.approx(u, rel=1e-9, abs=1e-12)


def test_same_spin_everywhere_is_refused() -> None:
    af = make_airframe("X4")
    same = tuple(replace(r, spin=1) for r in af.rotors)
    with pytest.raises(AllocationError, match=r"rank 3.*yaw u_psi"):
        Mixer(af.with_params(rotors=same))


def test_quadrotor_with_a_failed_rotor_cannot_reallocate() -> None:
    with pytest.raises(AllocationError, match="rotor effectiveness 1, 0, 1, 1"):
        Mixer(make_airframe("X4"), effectiveness=np.array([1.0, 0.0, 1.0, 1.0]))


@pytest.mark.parametrize("name", ["X8", "X8-coaxial"])
def test_redundant_layouts_reallocate_after_a_failure(name: str) -> None:
    af = make_airframe(name)
    eff = np.ones(af.n_rotors)
    eff[0] = 0.0
    mixer = Mixer(af, effectiveness=eff)
    u = np.array([af.weight_n, 0.01, -0.01, 0.0])
    omega = mixer.allocate(u)
    assert mixer.inputs(omega) == pytest.approx(u, rel=1e-9, abs=1e-12)


def test_saturation_gives_up_yaw_first() -> None:
    af = make_airframe("X4")
    mixer = Mixer(af)
    u = np.array([af.weight_n, 0.05, -0.03, 5.0])  # yaw far beyond what the rotors can do
    got = mixer.inputs(mixer.allocate(u))
    assert got[:3] == pytest.approx(u[:3], rel=1e-9)
    assert 0 < got[3] < u[3]


def test_saturation_keeps_thrust_before_roll_pitch() -> None:
    af = make_airframe("X4")
    mixer = Mixer(af)
    u = np.array([af.weight_n, 50.0, 0.0, 0.0])  # roll demand beyond the limits
    got = mixer.inputs(mixer.allocate(u))
    assert got[0] == pytest.approx(u[0], rel=1e-9)
    assert 0 < got[1] < u[1]
    assert got[2] == pytest.approx(0.0, abs=1e-12)


def test_thrust_clipped_to_the_speed_limits() -> None:
    af = make_airframe("X4")
    mixer = Mixer(af)
    omega = mixer.allocate(np.array([1e4, 0, 0, 0]))
    assert omega == pytest.approx(np.full(4, af.omega_max_rad_s))
    assert mixer.allocate(np.array([-5.0, 0, 0, 0])) == pytest.approx(np.zeros(4))


def test_alternating_hexa_gives_up_yaw_after_a_failure() -> None:
    """PNPNPN hexa with one rotor out: rank 4, but positive speeds cannot make this u exactly
    (Du et al. 2015; checked with scipy's LP). The allocator keeps thrust, roll and pitch and
    gives up yaw, moving along the null space of the thrust-roll-pitch rows."""
    from scipy.optimize import linprog

    af = make_airframe("X6")
    eff = np.ones(6)
    eff[0] = 0.0
    mixer = Mixer(af, effectiveness=eff)
    u = np.array([af.weight_n, 0.01, -0.02, 0.0])
    lp = linprog(np.zeros(6), A_eq=mixer.theta, b_eq=u, bounds=[(0, af.omega_max_rad_s**2)] * 6)
    assert lp.status == 2  # infeasible with yaw kept at zero
    got = mixer.inputs(mixer.allocate(u))
    assert got[:3] == pytest.approx(u[:3], rel=1e-9, abs=1e-12)
    assert abs(got[3]) > 1e-4  # the yaw torque that had to be accepted


def test_zero_padded_null_space_changes_nothing() -> None:
    """The batch kernel pads null-space arrays with zero columns: a quadrotor (no null space)
    must then allocate exactly as without padding (no yaw traded for roll and pitch)."""
    from mfcbench.airframe.allocation import allocate_into

    af = make_airframe("X4")
    mixer = Mixer(af)
    u = np.array([af.weight_n * 2.0, 0.4, -0.3, 0.05])  # saturating demand
    out = np.empty((2, 4))
    for k, width in enumerate((0, 3)):
        pad = np.zeros((4, width))
        allocate_into(
            u,
            mixer.pinv,
            pad,
            np.column_stack([pad, mixer.null3]),
            mixer.sigma_lo,
            mixer.sigma_hi,
            np.empty((4, 4)),
            out[k],
        )
    assert out[0] == pytest.approx(out[1], rel=0, abs=0)
    assert out[0] == pytest.approx(mixer.allocate(u), rel=0, abs=0)
