"""Geometric tracking controller on SE(3): T. Lee, M. Leok, N. H. McClamroch, "Geometric
tracking control of a quadrotor UAV on SE(3)", IEEE CDC 2010, pp. 5420-5425.

Written in the Z-up Earth frame of mfcbench (the paper's e3 points down; every sign below is
the paper's with e3 -> -e3). With e_x = x - x_d, e_v = v - v_d (paper eqs. 6-7):

    F_d   = -k_x e_x - k_v e_v + m g e3 + m x_d''                    (eq. 11, force vector)
    f     = F_d . R e3                                               (eq. 12, thrust [N])
    b3d   = F_d / |F_d|, b2d = b3d x b1c / |b3d x b1c|, b1d = b2d x b3d, R_d = [b1d b2d b3d]
            with b1c = (cos psi_d, sin psi_d, 0)                     (Sec. III-A)
    e_R   = 1/2 vee(R_d^T R - R^T R_d), e_W = W - R^T R_d W_d         (eqs. 8-9)
    M     = -k_R e_R - k_W e_W + W x J W - J (hat(W) R^T R_d W_d - R^T R_d W_d')  (eq. 13)

The desired body rates W_d come from the reference jerk by differential flatness
(Mellinger and Kumar, ICRA 2011, Sec. III: h_W = m / |F_d| (j - (b3d . j) b3d),
W_d = (-h_W . b2d, h_W . b1d, psi_d' e3 . b3d)); W_d' is their first difference over one
controller period (zero at the first sample); with ``rate_feedforward`` off (the default),
W_d = 0 and the law is RotorPy's SE3Control (rotorpy/controllers/quadrotor_control.py),
which it reproduces to rounding in RotorPy's own simulation (mfcbench's
tests/test_rotorpy_controllers.py). Gains are given per unit mass and inertia (k_x = m
position_gain, k_R = J attitude_gain), as in RotorPy's SE3Control, whose defaults they take.
The output is (f, M) = (u_z, u_phi, u_theta, u_psi): level "u" of mfcbench, which allocates
it to the rotors (eq. 18 of Bouzid et al.).

The gains may instead be given as bandwidths (``bandwidth_rad_s``: position, attitude (roll
and pitch), yaw [rad/s]), the terms of the built-in laws: each axis a double pole at -w of its
PD error dynamics, e'' + k_d e' + k e = 0 per unit mass or inertia, so k = w^2, k_d = 2 w
(position_gain, velocity_gain from the position bandwidth on x, y, z; attitude_gain,
rate_gain from the attitude bandwidth on roll and pitch and the yaw bandwidth on yaw). These
are the plug-in's tunable parameters (``tunable``: searched by ``mfcbench tune`` within the
bounds of the built-in laws' bandwidths, mfcbench.control.plugin.BANDWIDTH_BOUNDS_RAD_S), so
the SE(3) law is tuned on three numbers, as PID is.

Parameters vector (pack): 0:3 position_gain [1/s^2], 3:6 velocity_gain [1/s], 6:9
attitude_gain [1/s^2], 9:12 rate_gain [1/s], 12 rate_feedforward (0/1).
State vector: 0:3 W_d of the previous sample [rad/s], 3 started flag.
"""

from __future__ import annotations

import math
from typing import Annotated

import numba
import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema, model_validator

from mfcbench.control.plugin import (
    BANDWIDTH_BOUNDS_RAD_S,
    NOM_DT,
    NOM_G,
    NOM_IX,
    NOM_IY,
    NOM_IZ,
    NOM_MASS,
    NOM_THRUST_MAX,
    NOM_THRUST_MIN,
    ControllerPlugin,
    PluginContext,
    Tunable,
)

__all__ = ["SE3", "SE3Params", "pack", "se3_init", "se3_step"]


def _three(value: object) -> object:
    """A number stands for the same gain on the three axes."""
    if isinstance(value, int | float) and not isinstance(value, bool):
        return [value, value, value]
    return value


_POSITIVE = {"type": "number", "exclusiveMinimum": 0}
PositiveVec3 = Annotated[
    list[Annotated[float, Field(gt=0)]],
    Field(min_length=3, max_length=3),
    BeforeValidator(_three),
    WithJsonSchema(
        {"anyOf": [_POSITIVE, {"type": "array", "items": _POSITIVE, "minItems": 3, "maxItems": 3}]}
    ),
]


_GAINS = ("position_gain", "velocity_gain", "attitude_gain", "rate_gain")


class SE3Bandwidths(BaseModel):
    """Bandwidths [rad/s] of the double poles: k = w^2, k_d = 2 w per unit mass or inertia."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    position: float = Field(gt=0, description="x, y, z [rad/s]")
    attitude: float = Field(gt=0, description="roll and pitch [rad/s]")
    yaw: float = Field(gt=0, description="yaw [rad/s]")


class SE3Params(BaseModel):
    """Gains of the geometric controller, per unit mass (position) and inertia (attitude).
    Each is a number (the same on the three axes) or three values (x, y, z axes); or
    ``bandwidth_rad_s`` (position, attitude, yaw), which sets all four (k = w^2, k_d = 2 w)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    position_gain: PositiveVec3 = Field(
        default=[6.5, 6.5, 15.0], description="k_x / m [1/s^2] (RotorPy's kp_pos)"
    )
    velocity_gain: PositiveVec3 = Field(
        default=[4.0, 4.0, 9.0], description="k_v / m [1/s] (RotorPy's kd_pos)"
    )
    attitude_gain: PositiveVec3 = Field(
        default=[310.0, 310.0, 310.0], description="k_R / J [1/s^2] (RotorPy's kp_att)"
    )
    rate_gain: PositiveVec3 = Field(
        default=[57.0, 57.0, 57.0], description="k_W / J [1/s] (RotorPy's kd_att)"
    )
    rate_feedforward: bool = Field(
        default=False,
        description="desired body rates W_d from the reference jerk (flatness); off: W_d = 0, "
        "RotorPy's SE3Control",
    )
    bandwidth_rad_s: SE3Bandwidths | None = Field(
        default=None,
        description="the gains as double poles at -w (k = w^2, k_d = 2 w): position, attitude "
        "(roll, pitch), yaw [rad/s]; instead of the four gains",
    )

    @model_validator(mode="after")
    def _one_way(self) -> SE3Params:
        if self.bandwidth_rad_s is not None:
            both = [g for g in _GAINS if g in self.model_fields_set]
            if both:
                raise ValueError(
                    f"give either bandwidth_rad_s or the gains, not both (also {', '.join(both)})"
                )
        return self

    def gains(self) -> tuple[list[float], list[float], list[float], list[float]]:
        """(position_gain, velocity_gain, attitude_gain, rate_gain), from the bandwidths when
        given (k = w^2, k_d = 2 w)."""
        bw = self.bandwidth_rad_s
        if bw is None:
            return self.position_gain, self.velocity_gain, self.attitude_gain, self.rate_gain
        w_att = [bw.attitude, bw.attitude, bw.yaw]
        return (
            [bw.position**2] * 3,
            [2.0 * bw.position] * 3,
            [w * w for w in w_att],
            [2.0 * w for w in w_att],
        )


def pack(params: SE3Params, context: PluginContext) -> tuple[NDArray[np.float64], int]:
    """Parameter vector (13,) and state size 4 (see the module docstring)."""
    p = np.zeros(13)
    p[0:3], p[3:6], p[6:9], p[9:12] = params.gains()
    p[12] = 1.0 if params.rate_feedforward else 0.0
    return p, 4


@numba.njit(cache=True)
def se3_init(params, state, nominal):
    """Start with no desired rate history."""
    for i in range(state.shape[0]):
        state[i] = 0.0


@numba.njit(cache=True)
def _rotation(phi, theta, psi, r):
    """R = Rz(psi) Ry(theta) Rx(phi) (mfcbench eq. 1), into r (3, 3)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    r[0, 0] = cp * ct
    r[0, 1] = cp * st * sf - sp * cf
    r[0, 2] = cp * st * cf + sp * sf
    r[1, 0] = sp * ct
    r[1, 1] = sp * st * sf + cp * cf
    r[1, 2] = sp * st * cf - cp * sf
    r[2, 0] = -st
    r[2, 1] = ct * sf
    r[2, 2] = ct * cf


@numba.njit(cache=True)
def se3_step(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    """One sample of the controller: cmd = (f [N], M [N m]) from the estimate and reference."""
    m = nominal[NOM_MASS]
    g = nominal[NOM_G]
    dt = nominal[NOM_DT]
    jx, jy, jz = nominal[NOM_IX], nominal[NOM_IY], nominal[NOM_IZ]
    # ---- translational part: desired force vector (eq. 11) and thrust (eq. 12)
    f_d = np.empty(3)
    for k in range(3):
        ex = xhat[k] - ref_row[k]
        ev = xhat[3 + k] - ref_row[3 + k]
        f_d[k] = m * (-params[k] * ex - params[3 + k] * ev + ref_row[6 + k])
    f_d[2] += m * g
    r = np.empty((3, 3))
    _rotation(xhat[6], xhat[7], xhat[8], r)
    thrust = f_d[0] * r[0, 2] + f_d[1] * r[1, 2] + f_d[2] * r[2, 2]
    thrust = min(max(thrust, nominal[NOM_THRUST_MIN]), nominal[NOM_THRUST_MAX])
    # ---- desired attitude R_d = [b1d b2d b3d]
    norm_f = math.sqrt(f_d[0] ** 2 + f_d[1] ** 2 + f_d[2] ** 2)
    rd = np.empty((3, 3))
    for k in range(3):
        rd[k, 2] = f_d[k] / norm_f
    psi_d = ref_row[15]
    c1x, c1y = math.cos(psi_d), math.sin(psi_d)
    # b2d = b3d x b1c / |.|
    b2x = -rd[2, 2] * c1y
    b2y = rd[2, 2] * c1x
    b2z = rd[0, 2] * c1y - rd[1, 2] * c1x
    n2 = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
    rd[0, 1], rd[1, 1], rd[2, 1] = b2x / n2, b2y / n2, b2z / n2
    # b1d = b2d x b3d
    rd[0, 0] = rd[1, 1] * rd[2, 2] - rd[2, 1] * rd[1, 2]
    rd[1, 0] = rd[2, 1] * rd[0, 2] - rd[0, 1] * rd[2, 2]
    rd[2, 0] = rd[0, 1] * rd[1, 2] - rd[1, 1] * rd[0, 2]
    # ---- desired body rates W_d (flatness, Mellinger and Kumar 2011) and W_d'
    wd = np.zeros(3)
    if params[12] > 0.5:
        j = ref_row[9:12]
        jb3 = j[0] * rd[0, 2] + j[1] * rd[1, 2] + j[2] * rd[2, 2]
        h = np.empty(3)
        for k in range(3):
            h[k] = m / norm_f * (j[k] - jb3 * rd[k, 2])
        wd[0] = -(h[0] * rd[0, 1] + h[1] * rd[1, 1] + h[2] * rd[2, 1])
        wd[1] = h[0] * rd[0, 0] + h[1] * rd[1, 0] + h[2] * rd[2, 0]
    wd[2] = ref_row[16] * rd[2, 2]
    wd_dot = np.zeros(3)
    if state[3] > 0.5:
        for k in range(3):
            wd_dot[k] = (wd[k] - state[k]) / dt
    for k in range(3):
        state[k] = wd[k]
    state[3] = 1.0
    # ---- attitude errors (eqs. 8-9): e_R = 1/2 vee(R_d^T R - R^T R_d)
    e = np.empty((3, 3))  # R_d^T R
    for a in range(3):
        for b in range(3):
            e[a, b] = rd[0, a] * r[0, b] + rd[1, a] * r[1, b] + rd[2, a] * r[2, b]
    e_r0 = 0.5 * (e[2, 1] - e[1, 2])
    e_r1 = 0.5 * (e[0, 2] - e[2, 0])
    e_r2 = 0.5 * (e[1, 0] - e[0, 1])
    # R^T R_d = e^T: W_d and W_d' in the body frame
    wdb = np.empty(3)
    wddb = np.empty(3)
    for a in range(3):
        wdb[a] = e[0, a] * wd[0] + e[1, a] * wd[1] + e[2, a] * wd[2]
        wddb[a] = e[0, a] * wd_dot[0] + e[1, a] * wd_dot[1] + e[2, a] * wd_dot[2]
    w0, w1, w2 = xhat[9], xhat[10], xhat[11]
    e_w0, e_w1, e_w2 = w0 - wdb[0], w1 - wdb[1], w2 - wdb[2]
    # ---- moment (eq. 13): M = -k_R e_R - k_W e_W + W x J W - J (W x W_d^b - W_d'^b)
    jw0, jw1, jw2 = jx * w0, jy * w1, jz * w2
    cross0 = w1 * wdb[2] - w2 * wdb[1]
    cross1 = w2 * wdb[0] - w0 * wdb[2]
    cross2 = w0 * wdb[1] - w1 * wdb[0]
    cmd[0] = thrust
    cmd[1] = (
        -jx * params[6] * e_r0
        - jx * params[9] * e_w0
        + (w1 * jw2 - w2 * jw1)
        - jx * (cross0 - wddb[0])
    )
    cmd[2] = (
        -jy * params[7] * e_r1
        - jy * params[10] * e_w1
        + (w2 * jw0 - w0 * jw2)
        - jy * (cross1 - wddb[1])
    )
    cmd[3] = (
        -jz * params[8] * e_r2
        - jz * params[11] * e_w2
        + (w0 * jw1 - w1 * jw0)
        - jz * (cross2 - wddb[2])
    )
    return 0


SE3 = ControllerPlugin(
    name="se3",
    level="u",
    params=SE3Params,
    pack=pack,
    init=se3_init,
    step=se3_step,
    description="geometric tracking control on SE(3), thrust and moment",
    source="Lee, Leok, McClamroch, CDC 2010",
    # the search space of mfcbench tune: the bandwidths, within the built-in laws' bounds
    tunable=tuple(
        Tunable(f"bandwidth_rad_s.{group}", *BANDWIDTH_BOUNDS_RAD_S[group], description=text)
        for group, text in (
            ("position", "x, y, z double pole [rad/s]"),
            ("attitude", "roll, pitch double pole [rad/s]"),
            ("yaw", "yaw double pole [rad/s]"),
        )
    ),
)
