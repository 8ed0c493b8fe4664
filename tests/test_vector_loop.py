"""The vectorised closed loop (mfcbench.sim.vector_loop) against the staged loop: the same runs
give the same metrics and histories bit for bit, whatever the batch size and the lane a run
takes in its block; runs it does not take are refused with the reason or sent to the staged
loop."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from mfcbench import Effects, Plant, make_airframe
from mfcbench.estimation.config import EstimatorConfig
from mfcbench.metrics import (
    EST_CHANNELS,
    M_DIVERGED,
    M_DIVERGED_AT,
    M_EST,
    M_HAS_STEP,
    M_SAT_FRACTION,
    M_SS_DURATION,
    N_TRACK,
)
from mfcbench.references import Circle, SmoothStep, Trajectory3D, YawRate
from mfcbench.sensors.config import (
    BARO_PRESETS,
    HEADING_PRESETS,
    IMU_PRESETS,
    POSITION_PRESETS,
    SensorSuite,
)
from mfcbench.sim import batch as sb
from mfcbench.sim import threaded_loop
from mfcbench.sim.batch import RunResult, RunSpec, simulate_runs
from mfcbench.sim.layout import VECTOR_BLOCK, route_runs, vector_blocks
from mfcbench.sim.vector_loop import simulate_runs_vector, vector_loop, vector_support

from .control_helpers import controller

PLANT = Plant(make_airframe("X4"), effects=Effects())
REF = Trajectory3D(Circle((0, 0, 2), 1.0, 6.0, ramp_time=0.5), YawRate(0.3))
DURATION = 0.6


def _wind(speed: float, k: int) -> np.ndarray:
    d = np.zeros((k, 9))
    d[:, 0] = speed
    d[:, 1] = -0.5 * speed
    return d


def _specs() -> list[RunSpec]:
    """PID and SMC-MFC on the healthy X4, wind off and a constant wind; one SMC-MFC run with a
    rotor losing 30 % at 0.3 s (re-allocated), one with an actuator delay, and one PID run on a
    fast 3 m step (the allocation saturates: the full allocation after the unsaturated fast
    path; step-response metrics; a steady-state window from 0.4 s)."""
    out = []
    for kind in ("pid", "smc_mfc"):
        cfg = controller(kind)
        k = round(DURATION / cfg.dt_s) + 1
        for wind in (0.0, 3.0):
            out.append(RunSpec(PLANT, cfg, REF, duration_s=DURATION, dist=_wind(wind, k)))
    base = out[-1]
    out.append(
        dataclasses.replace(base, fault_time_s=0.3, fault_effectiveness=(0.7, 1.0, 1.0, 1.0))
    )
    out.append(dataclasses.replace(base, actuator_delay_s=0.002))
    step = Trajectory3D(SmoothStep((0, 0, 2), (3, -2, 4), 0.05, 0.25), YawRate(0.3))
    pid = out[0]
    out.append(dataclasses.replace(pid, reference=step, steady_state_from_s=0.4))
    return out


def _same(a: RunResult, b: RunResult) -> bool:
    return np.array_equal(a.metrics, b.metrics, equal_nan=True) and np.array_equal(
        a.history, b.history, equal_nan=True
    )


@pytest.fixture(scope="module")
def staged() -> list[RunResult]:
    return simulate_runs(_specs())


def test_equals_the_staged_loop_bit_for_bit(staged: list[RunResult]) -> None:
    specs = _specs()
    assert all(vector_support(s) is None for s in specs)
    vec = simulate_runs_vector(specs, fallback=False)
    for s, a, b in zip(specs, staged, vec, strict=True):
        assert a.metrics[M_DIVERGED] == 0.0
        assert _same(a, b), (s.controller.kind, s.fault_time_s, s.actuator_delay_s)
        # ideal sensing without noise: the estimate is the true state, every error exactly 0
        assert np.all(a.metrics[M_EST : M_EST + len(EST_CHANNELS) * N_TRACK] == 0.0)
    # the step run exercises the saturated allocation, step events and the window
    last = staged[-1].metrics
    assert 0.0 < last[M_SAT_FRACTION] < 1.0
    assert last[M_HAS_STEP] == 1.0 and last[M_SS_DURATION] > 0.0


def test_results_do_not_depend_on_batch_size_or_lane(staged: list[RunResult]) -> None:
    """A run alone (a block of one lane), and at lanes 0, 15, 16, 19 and 21 of a batch of 22
    whose other runs differ (blocks of 4, the last part-filled), on 1 to 3 threads."""
    specs = _specs()
    one = simulate_runs_vector([specs[3]], fallback=False)[0]
    assert _same(one, staged[3])
    batch = [specs[i % len(specs)] for i in range(22)]
    lanes = (0, 15, 16, 19, 21)
    for lane in lanes:
        batch[lane] = specs[3]
    # one chunk: 6 blocks of 4, the last part-filled (vector_blocks)
    res = simulate_runs_vector(batch, fallback=False, threads=1)
    for lane in lanes:
        assert _same(res[lane], staged[3]), lane
    assert _same(res[1], staged[1])
    # chunks of whole blocks on two and three threads (other chunks, other lanes)
    for threads in (2, 3):
        res = simulate_runs_vector(batch, fallback=False, threads=threads)
        for lane in lanes:
            assert _same(res[lane], staged[3]), (threads, lane)
    batch = batch[:20]
    # the kernel called on the packed batch, in blocks of one lane (the kernel of a lone run
    # under layout="vector", compiled above: other block sizes are other kernels to compile)
    packed: list[tuple[object, ...]] = []
    simulate_runs(batch, threads=1, loop=lambda *a: packed.append(a))
    vector_loop(*packed[0], threads=1, block=1)
    metrics, hist = packed[0][23], packed[0][24]
    for lane in (0, 15, 16, 19):
        assert np.array_equal(metrics[lane], staged[3].metrics, equal_nan=True), lane
        rows, cols = staged[3].history.shape
        assert np.array_equal(hist[lane, :rows, :cols], staged[3].history, equal_nan=True)


def test_diverging_runs_equal_the_staged_loop_and_leave_their_block_alone(
    staged: list[RunResult],
) -> None:
    """Runs that diverge (their tilt or position error past the run's limits) at different
    steps, in one block with runs that do not: the diverged runs' metrics (their time, the
    metrics up to it) and histories (NaN after it) equal the staged loop's bit for bit, and
    their neighbours' equal the same runs flown alone."""
    specs = _specs()
    tilt = dataclasses.replace(specs[1], divergence_angle_rad=0.01)  # PID in wind: early
    drift = dataclasses.replace(specs[3], divergence_position_m=0.02)  # SMC-MFC in wind: later
    batch = [tilt, specs[1], drift, specs[3], tilt, specs[0]]
    vec = simulate_runs_vector(batch, fallback=False, threads=1)
    ref = simulate_runs([tilt, drift], layout="staged")
    at = [r.metrics[M_DIVERGED_AT] for r in ref]
    assert all(r.metrics[M_DIVERGED] == 1.0 for r in ref)
    assert 0.0 < at[0] < at[1] < DURATION  # at two different steps
    for lane, r in ((0, ref[0]), (2, ref[1]), (4, ref[0])):
        assert _same(vec[lane], r), lane
        assert np.isnan(vec[lane].history[-1, 1])  # rows after the divergence
    for lane, i in ((1, 1), (3, 3), (5, 0)):
        assert vec[lane].metrics[M_DIVERGED] == 0.0
        assert _same(vec[lane], staged[i]), lane


def test_noisy_runs_draw_their_own_sequence_in_any_lane() -> None:
    """Ideal-measurement noise: each lane draws from its own generator seeded with its run's
    seed, so a noisy run gives the staged loop's numbers whichever runs share its block (here
    17 runs with different seeds in blocks of 16 and 1, on one thread and on two)."""
    base = _specs()[1]
    noisy = [
        dataclasses.replace(base, noise_std=np.full(12, 0.002), seed=100 + i) for i in range(17)
    ]
    assert all(vector_support(s) is None for s in noisy)
    staged_noisy = simulate_runs(noisy, threads=1)
    assert not np.array_equal(staged_noisy[0].history, staged_noisy[1].history)
    for threads in (1, 2):
        vec = simulate_runs_vector(noisy, fallback=False, threads=threads)
        for i, (a, b) in enumerate(zip(staged_noisy, vec, strict=True)):
            assert _same(a, b), (threads, i)


MOCAP = SensorSuite(
    imu=IMU_PRESETS["adis16448"],
    position=POSITION_PRESETS["vicon"],
    heading=HEADING_PRESETS["mocap-yaw"],
)
# a slow position fix with a long latency, a magnetometer and a barometer; the IMU at 500 Hz
GNSS = SensorSuite(
    imu=dataclasses.replace(IMU_PRESETS["icm42688"], rate_hz=500.0),
    position=POSITION_PRESETS["ublox-m8"],
    heading=HEADING_PRESETS["magnetometer"],
    baro=BARO_PRESETS["ms5611"],
)
NO_MOTOR = Plant(make_airframe("X4"), effects=Effects(motor_dynamics=False))


def _sensing_specs() -> list[RunSpec]:
    """Realistic sensing with both filters: motion capture and GNSS-like sensors (the IMU at the
    simulation rate and at half of it), a rotor fault, an actuator and a compute delay, a
    vehicle without motor lag (the rotor command enters the accelerations directly), each run
    with its own seed; then ideal sensing with the exact (oracle) differentiator and with a
    compute delay."""
    base = _specs()
    ekf = EstimatorConfig(kind="ekf")
    comp = EstimatorConfig(kind="complementary")
    mfc = base[3]
    exact = dataclasses.replace(mfc.controller, differentiator="exact")
    return [
        dataclasses.replace(base[1], sensors=MOCAP, estimation=ekf, seed=1),
        dataclasses.replace(mfc, sensors=MOCAP, estimation=comp, seed=2),
        dataclasses.replace(base[2], sensors=GNSS, estimation=ekf, seed=3),
        dataclasses.replace(base[4], sensors=MOCAP, estimation=ekf, seed=4),
        dataclasses.replace(base[5], sensors=GNSS, estimation=comp, seed=5),
        dataclasses.replace(base[0], sensors=MOCAP, estimation=ekf, compute_delay_s=0.002, seed=6),
        dataclasses.replace(mfc, plant=NO_MOTOR, sensors=MOCAP, estimation=ekf, seed=7),
        dataclasses.replace(mfc, controller=exact),
        dataclasses.replace(mfc, compute_delay_s=0.003),
        dataclasses.replace(base[1], sensors=MOCAP, estimation=ekf, seed=11),
    ]


def test_realistic_sensing_and_filters_equal_the_staged_loop() -> None:
    """Each sensing run at lanes 0, 15 and 16 of a batch of 18 (the others: the rest of the
    runs, so every block mixes estimators, sensor suites and seeds), on one thread and on
    two, against the staged loop run by run."""
    specs = _sensing_specs()
    assert all(vector_support(s) is None for s in specs)
    ref = simulate_runs(specs, threads=1)
    assert all(r.metrics[M_DIVERGED] == 0.0 for r in ref)
    # the first and the last run differ by their seed only
    assert not np.array_equal(ref[0].history, ref[-1].history)
    n = len(specs)
    batch = [specs[i % n] for i in range(2 * n)]
    for threads in (1, 2):
        for first in range(0, n, 3):
            trial = list(batch)
            placed = {lane: (first + k) % n for k, lane in enumerate((0, 15, 16))}
            for lane, i in placed.items():
                trial[lane] = specs[i]
            res = simulate_runs_vector(trial, fallback=False, threads=threads)
            for lane, i in placed.items():
                assert _same(res[lane], ref[i]), (threads, lane, i)
            for k in (1, 2, 17):
                assert _same(res[k], ref[k % n]), (threads, k)


def test_unsupported_runs_are_refused_or_sent_to_the_staged_loop(
    staged: list[RunResult],
) -> None:
    simplified = dataclasses.replace(_specs()[0], plant=Plant(PLANT.airframe, model="simplified"))
    assert "full model" in (vector_support(simplified) or "")
    with pytest.raises(ValueError, match=r"run 1 .*full model"):
        simulate_runs_vector([_specs()[0], simplified], fallback=False)
    mixed = simulate_runs_vector([_specs()[0], simplified])
    assert _same(mixed[0], staged[0])
    assert _same(mixed[1], simulate_runs([simplified])[0])


def test_simulate_runs_routes_each_group_to_a_loop_with_the_same_results(
    staged: list[RunResult],
) -> None:
    """A batch of runs the vectorised loop takes (X4 and X6, two durations, one with noise) and
    runs it does not (the simplified model, two controllers): ``auto`` groups the first by step
    count, dt and rotor count into blocks (a lone run: the staged loop; ``vector``: a block of
    one lane), the others go to the staged loop; every layout and thread count gives the same
    numbers bit for bit."""
    specs = _specs()
    noisy = dataclasses.replace(specs[0], noise_std=np.full(12, 0.01), seed=3)
    simplified = dataclasses.replace(specs[0], plant=Plant(PLANT.airframe, model="simplified"))
    simple2 = dataclasses.replace(specs[2], plant=simplified.plant)
    x6 = dataclasses.replace(specs[1], plant=Plant(make_airframe("X6"), effects=Effects()))
    short = dataclasses.replace(specs[4], duration_s=0.3)
    mixed = [specs[0], simplified, x6, specs[1], short, simple2, specs[5], x6, specs[6], noisy]
    groups = route_runs(mixed, "auto")
    assert sorted(i for idx, _ in groups for i in idx) == list(range(len(mixed)))
    blocks = {tuple(idx): block for idx, block in groups}
    assert blocks == {(0, 3, 6, 8, 9): VECTOR_BLOCK, (2, 7): VECTOR_BLOCK, (1, 4, 5): 0}
    assert (([4], 1) in route_runs(mixed, "vector")) and ([1, 5], 0) in route_runs(mixed, "vector")
    assert route_runs(mixed, "staged") == [(list(range(len(mixed))), 0)]
    ref = sb.simulate_runs(mixed, threads=1, layout="staged")
    for layout in ("auto", "vector"):
        for threads in (1, 2):
            got = sb.simulate_runs(mixed, threads=threads, layout=layout)
            for k, (a, b) in enumerate(zip(ref, got, strict=True)):
                assert _same(a, b), (layout, threads, k)
    assert _same(ref[0], staged[0]) and _same(ref[3], staged[1])
    with pytest.raises(ValueError, match="layout must be one of"):
        sb.simulate_runs(mixed, layout="fast")  # type: ignore[arg-type]


def test_groups_go_to_blocks_with_at_most_one_part_filled() -> None:
    assert vector_blocks(0) == [] and vector_blocks(1) == [(1, 1)]
    for n in range(2, 40):
        parts = vector_blocks(n)
        assert sum(k for k, _ in parts) == n
        assert sum(-(-k // block) for k, block in parts) == -(-n // VECTOR_BLOCK)


def test_thread_chunks_hold_whole_blocks() -> None:
    for nb, threads, block in ((20, 2, 4), (7, 3, 4), (100, 2, 16), (3, 2, 4), (9, 2, 1)):
        chunks = threaded_loop._chunks(nb, threads, block)
        assert chunks[0][0] == 0 and chunks[-1][1] == nb
        assert all(a[1] == b[0] for a, b in itertools.pairwise(chunks))
        assert all((i1 - i0) % block == 0 for i0, i1 in chunks[:-1])
        assert len(chunks) > 1 or nb <= block


def test_the_kernel_cache_key_is_the_same_in_every_process() -> None:
    """numba's own key of a closure kernel pickled its compiled closure variables with an id
    new in every process (each process compiled the kernel again); the key of
    mfcbench._jit.cache_closure is the same in two processes and differs with the block size."""
    import subprocess
    import sys

    code = (
        "import hashlib; from mfcbench._jit import _function_token as t;"
        "from mfcbench.sim.vector_loop import _kernel as k;"
        "print(*(hashlib.sha256(t(k(4, vb).py_func)).hexdigest() for vb in (4, 16)))"
    )
    keys = [
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout.split()
        for _ in range(2)
    ]
    assert keys[0] == keys[1] and keys[0][0] != keys[0][1]
