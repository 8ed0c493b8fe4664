"""Setpoint-type position references: hover, smoothed steps and rest-to-rest waypoints."""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from .base import (
    FloatArray,
    PositionDerivatives,
    PositionReference,
    StepDerivatives,
    as_point,
    smoothstep5,
    smoothstep7,
)

StepPolynomial = Callable[[ArrayLike], StepDerivatives]


class PiecewiseSteps:
    """Sequence of non-overlapping smoothed steps between D-dimensional points.

    Step k moves from points[k] to points[k+1] during [starts[k], starts[k] + durations[k]]:
    p = points[k] + (points[k+1] - points[k]) s((t - starts[k]) / durations[k]), with
    d^n p/dt^n = delta_k s^(n)(tau) / durations[k]^n. Holds points[0] before the first start,
    points[k+1] between steps and points[-1] after the last one.
    """

    def __init__(
        self,
        points: ArrayLike,
        starts: ArrayLike,
        durations: ArrayLike,
        poly: StepPolynomial = smoothstep7,
    ) -> None:
        pts = np.array(points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
            raise ValueError("points must be a finite (K+1, D) array with K >= 1")
        k = pts.shape[0] - 1
        st = np.array(starts, dtype=np.float64).reshape(-1)
        du = np.broadcast_to(np.asarray(durations, dtype=np.float64), st.shape).copy()
        if st.shape != (k,):
            raise ValueError(f"need {k} step start times for {k + 1} points, got {st.shape[0]}")
        if not (np.all(np.isfinite(st)) and np.all(np.isfinite(du)) and np.all(du > 0.0)):
            raise ValueError("step times must be finite and durations positive")
        if np.any(st[1:] < st[:-1] + du[:-1]):
            raise ValueError("steps overlap: need starts[k+1] >= starts[k] + durations[k]")
        for a in (pts, st, du):
            a.setflags(write=False)
        self.points = pts
        self.starts = st
        self.durations = du
        self.poly = poly
        self._deltas = np.diff(pts, axis=0)

    @property
    def end_time(self) -> float:
        return float(self.starts[-1] + self.durations[-1])

    def evaluate(self, t: FloatArray) -> tuple[FloatArray, ...]:
        """Value and first four time derivatives at t (N,), each (N, D)."""
        idx = np.searchsorted(self.starts, t, side="right") - 1
        active = idx >= 0
        k = np.maximum(idx, 0)
        dur = self.durations[k]
        tau = np.where(active, (t - self.starts[k]) / dur, -1.0)
        s = self.poly(tau)
        delta = self._deltas[k]
        pos = self.points[k] + delta * s.d0[:, None]
        pos = np.where((tau >= 1.0)[:, None], self.points[k + 1], pos)
        out = [pos]
        for n in range(1, 5):
            out.append(delta * (s[n] / dur**n)[:, None])
        return tuple(out)


class Hover(PositionReference):
    """Constant position setpoint p_r = point [m]; all derivatives zero."""

    def __init__(self, point: ArrayLike) -> None:
        self.point = as_point(point)

    def __repr__(self) -> str:
        return f"Hover(point={self.point.tolist()})"

    @property
    def end_time(self) -> float:
        return 0.0

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        n = t.shape[0]
        z = np.zeros((n, 3))
        return PositionDerivatives(
            np.broadcast_to(self.point, (n, 3)).copy(), z, z.copy(), z.copy(), z.copy()
        )


class SmoothStep(PositionReference):
    """Setpoint step p = start + (end - start) s7((t - t0)/duration) [m], s7 C^3 (smoothstep7).

    Holds start before t0 and end after t0 + duration.
    """

    def __init__(self, start: ArrayLike, end: ArrayLike, t0: float, duration: float) -> None:
        self.start = as_point(start, "start")
        self.end = as_point(end, "end")
        self.t0 = float(t0)
        self.duration = float(duration)
        self._steps = PiecewiseSteps(np.stack((self.start, self.end)), [self.t0], self.duration)

    def __repr__(self) -> str:
        return (
            f"SmoothStep(start={self.start.tolist()}, end={self.end.tolist()}, "
            f"t0={self.t0}, duration={self.duration})"
        )

    @property
    def end_time(self) -> float:
        return self._steps.end_time

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        return PositionDerivatives(*self._steps.evaluate(t))


class StepSequence(PositionReference):
    """Successive smooth (smoothstep7) steps: points[0] -> points[1] -> ... [m].

    ``points`` is (K+1, 3): the initial setpoint followed by K targets; step k to points[k+1]
    starts at ``times[k]`` [s] and lasts ``duration`` [s] (scalar or (K,)). Steps must not
    overlap. Holds points[0] before times[0] and each target until the next step.
    """

    def __init__(self, points: ArrayLike, times: ArrayLike, duration: ArrayLike) -> None:
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 3:
            raise ValueError(f"points must be (K+1, 3), got shape {pts.shape}")
        self._steps = PiecewiseSteps(pts, times, duration)
        self.points = self._steps.points
        self.times = self._steps.starts
        self.durations = self._steps.durations

    def __repr__(self) -> str:
        return f"StepSequence(points={self.points.tolist()}, times={self.times.tolist()})"

    @property
    def end_time(self) -> float:
        return self._steps.end_time

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        return PositionDerivatives(*self._steps.evaluate(t))


class Waypoints(PositionReference):
    """Rest-to-rest piecewise polynomial through ``points`` (M, 3) [m] at ``times`` (M,) [s].

    Segment k: p = p_k + (p_{k+1} - p_k) s(tau), tau = (t - t_k)/(t_{k+1} - t_k), with
    - ``"min_jerk"``: quintic s = 10 tau^3 - 15 tau^4 + 6 tau^5 (zero vel/acc at the
      waypoints; C^2, jerk jumps at interior waypoints);
    - ``"min_snap"``: 7th order s = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7, the per-segment
      rest-to-rest minimum-snap solution (zero vel/acc/jerk at the waypoints; C^3).
    No joint multi-segment QP is solved: the vehicle stops at every waypoint.
    Holds points[0] before times[0] and points[-1] after times[-1].
    """

    def __init__(
        self,
        points: ArrayLike,
        times: ArrayLike,
        method: Literal["min_jerk", "min_snap"] = "min_snap",
    ) -> None:
        pts = np.asarray(points, dtype=np.float64)
        tt = np.array(times, dtype=np.float64).reshape(-1)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2:
            raise ValueError(f"points must be (M, 3) with M >= 2, got shape {pts.shape}")
        if tt.shape != (pts.shape[0],):
            raise ValueError(f"need one time per waypoint ({pts.shape[0]}), got {tt.shape[0]}")
        if not np.all(np.diff(tt) > 0.0):
            raise ValueError("waypoint times must be strictly increasing")
        if method == "min_jerk":
            poly: StepPolynomial = smoothstep5
        elif method == "min_snap":
            poly = smoothstep7
        else:
            raise ValueError(f"method must be 'min_jerk' or 'min_snap', got {method!r}")
        self.method = method
        self._steps = PiecewiseSteps(pts, tt[:-1], np.diff(tt), poly)
        self.points = self._steps.points
        self.times = tt
        self.times.setflags(write=False)

    def __repr__(self) -> str:
        return (
            f"Waypoints(points={self.points.tolist()}, times={self.times.tolist()}, "
            f"method={self.method!r})"
        )

    @property
    def end_time(self) -> float:
        return float(self.times[-1])

    def _evaluate(self, t: FloatArray) -> PositionDerivatives:
        return PositionDerivatives(*self._steps.evaluate(t))
