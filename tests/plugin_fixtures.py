"""Plug-ins for the tests: one that works and one per way of being wrong (imported by
``tests.plugin_fixtures:NAME`` entries)."""

from __future__ import annotations

import numba
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from mfcbench.control.plugin import ControllerPlugin, Tunable


class HoverParams(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kp: float = Field(default=4.0, gt=0, description="altitude gain [1/s^2]")
    kd: float = Field(default=4.0, gt=0, description="altitude damping [1/s]")
    fail_after_s: float = Field(default=1e9, description="misbehave from this time on [s]")


def pack(params: HoverParams, context: object) -> tuple[np.ndarray, int]:
    return np.array([params.kp, params.kd, params.fail_after_s]), 1


def init(params, state, nominal):
    state[0] = 0.0


@numba.njit(cache=True)
def step_pd(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    """Altitude PD with gravity feed-forward at level u, attitude held level by a PD on the
    angles (gains from the same params): enough to hover."""
    m = nominal[0]
    cmd[0] = m * (nominal[4] + params[0] * (ref_row[2] - xhat[2]) - params[1] * xhat[5])
    for k in range(3):
        j = nominal[1 + k]
        cmd[1 + k] = -j * (100.0 * xhat[6 + k] + 20.0 * xhat[9 + k])
    state[0] += 1.0
    return 0


def step_raises(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    if t >= params[2]:
        raise ValueError("gain schedule exhausted")
    return step_pd(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd)


def step_nan(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    status = step_pd(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd)
    if t >= params[2]:
        cmd[2] = np.sqrt(-1.0 - t)
    return status


def step_status(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    status = step_pd(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd)
    return 7 if t >= params[2] else status


def step_three_args(t, xhat, cmd):
    return 0


def step_bad_types(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    cmd[0] = xhat.no_such_attribute
    return 0


def step_no_status(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    cmd[0] = 1.0


def _make(name: str, step: object) -> ControllerPlugin:
    return ControllerPlugin(name, "u", HoverParams, pack, init, step, description=name)


PD = _make("pd", step_pd)
RAISES = _make("raises", step_raises)
NAN = _make("nan", step_nan)
STATUS = _make("status", step_status)
THREE_ARGS = _make("three_args", step_three_args)
BAD_TYPES = _make("bad_types", step_bad_types)
NO_STATUS = _make("no_status", step_no_status)
NOT_A_PLUGIN = 42
# a declared search space with a log axis reaching below zero (refused when loaded)
BAD_TUNABLE = ControllerPlugin(
    "bad_tunable", "u", HoverParams, pack, init, step_pd, tunable=(Tunable("kp", -1.0, 10.0),)
)


@numba.njit(cache=True)
def step_thrust_attitude(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    """Altitude PD for the thrust, level attitude with the reference yaw (level
    thrust_attitude: the shipped inner loop does the rest)."""
    m = nominal[0]
    cmd[0] = m * (nominal[4] + params[0] * (ref_row[2] - xhat[2]) - params[1] * xhat[5])
    cmd[1] = 0.0
    cmd[2] = 0.0
    cmd[3] = ref_row[15]
    return 0


@numba.njit(cache=True)
def step_rotor_speeds(t, xhat, ref_row, nominal, params, state, u_applied_prev, cmd):
    """Every rotor at the hover speed sqrt(m g / (n b)) (level rotor_speeds)."""
    n = int(nominal[9])
    w = np.sqrt(nominal[0] * nominal[4] / (n * nominal[12]))
    for i in range(n):
        cmd[i] = w
    return 0


THRUST_ATTITUDE = ControllerPlugin(
    "thrust_attitude", "thrust_attitude", HoverParams, pack, init, step_thrust_attitude
)
ROTOR_SPEEDS = ControllerPlugin(
    "rotor_speeds", "rotor_speeds", HoverParams, pack, init, step_rotor_speeds
)
