"""RotorPy's Crazyflie, stepped as RotorPy users do (Multirotor.step, default integrator,
aero=True, motor speed commands at 500 Hz): its steps/s on this machine, measured in the same
run as mfcbench's figures for the ratio. None when rotorpy is not installed.

:func:`steps_per_s` times the vehicle step alone (the ratios' denominator, for the open and the
closed loop alike); :func:`closed_loop_steps_per_s` adds RotorPy's own controller and reference
(SE3Control and a circle, updated every step), for context: what a RotorPy user's closed loop
costs per step."""

from __future__ import annotations

import copy
import time
from typing import Any

import numpy as np


def _vehicle() -> tuple[Any, dict[str, Any], float] | None:
    """RotorPy's Crazyflie with aerodynamics, its parameters and hover rotor speed [rad/s]."""
    try:
        from rotorpy.vehicles.crazyflie_params import quad_params
        from rotorpy.vehicles.multirotor import Multirotor
    except ImportError:
        return None
    q = copy.deepcopy(quad_params)
    vehicle = Multirotor(q, aero=True, control_abstraction="cmd_motor_speeds")
    return vehicle, q, float(np.sqrt(q["mass"] * 9.81 / (4 * q["k_eta"])))


def _state(hover: float) -> dict[str, Any]:
    return {
        "x": np.zeros(3),
        "v": np.array([0.5, 0.0, 0.0]),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.array([1.0, 0.0, 0.0]),
        "rotor_speeds": np.full(4, hover),
    }


def steps_per_s(steps: int = 300, dt: float = 0.002) -> float | None:
    """Vehicle steps per second of CPU time, motor speeds held at 1.01 x hover."""
    made = _vehicle()
    if made is None:
        return None
    vehicle, _, hover = made
    state = _state(hover)
    cmd = {"cmd_motor_speeds": np.full(4, hover * 1.01)}
    for _ in range(10):
        state = vehicle.step(state, cmd, dt)
    c0 = time.process_time()
    for _ in range(steps):
        state = vehicle.step(state, cmd, dt)
    return steps / (time.process_time() - c0)


def closed_loop_steps_per_s(steps: int = 300, dt: float = 0.002) -> float | None:
    """Closed-loop steps per second of CPU time: RotorPy's SE3Control on a circle (0.5 m radius,
    8 s period, 1 m high), controller and reference updated at every 500 Hz vehicle step."""
    made = _vehicle()
    if made is None:
        return None
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj

    vehicle, q, hover = made
    control = SE3Control(q)
    circle = ThreeDCircularTraj(
        center=np.array([0.0, 0.0, 1.0]),
        radius=np.array([0.5, 0.5, 0.0]),
        freq=np.array([1 / 8.0, 1 / 8.0, 0.0]),
    )
    state = _state(hover)

    def step(k: int, state: dict[str, Any]) -> dict[str, Any]:
        t = k * dt
        cmd = control.update(t, state, circle.update(t))
        return vehicle.step(state, cmd, dt)  # type: ignore[no-any-return]

    for k in range(10):
        state = step(k, state)
    c0 = time.process_time()
    for k in range(10, 10 + steps):
        state = step(k, state)
    return steps / (time.process_time() - c0)


if __name__ == "__main__":
    print(steps_per_s(), closed_loop_steps_per_s())
