"""The table through which the closed-loop kernels read each run's disturbance rows in place
(mfcbench.sim.disturbance_rows): the entries read are the run's own, zeros past its rows; the
table keeps the arrays it points into alive; runs whose rows are short, padded, Fortran-ordered
or float32 fly the same as their C-ordered float64 twin, in both loops; the same code runs as pure
Python (NUMBA_DISABLE_JIT=1, the debugging path), where the rows are read with ctypes."""

from __future__ import annotations

import dataclasses
import gc

import numpy as np
import pytest

from mfcbench import Effects, Plant, make_airframe
from mfcbench.dynamics import indices as ix
from mfcbench.references import Circle, Trajectory3D, YawRate
from mfcbench.sim.batch import RunSpec, simulate_runs
from mfcbench.sim.disturbance_rows import AT_ROWS, disturbance_row, disturbance_rows

from .control_helpers import controller
from .pure_python import pure_python


def _rows(k: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(k, ix.ND))


def disturbance(at: np.ndarray, b: int, j: int, k: int) -> float:
    """Entry k of run b's row j as the kernels read it (every other slot of a strided row)."""
    out = np.full(3 * ix.ND, np.nan)
    disturbance_row(at, b, j, out, 1, 3)
    assert np.isnan(out[0::3]).all() and np.isnan(out[2::3]).all()  # only its own slots
    return float(out[1 + 3 * k])


def test_the_table_reads_each_runs_entries_and_zeros_past_its_rows() -> None:
    a, b = _rows(5, 1), _rows(3, 2)
    at = disturbance_rows([a, None, b], samples=4)
    assert at[:, AT_ROWS].tolist() == [4, 0, 3]  # at most ``samples`` rows are read
    for j in range(6):
        for k in range(ix.ND):
            assert disturbance(at, 0, j, k) == (a[j, k] if j < 4 else 0.0)
            assert disturbance(at, 1, j, k) == 0.0
            assert disturbance(at, 2, j, k) == (b[j, k] if j < 3 else 0.0)


def test_the_table_and_its_slices_keep_converted_rows_alive() -> None:
    a = _rows(4, 3)
    expected = a.copy()
    # Fortran order and float32: converted to C-ordered float64 copies that only the table holds
    at = disturbance_rows([np.asfortranarray(a), a.astype(np.float32)], samples=4)
    part = at[1:]  # a threaded chunk
    del a, at
    gc.collect()
    _ = [np.ones((4, ix.ND)) * 7.0 for _ in range(50)]  # reuse freed memory, were it freed
    for j in range(4):
        for k in range(ix.ND):
            assert disturbance(part, 0, j, k) == float(np.float32(expected[j, k]))


def test_rows_of_the_wrong_width_are_refused() -> None:
    with pytest.raises(ValueError, match=r"dist must be a \(K, 9\) array"):
        disturbance_rows([np.zeros((10, 3))], samples=10)
    with pytest.raises(ValueError, match=r"dist must be a \(K, 9\) array"):
        disturbance_rows([np.zeros(9)], samples=10)


@pytest.mark.parametrize("layout", ["vector", "staged"])
def test_short_padded_and_converted_rows_fly_the_same_run(layout: str) -> None:
    plant = Plant(make_airframe("X4"), effects=Effects())
    cfg = controller("pid")
    ref = Trajectory3D(Circle((0, 0, 2), 1.0, 6.0, ramp_time=0.2), YawRate(0.3))
    base = RunSpec(plant, cfg, ref, duration_s=0.3)
    k = round(base.duration_s / cfg.dt_s) + 1
    short = np.zeros((k // 2, ix.ND))
    short[:, ix.D_WIND] = 4.0
    short[:, ix.D_WIND + 1] = -2.0
    padded = np.zeros((k + 10, ix.ND))
    padded[: k // 2] = short
    runs = [
        dataclasses.replace(base, dist=short),
        dataclasses.replace(base, dist=padded),
        dataclasses.replace(base, dist=np.asfortranarray(padded)),
        dataclasses.replace(base, dist=padded.astype(np.float32)),
        base,
    ]
    res = simulate_runs(runs, threads=1, layout=layout)
    for r in res[1:4]:
        assert np.array_equal(r.metrics, res[0].metrics, equal_nan=True)
        assert np.array_equal(r.history, res[0].history, equal_nan=True)
    # the wind acted: the run without disturbances differs
    assert not np.array_equal(res[4].history, res[0].history)


def windy_runs() -> list[RunSpec]:
    """Two short PID runs in a 3 m/s wind (cheap enough for the pure-Python path)."""
    plant = Plant(make_airframe("X4"), effects=Effects())
    ref = Trajectory3D(Circle((0, 0, 2), 1.0, 6.0, ramp_time=0.2), YawRate(0.3))
    rows = np.zeros((30, ix.ND))
    rows[:, ix.D_WIND] = 3.0
    rows[10:, ix.D_FORCE + 2] = -0.5
    return [RunSpec(plant, controller("pid"), ref, duration_s=0.02, dist=rows) for _ in range(2)]


def windy_metrics() -> list[list[float]]:
    out = []
    for layout in ("staged", "vector"):
        out += [r.metrics.tolist() for r in simulate_runs(windy_runs(), threads=1, layout=layout)]
    return out


def test_the_pure_python_path_reads_the_same_rows() -> None:
    pure = np.array(
        pure_python("from tests.test_disturbance_rows import windy_metrics", "windy_metrics()")
    )
    compiled = np.array(windy_metrics())
    calm = [
        r.metrics
        for r in simulate_runs([dataclasses.replace(s, dist=None) for s in windy_runs()], threads=1)
    ]
    assert not np.allclose(compiled[0], calm[0])  # the rows acted
    np.testing.assert_allclose(pure, compiled, rtol=1e-12, atol=1e-15)
