"""The SE(3) plug-in: definition checks, the law against hand-derived values, and a closed
loop through mfcbench's stepper on mfcbench's full plant (eqs. 1-10 of Bouzid et al.)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mfcbench as mb
from mfcbench.control.plugin import NXH
from mfcbench.control.plugin_config import PluginControllerConfig, PluginParamsError
from mfcbench.control.registry import installed_plugins, load_plugin
from mfcbench.control.stepper import ControllerStepper, reference_row
from mfcbench.dynamics import indices as ix
from mfcbench.dynamics.model import rk4_step
from mfcbench.dynamics.plant import Plant, initial_state, pack_plant
from mfcbench.references import Circle, ConstantYaw, Trajectory3D

ENTRY = "mfcbench_se3:SE3"


def test_entry_point_is_installed_and_names_the_same_object() -> None:
    assert installed_plugins()["se3"].value == ENTRY
    assert load_plugin("se3") is load_plugin(ENTRY)


def test_bad_gains_are_refused_with_the_field_named() -> None:
    cfg = PluginControllerConfig(name="SE3", entry="se3", params={"position_gain": [1, -2, 3]})
    with pytest.raises(PluginParamsError, match=r"position_gain\.1: Input should be greater"):
        cfg.validate()


def test_bandwidths_set_the_double_pole_gains() -> None:
    """bandwidth_rad_s: k = w^2, k_d = 2 w per axis (position on x, y, z; attitude on roll and
    pitch, yaw on yaw): the same parameter vector as those gains given one by one; both
    ways at once is refused; the declared tunable parameters are the three bandwidths."""
    from mfcbench_se3 import SE3Params, pack

    poles = {"position": 2.0, "attitude": 10.0, "yaw": 3.0}
    bw = SE3Params.model_validate({"bandwidth_rad_s": poles})
    given = SE3Params.model_validate(
        {"position_gain": 4.0, "velocity_gain": 4.0, "attitude_gain": [100.0, 100.0, 9.0],
         "rate_gain": [20.0, 20.0, 6.0]}
    )  # fmt: skip
    np.testing.assert_array_equal(pack(bw, None)[0], pack(given, None)[0])  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"either bandwidth_rad_s or the gains.*position_gain"):
        SE3Params.model_validate({"bandwidth_rad_s": poles, "position_gain": 1.0})
    paths = [t.path for t in load_plugin("se3").tunable]
    assert paths == [f"bandwidth_rad_s.{g}" for g in ("position", "attitude", "yaw")]


def _stepper(**params: object) -> ControllerStepper:
    af = mb.make_airframe("X4", "crazyflie")
    return ControllerStepper(
        PluginControllerConfig(name="SE3", entry="se3", params=dict(params), dt_s=0.002), af
    )


def test_hover_at_the_reference_asks_for_the_weight_and_no_moment() -> None:
    st = _stepper()
    st.update(0.0, np.zeros(NXH), reference_row([0, 0, 0]))
    assert st.u[0] == pytest.approx(0.03 * 9.81, rel=1e-12)
    assert np.allclose(st.u[1:], 0.0, atol=1e-15)


def test_small_roll_error_gives_the_pd_moment() -> None:
    """At R_d = I, a roll phi and rate p: e_R = (sin phi, 0, 0), M_x = -J k_R sin phi - J k_W p
    (eq. 13 with W x J W = 0 for a single-axis rate)."""
    st = _stepper()
    xh = np.zeros(NXH)
    xh[6] = 0.05
    xh[9] = 0.3
    st.update(0.0, xh, reference_row([0, 0, 0]))
    jx = 1.43e-5
    # thrust f = F_d . R e3 = m g cos(phi)
    assert st.u[0] == pytest.approx(0.03 * 9.81 * math.cos(0.05), rel=1e-9)
    assert st.u[1] == pytest.approx(-jx * 310 * math.sin(0.05) - jx * 57 * 0.3, rel=1e-9)


def test_tracks_a_circle_on_the_full_model() -> None:
    """Closed loop at 500 Hz on mfcbench's full Crazyflie model (motor lag 72 ms included):
    radius 0.5 m, period 4 s. Measured: 3-D error over the last 2 s
    0.024 m (a steady lag: the law has no integral action); bound 0.05 m."""
    af = mb.make_airframe("X4", "crazyflie")
    plant = Plant(af, model="full")
    p, rot = pack_plant(plant)
    ref = Trajectory3D(Circle([0, 0, 1], 0.5, 4.0, ramp_time=2.0), ConstantYaw(0.0))
    dt = 0.002
    t = np.arange(0, 6.0 + dt / 2, dt)
    r = ref.sample(t).as_array()
    x = initial_state(plant, position=r[0, 0:3])
    st = _stepper()
    scratch = [np.empty(x.size) for _ in range(5)]
    omega_s = np.empty(af.n_rotors)
    dist = np.zeros(ix.ND)
    errs = []
    for k in range(t.size - 1):
        qw, qx, qy, qz = x[ix.X_QUAT : ix.X_QUAT + 4]  # the plant's (w, x, y, z) quaternion
        state = {
            "position": x[ix.X_POS : ix.X_POS + 3],
            "velocity": x[ix.X_VEL : ix.X_VEL + 3],
            "quaternion": (qx, qy, qz, qw),
            "rates": x[ix.X_RATE : ix.X_RATE + 3],
        }
        cmd = st.update(t[k], state, r[k])
        rk4_step(x, dt, p, rot, cmd, dist, *scratch, omega_s)
        errs.append(np.linalg.norm(x[0:3] - r[k + 1, 0:3]))
    tail = np.asarray(errs[-1000:])
    assert np.all(np.isfinite(tail))
    rms = math.sqrt(np.mean(tail**2))
    assert rms < 0.05
