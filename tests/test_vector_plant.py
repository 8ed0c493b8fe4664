"""The vectorised batch kernel (mfcbench.dynamics.batch) against the scalar plant.

A mixed batch: X4, X6 and X8 (padded to 8 rotor slots), three parameter sets, effects on, off
and partly off, motor lag on and off, different initial states, commands and winds. The batch
must reproduce mfcbench.simulate vehicle by vehicle, and give the same bits whatever the batch
size, the vehicle's place in it and the number of threads.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mfcbench import Effects, Plant, initial_state, make_airframe, simulate, simulate_batch

DT = 1e-3
SUB = 4
K = 40  # command rows: 160 RK4 steps

SCRIPT = """
import json, sys
sys.path.insert(0, {tests!r})
from test_vector_plant import mixed_batch
from mfcbench import simulate_batch
plants, cmds, x0, wind = mixed_batch({n})
bt = simulate_batch(plants, cmds, {dt}, substeps={sub}, x0=x0, wind=wind)
print(json.dumps(bt.state.tolist()))
"""


def mixed_batch(n: int) -> tuple[list[Plant], list[np.ndarray], list[np.ndarray], np.ndarray]:
    """n vehicles cycling through layouts, parameter sets and effect switches."""
    kinds = [
        ("X4", "os4", Effects()),
        ("X6", "firefly", Effects(rotor_rolling_moment=True)),
        ("X8", "f450", Effects.none()),
        ("X4", "hummingbird", Effects(motor_dynamics=False, flapping=False)),
        ("X6", "os4", Effects(gyroscopic=False, frame_drag=False, hub_force=False)),
    ]
    rng = np.random.default_rng(7)
    plants, cmds, x0 = [], [], []
    wind = np.zeros((n, 3))
    for b in range(n):
        preset, params, eff = kinds[b % len(kinds)]
        af = make_airframe(preset, params)
        plant = Plant(af, effects=eff)
        w = af.hover_speed_rad_s()
        plants.append(plant)
        cmds.append(w * (1.0 + 0.05 * rng.standard_normal((K, af.n_rotors))))
        x0.append(
            initial_state(
                plant,
                velocity=rng.normal(0, 1, 3),
                euler=rng.normal(0, 0.3, 3),
                rates=rng.normal(0, 0.5, 3),
                rotor_speed=w * (1.0 + 0.02 * rng.standard_normal(af.n_rotors)),
            )
        )
        wind[b] = rng.normal(0, 3, 3)
    return plants, cmds, x0, wind


def test_batch_equals_scalar_plant() -> None:
    plants, cmds, x0, wind = mixed_batch(10)
    bt = simulate_batch(plants, cmds, DT, substeps=SUB, x0=x0, wind=wind)
    worst = 0.0
    for b, plant in enumerate(plants):
        tr = simulate(plant, cmds[b], DT, substeps=SUB, x0=x0[b], wind=wind[b])
        vb = bt.vehicle(b)
        assert vb.state.shape == tr.state.shape
        worst = max(worst, float(np.abs(vb.state - tr.state).max()))
        np.testing.assert_allclose(vb.euler, tr.euler, rtol=0, atol=1e-12)
        # padded slots stay at 0 rad/s
        assert np.all(bt.rotor_speed[b, :, plant.airframe.n_rotors :] == 0.0)
    assert worst <= 1e-12  # measured: 0 (the same operations in the same order)
    # the batch really flew: attitude and rotor speeds moved
    assert np.abs(bt.state[:, -1, 6:10] - bt.state[:, 0, 6:10]).max() > 1e-3


def test_bits_do_not_depend_on_batch_size_or_place() -> None:
    plants, cmds, x0, wind = mixed_batch(1000)
    big = simulate_batch(plants, cmds, DT, substeps=SUB, x0=x0, wind=wind).state
    for n in (1, 7):
        small = simulate_batch(
            plants[:n], cmds[:n], DT, substeps=SUB, x0=x0[:n], wind=wind[:n]
        ).state
        nx = small.shape[2]  # fewer rotor slots when the small batch has no X8
        assert np.array_equal(small, big[:n, :, :nx])
    # the same vehicle at another place in the batch (another block and lane)
    rev = simulate_batch(plants[::-1], cmds[::-1], DT, substeps=SUB, x0=x0[::-1], wind=wind[::-1])
    assert np.array_equal(rev.state[::-1], big)


def test_bits_do_not_depend_on_thread_count() -> None:
    """One thread, two and three in this process (other cuts of the blocks among threads),
    and a fresh process whose numba setting is two threads (the default thread count)."""
    plants, cmds, x0, wind = mixed_batch(200)
    one = simulate_batch(plants, cmds, DT, substeps=SUB, x0=x0, wind=wind, threads=1).state
    for threads in (2, 3):
        many = simulate_batch(plants, cmds, DT, substeps=SUB, x0=x0, wind=wind, threads=threads)
        assert np.array_equal(many.state, one), threads
    env = dict(os.environ, NUMBA_NUM_THREADS="2")
    code = SCRIPT.format(tests=str(Path(__file__).parent), n=200, dt=DT, sub=SUB)
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert np.array_equal(np.array(json.loads(res.stdout)), one)


def test_compiled_equals_pure_python() -> None:
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    code = SCRIPT.format(tests=str(Path(__file__).parent), n=3, dt=DT, sub=2).replace(
        "mixed_batch(3)", "mixed_batch(3); cmds = [c[:3] for c in cmds]"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    plants, cmds, x0, wind = mixed_batch(3)
    jit = simulate_batch(plants, [c[:3] for c in cmds], DT, substeps=2, x0=x0, wind=wind)
    np.testing.assert_allclose(np.array(json.loads(res.stdout)), jit.state, rtol=0, atol=1e-12)


def test_bad_input_is_refused() -> None:
    af = make_airframe("X4", "os4")
    w = np.full((5, 4), af.hover_speed_rad_s())
    with pytest.raises(ValueError, match="full model with rotor-speed inputs"):
        simulate_batch([Plant(af, model="simplified")], [w], DT)
    with pytest.raises(ValueError, match=r"commands\[0\] must have shape"):
        simulate_batch([Plant(af)], [w[:, :3]], DT)
    with pytest.raises(ValueError, match="wind must have shape"):
        simulate_batch([Plant(af)], [w], DT, wind=np.zeros((2, 3)))
