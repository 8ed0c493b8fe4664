"""Threads in one process: a run's numbers do not depend on the thread count, the chunking of
the batch or the other runs in it (each run seeds its own generator and resets its scratch)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from mfcbench import Effects, Plant, make_airframe
from mfcbench.disturbances import ConstantWind
from mfcbench.estimation.config import EstimatorConfig
from mfcbench.references import Circle, Trajectory3D, YawRate
from mfcbench.sensors.config import (
    BARO_PRESETS,
    HEADING_PRESETS,
    IMU_PRESETS,
    POSITION_PRESETS,
    SensorSuite,
)
from mfcbench.sim import batch_arrays, threaded_loop
from mfcbench.sim.batch import RunResult, RunSpec, simulate_runs

from .control_helpers import controller

MOCAP = SensorSuite(
    imu=IMU_PRESETS["adis16448"],
    position=POSITION_PRESETS["vicon"],
    heading=HEADING_PRESETS["mocap-yaw"],
)
GNSS = SensorSuite(  # 100 ms latency: longer delay lines than the motion capture's
    imu=IMU_PRESETS["icm42688"],
    position=POSITION_PRESETS["ublox-m8"],
    heading=HEADING_PRESETS["magnetometer"],
    baro=BARO_PRESETS["ms5611"],
)


def _specs() -> list[RunSpec]:
    ref = Trajectory3D(Circle((0, 0, 2), 1.5, 10.0, ramp_time=1.0), YawRate(0.2))
    dtc = 0.005
    t = np.arange(int(0.6 / dtc) + 1) * dtc
    dist = np.zeros((t.size, 9))
    dist[:, :3] = ConstantWind((2.0, 0.0, 0.0)).sample(
        t, np.random.default_rng(1), airspeed_m_s=2.0, altitude_m=2.0
    )
    x4 = Plant(make_airframe("X4"), effects=Effects())
    x6 = Plant(make_airframe("X6"), effects=Effects())
    noise = np.full(12, 1e-3)
    base = RunSpec(x4, controller("pid", dt_s=dtc), ref, duration_s=0.6, dist=dist, seed=3)
    ekf = EstimatorConfig(kind="ekf")
    return [
        replace(base, noise_std=noise),
        replace(base, controller=controller("smc_mfc", dt_s=dtc), sensors=MOCAP, estimation=ekf),
        replace(base, plant=x6, sensors=GNSS, estimation=EstimatorConfig(kind="complementary")),
        replace(base, sensors=MOCAP, estimation=EstimatorConfig(kind="complementary"), seed=5),
        replace(base, controller=controller("adrc", dt_s=dtc), compute_delay_s=0.002, seed=9),
        replace(base, sensors=GNSS, estimation=ekf, actuator_delay_s=0.003, seed=11),
    ]


def _same(a: list[RunResult], b: list[RunResult]) -> None:
    assert len(a) == len(b)
    for ra, rb in zip(a, b, strict=True):
        assert np.array_equal(ra.metrics, rb.metrics, equal_nan=True)
        assert np.array_equal(ra.history, rb.history, equal_nan=True)


def test_results_do_not_depend_on_threads_chunks_or_the_batch() -> None:
    specs = _specs()
    one = simulate_runs(specs, threads=1)
    assert all(np.isfinite(r.metrics).any() for r in one)
    assert len(threaded_loop._chunks(len(specs), 2)) > 2  # several chunks per thread
    for threads in (2, 3):
        _same(simulate_runs(specs, threads=threads), one)
    # other batches: a subset in another order, and each run alone
    order = [5, 3, 2, 0]
    _same(simulate_runs([specs[i] for i in order], threads=2), [one[i] for i in order])
    _same([simulate_runs([s], threads=1)[0] for s in specs], one)


def test_threads_must_be_a_positive_count() -> None:
    with pytest.raises(ValueError, match="threads"):
        simulate_runs(_specs()[:1], threads=0)


def _packed(specs: list[RunSpec]) -> tuple[object, ...]:
    """The loop's arguments simulate_runs packs for ``specs`` (no simulation)."""
    captured: list[tuple[object, ...]] = []
    simulate_runs(specs, threads=1, loop=lambda *a: captured.append(a))
    return captured[0]


def test_a_runs_packed_arrays_do_not_depend_on_the_other_runs() -> None:
    """simulate_runs packs what runs share (mixers, start state, sensing rows, step events)
    once per distinct object: each run's rows of every array equal those of the run packed
    beside one other run only (an X6, so that the rotor padding is the same)."""
    specs = _specs()
    base = specs[4]
    specs += [
        replace(base, fault_time_s=0.3, fault_effectiveness=(0.7, 1.0, 1.0, 1.0)),
        replace(base, fault_time_s=0.2, fault_effectiveness=(1.0, 0.5, 1.0, 1.0), seed=2),
        replace(base, seed=4),  # shares everything with specs[4] but the seed
        replace(base, reference=Trajectory3D(Circle((1, 0, 3), 1.0, 8.0), YawRate(0.5))),
    ]
    x6 = specs[2]
    whole = _packed(specs)
    for b, s in enumerate(specs):
        alone = _packed([s, x6])
        for k, (a, w) in enumerate(zip(alone[:25], whole[:25], strict=True)):
            if k == 13:  # the sampled references, by ref_id
                assert isinstance(a, np.ndarray) and isinstance(w, np.ndarray)
                assert np.array_equal(a[alone[14][0]], w[whole[14][b]])
            elif k != 14:
                assert isinstance(a, np.ndarray) and isinstance(w, np.ndarray)
                assert np.array_equal(a[0], w[b], equal_nan=True), (b, k)


def test_packing_kept_from_an_earlier_batch_equals_packing_anew() -> None:
    """What simulate_runs keeps across calls (each plant's packed arrays, the sampled
    reference) gives the arrays of a first call: the same runs packed with the caches empty,
    then again with them full, and beside a plant equal to one of them but another object."""
    specs = _specs()
    for cache in (batch_arrays._PACKED_PLANTS, batch_arrays._REFERENCE_SAMPLES):
        cache.values.clear()
    first = _packed(specs)
    assert batch_arrays._PACKED_PLANTS.values and batch_arrays._REFERENCE_SAMPLES.values
    again = _packed(specs)
    ref = Trajectory3D(Circle((0, 0, 2), 1.5, 10.0, ramp_time=1.0), YawRate(0.2))  # _specs'
    twin = replace(specs[0], plant=replace(specs[0].plant), reference=ref)
    beside = _packed([twin, *specs[1:]])
    for other in (again, beside):
        for k in range(25):
            if k == 13:  # the sampled references, by ref_id (the twin's is another object)
                for b in range(len(specs)):
                    a, w = first[13][first[14][b]], other[13][other[14][b]]  # type: ignore[index]
                    assert np.array_equal(a, w)
            elif k != 14:
                assert np.array_equal(first[k], other[k], equal_nan=True), k  # type: ignore[arg-type]
