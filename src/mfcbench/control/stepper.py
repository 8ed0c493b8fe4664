"""Controllers as steppers: fly any mfcbench controller in another simulator.

:class:`ControllerStepper` is built from the same configuration as a study's controller
(a :class:`~mfcbench.control.config.ControllerConfig` or a plug-in's
:class:`~mfcbench.control.plugin_config.PluginControllerConfig`) and the nominal airframe.
Call :meth:`ControllerStepper.update` once per controller period (``stepper.dt_s``) with the
time, the vehicle state and the reference; it returns rotor speed commands [rad/s] in the
airframe's rotor order. It calls the same compiled kernels as the closed loop's controller and
allocation stages (not a re-implementation), with the ideal estimate xhat built from the state
you pass (what you pass is what the controller knows).

State: position [m] and velocity [m/s] in an Earth frame with Z up, attitude as Euler angles
(phi, theta, psi) [rad] of R = Rz(psi) Ry(theta) Rx(phi) or as a unit quaternion (x, y, z, w)
of the body-to-Earth rotation, body rates (p, q, r) [rad/s].
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._jit import kernel
from ..airframe.allocation import Mixer, allocation_stage
from ..airframe.geometry import Airframe
from ..references.base import (
    NREF,
    REF_ACC,
    REF_JERK,
    REF_POS,
    REF_SNAP,
    REF_VEL,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
)
from ..sim.contracts import LEVEL_THRUST_ATTITUDE, NDIAG, NT, NTM, NXH, T_EUL, XH_EUL
from .cascade import attitude_stage, built_in_command, cascade_init
from .config import ControllerConfig, pack_controller
from .layout import NCS
from .plugin import NOM_DT
from .plugin_config import PluginControllerConfig
from .plugin_stage import STATUS_OK, plugin_controller
from .registry import PluginError, capture_unraisable

__all__ = [
    "ControllerStepper",
    "euler_from_quaternion",
    "reference_row",
    "xhat_from_state",
]

GRAVITY_M_S2 = 9.81


def euler_from_quaternion(q_xyzw: ArrayLike) -> tuple[float, float, float]:
    """(phi, theta, psi) [rad] of R = Rz(psi) Ry(theta) Rx(phi) from a unit quaternion
    (x, y, z, w) of the body-to-Earth rotation (Hamilton convention, as scipy and RotorPy)."""
    x, y, z, w = (float(v) for v in np.asarray(q_xyzw, dtype=float))
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    r10 = 2.0 * (x * y + w * z)
    r00 = 1.0 - 2.0 * (y * y + z * z)
    return math.atan2(r21, r22), -math.asin(max(-1.0, min(1.0, r20))), math.atan2(r10, r00)


def xhat_from_state(
    position: ArrayLike,
    velocity: ArrayLike,
    rates: ArrayLike,
    *,
    euler: ArrayLike | None = None,
    quaternion: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """The controller's estimate (NXH,) from a state: Euler rates by eq. (3)."""
    if (euler is None) == (quaternion is None):
        raise ValueError("give the attitude as exactly one of euler or quaternion")
    phi, theta, psi = (
        tuple(float(v) for v in np.asarray(euler, float))
        if euler is not None
        else euler_from_quaternion(quaternion)  # type: ignore[arg-type]
    )
    p, q, r = (float(v) for v in np.asarray(rates, float))
    xh = np.zeros(NXH)
    xh[0:3] = np.asarray(position, float)
    xh[3:6] = np.asarray(velocity, float)
    xh[6:9] = (phi, theta, psi)
    xh[9:12] = (p, q, r)
    sph, cph, tth, cth = math.sin(phi), math.cos(phi), math.tan(theta), math.cos(theta)
    xh[12] = p + sph * tth * q + cph * tth * r
    xh[13] = cph * q - sph * r
    xh[14] = (sph * q + cph * r) / cth
    return xh


def reference_row(
    position: ArrayLike,
    velocity: ArrayLike = (0.0, 0.0, 0.0),
    acceleration: ArrayLike = (0.0, 0.0, 0.0),
    jerk: ArrayLike = (0.0, 0.0, 0.0),
    snap: ArrayLike = (0.0, 0.0, 0.0),
    yaw: float = 0.0,
    yaw_rate: float = 0.0,
    yaw_acc: float = 0.0,
) -> NDArray[np.float64]:
    """A reference row (NREF,) in the layout of mfcbench.references.base (SI, Z up)."""
    row = np.zeros(NREF)
    row[REF_POS : REF_POS + 3] = np.asarray(position, float)
    row[REF_VEL : REF_VEL + 3] = np.asarray(velocity, float)
    row[REF_ACC : REF_ACC + 3] = np.asarray(acceleration, float)
    row[REF_JERK : REF_JERK + 3] = np.asarray(jerk, float)
    row[REF_SNAP : REF_SNAP + 3] = np.asarray(snap, float)
    row[REF_YAW] = yaw
    row[REF_YAW_RATE] = yaw_rate
    row[REF_YAW_ACC] = yaw_acc
    return row


@kernel
def plugin_update(
    step_fn,
    level,
    t,
    xhat,
    ref,
    nominal,
    params,
    state,
    u_applied,
    cmd,
    ncmd,
    g,
    ob,
    alg_w,
    j,
    cs,
    cx,
    buf_y,
    buf_v,
    buf_vd,
    est,
    diag,
    trig_memo,
    pinv,
    null,
    null3,
    theta,
    lo,
    hi,
    work,
    omega,
):
    """One sample of a plug-in: the loop's plug-in controller stage, the shipped inner loop for
    level thrust_attitude, then the allocation stage. Returns the plug-in's status."""
    status = plugin_controller(
        step_fn, t, xhat, ref[0], nominal, params, state, u_applied, cmd, ncmd
    )
    if status != STATUS_OK:
        return status
    if level == LEVEL_THRUST_ATTITUDE:
        level = attitude_stage(
            j,
            xhat,
            ref,
            0,
            g,
            ob,
            alg_w,
            nominal[NOM_DT],
            u_applied,
            cs,
            cx,
            buf_y,
            buf_v,
            buf_vd,
            est,
            cmd,
            diag,
            trig_memo,
        )
    allocation_stage(level, cmd, pinv, null, null3, theta, lo, hi, work, omega, u_applied)
    return STATUS_OK


@kernel
def cascade_update(
    j,
    xhat,
    ref,
    g,
    ob,
    alg_w,
    dtc,
    u_applied,
    cs,
    cx,
    buf_y,
    buf_v,
    buf_vd,
    est,
    cmd,
    diag,
    trig_memo,
    pinv,
    null,
    null3,
    theta,
    lo,
    hi,
    work,
    omega,
):
    """One sample of a built-in law: the loop's cascade stage (and inner loop), then the
    allocation stage."""
    level = built_in_command(
        j, xhat, ref, 0, g, ob, alg_w, dtc, u_applied, cs, cx, buf_y, buf_v, buf_vd, est, cmd, diag,
        trig_memo,
    )  # fmt: skip
    allocation_stage(level, cmd, pinv, null, null3, theta, lo, hi, work, omega, u_applied)
    return STATUS_OK


class ControllerStepper:
    """One controller, stepped from outside (see the module docstring).

    ``config``: the controller variant (built-in or plug-in); ``airframe``: the nominal
    airframe it believes (its rotor order is the order of the commands); ``gravity`` [m/s^2].
    ``dt_s`` is the period at which :meth:`update` must be called; ``u`` holds (u_z, u_phi,
    u_theta, u_psi) the last command delivers (Theta omega^2, eq. 18)."""

    def __init__(
        self,
        config: ControllerConfig | PluginControllerConfig,
        airframe: Airframe,
        *,
        gravity: float = GRAVITY_M_S2,
    ) -> None:
        if isinstance(config, ControllerConfig) and config.differentiator == "exact":
            raise ValueError(
                f"controller {config.name!r}: the exact differentiator needs the simulator's "
                "true accelerations; use algebraic or finite_difference"
            )
        self.config = config
        self.airframe = airframe
        self.gravity = gravity
        self.dt_s = config.dt_s
        self.mixer = Mixer(airframe)
        n = airframe.n_rotors
        self._max_thrust = float(np.sum(self.mixer.theta[0]) * airframe.omega_max_rad_s**2)
        k = max(self.mixer.null3.shape[1], self.mixer.null.shape[1], 1)
        self._null = np.zeros((n, k))
        self._null[:, : self.mixer.null.shape[1]] = self.mixer.null
        self._null3 = np.zeros((n, k))
        self._null3[:, : self.mixer.null3.shape[1]] = self.mixer.null3
        self._pinv = np.ascontiguousarray(self.mixer.pinv)
        self._theta = np.ascontiguousarray(self.mixer.theta)
        self._lo = np.ascontiguousarray(self.mixer.sigma_lo)
        self._hi = np.ascontiguousarray(self.mixer.sigma_hi)
        self._work = np.empty((4, n))
        self._cmd = np.zeros(max(n, 4))
        self._diag = np.zeros(NDIAG)
        self._est = np.zeros(3)
        self._trig_memo = np.full(NTM, np.nan)
        cascade = config.inner_config() if isinstance(config, PluginControllerConfig) else config
        window = max(cascade.window, 3)
        self._g, self._ob, self._alg = pack_controller(
            cascade,
            self.dt_s,
            airframe.mass_kg,
            airframe.inertia_kgm2,
            gravity,
            self._max_thrust,
            window,
            motor_tau_s=airframe.motor_time_constant_s,
        )
        self._cs = np.zeros((6, NCS))
        self._cx = np.zeros(1)
        self._buf_y = np.zeros((6, window))
        self._buf_v = np.zeros((6, window))
        self._buf_vd = np.zeros((6, window))
        self.omega = np.zeros(n)
        self.u = np.zeros(4)
        self.reset()

    def reset(self) -> None:
        """Back to the state at the start of a run (the vehicle held in hover before t = 0)."""
        self._j = 0
        self._trig_memo[:] = np.nan
        self.u = np.zeros(4)
        self.u[0] = self.airframe.mass_kg * self.gravity
        if isinstance(self.config, PluginControllerConfig):
            packed = self.config.pack(
                self.dt_s, self.airframe, self.mixer, self.gravity, self._max_thrust
            )
            self._packed = packed
            self._params = packed.params if packed.params.size else np.zeros(1)
            self._state = packed.state0.copy()

    def update(
        self, t: float, state: Mapping[str, Any] | NDArray[np.float64], reference: Any
    ) -> NDArray[np.float64]:
        """Rotor speed commands [rad/s] (n_rotors,) for this controller period.

        ``state``: an xhat vector (NXH,) or a mapping with ``position``, ``velocity``,
        ``rates`` and ``euler`` or ``quaternion`` (x, y, z, w); ``reference``: a reference
        row (NREF,) (:func:`reference_row`) or a mapping of its keyword arguments."""
        xh = _as_xhat(state)
        ref = _as_reference(reference).reshape(1, NREF)
        if self._j == 0:
            truth0 = np.zeros(NT)
            truth0[T_EUL : T_EUL + 3] = xh[XH_EUL : XH_EUL + 3]
            cascade_init(
                truth0,
                self.u[0],
                self._ob,
                self._cs,
                self._cx,
                self._buf_y,
                self._buf_v,
                self._buf_vd,
            )
        if isinstance(self.config, ControllerConfig):
            cascade_update(
                self._j,
                xh,
                ref,
                self._g,
                self._ob,
                self._alg,
                self.dt_s,
                self.u,
                self._cs,
                self._cx,
                self._buf_y,
                self._buf_v,
                self._buf_vd,
                self._est,
                self._cmd,
                self._diag,
                self._trig_memo,
                self._pinv,
                self._null,
                self._null3,
                self._theta,
                self._lo,
                self._hi,
                self._work,
                self.omega,
            )
            self._j += 1
            return self.omega.copy()
        p = self._packed
        with capture_unraisable() as caught:
            status = plugin_update(
                p.compiled.step,
                p.level,
                float(t),
                xh,
                ref,
                p.nominal,
                self._params,
                self._state,
                self.u,
                self._cmd,
                p.ncmd,
                self._g,
                self._ob,
                self._alg,
                self._j,
                self._cs,
                self._cx,
                self._buf_y,
                self._buf_v,
                self._buf_vd,
                self._est,
                self._diag,
                self._trig_memo,
                self._pinv,
                self._null,
                self._null3,
                self._theta,
                self._lo,
                self._hi,
                self._work,
                self.omega,
            )
        if status != STATUS_OK:
            why = f"raised {caught[0]}" if caught else _status_text(status)
            raise PluginError(f"plug-in {p.compiled.name!r} at t = {t:g} s: step {why}")
        self._j += 1
        return self.omega.copy()


def _status_text(status: int) -> str:
    from .plugin_stage import STATUS_BAD_CMD

    if status == STATUS_BAD_CMD:
        return "left NaN, infinity or an unwritten entry in cmd"
    return f"returned status {status}"


def _as_xhat(state: Mapping[str, Any] | NDArray[np.float64]) -> NDArray[np.float64]:
    if isinstance(state, Mapping):
        return xhat_from_state(
            state["position"],
            state["velocity"],
            state["rates"],
            euler=state.get("euler"),
            quaternion=state.get("quaternion"),
        )
    xh = np.ascontiguousarray(np.asarray(state, dtype=np.float64))
    if xh.shape != (NXH,):
        raise ValueError(f"state vector must have shape ({NXH},), got {xh.shape}")
    return xh


def _as_reference(reference: Any) -> NDArray[np.float64]:
    if isinstance(reference, Mapping):
        return reference_row(**reference)
    row = np.ascontiguousarray(np.asarray(reference, dtype=np.float64))
    if row.shape != (NREF,):
        raise ValueError(f"reference row must have shape ({NREF},), got {row.shape}")
    return row
