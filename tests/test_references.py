"""Reference trajectories: analytic derivatives vs finite differences, geometry, clamping."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pytest
from numpy.typing import NDArray

from mfcbench.references import (
    NREF,
    REF_ACC,
    REF_JERK,
    REF_POS,
    REF_SNAP,
    REF_VEL,
    REF_YAW,
    REF_YAW_ACC,
    REF_YAW_RATE,
    Circle,
    ConstantYaw,
    Helix,
    Hover,
    Lemniscate,
    PositionDerivatives,
    PositionReference,
    ReferenceSamples,
    SmoothStep,
    StepSequence,
    Trajectory3D,
    Waypoints,
    YawProfile,
    YawRate,
    YawStep,
    ramp_profile,
    smoothstep5,
    smoothstep7,
    smoothstep7_integral,
)

H = 1e-5  # finite-difference step [s]
RTOL = 1e-6  # tolerance relative to max(1, max |analytic derivative|)


def _times(lo: float, hi: float, breaks: Sequence[float] = (), n: int = 601) -> NDArray:
    """Sample times, keeping away from points where the highest derivative may jump."""
    t = np.linspace(lo, hi, n) + 1.234e-4
    if breaks:
        dist = np.min(np.abs(t[:, None] - np.asarray(breaks)[None, :]), axis=1)
        t = t[dist > 1e-3]
    return t


def _assert_close(fd: NDArray, an: NDArray, name: str) -> None:
    scale = max(1.0, float(np.max(np.abs(an))))
    err = float(np.max(np.abs(fd - an)))
    assert err <= RTOL * scale, f"{name}: max |fd - analytic| = {err:.3e} (scale {scale:.3e})"


def assert_position_derivatives(ref: PositionReference, t: NDArray) -> None:
    """vel, acc, jerk, snap == central differences of pos, vel, acc, jerk (chained)."""
    mid, plus, minus = ref.derivatives(t), ref.derivatives(t + H), ref.derivatives(t - H)
    names = ("pos", "vel", "acc", "jerk", "snap")
    for lvl in range(1, 5):
        fd = (plus[lvl - 1] - minus[lvl - 1]) / (2.0 * H)
        _assert_close(fd, mid[lvl], names[lvl])
    # Acceleration directly from positions (second central difference).
    h2 = 1e-3
    p2, m2 = ref.derivatives(t + h2), ref.derivatives(t - h2)
    fd_acc = (p2.pos - 2.0 * mid.pos + m2.pos) / h2**2
    scale = max(1.0, float(np.max(np.abs(mid.snap))), float(np.max(np.abs(mid.acc))))
    assert np.max(np.abs(fd_acc - mid.acc)) <= 1e-5 * scale


def assert_yaw_derivatives(prof: YawProfile, t: NDArray) -> None:
    mid, plus, minus = prof.derivatives(t), prof.derivatives(t + H), prof.derivatives(t - H)
    _assert_close((plus.yaw - minus.yaw) / (2.0 * H), mid.yaw_rate, "yaw_rate")
    _assert_close((plus.yaw_rate - minus.yaw_rate) / (2.0 * H), mid.yaw_acc, "yaw_acc")
    h2 = 1e-3
    p2, m2 = prof.derivatives(t + h2), prof.derivatives(t - h2)
    fd = (p2.yaw - 2.0 * mid.yaw + m2.yaw) / h2**2
    assert np.max(np.abs(fd - mid.yaw_acc)) <= 1e-5 * max(1.0, float(np.max(np.abs(mid.yaw))))


@dataclass
class PosCase:
    make: Callable[[], PositionReference]
    lo: float
    hi: float
    breaks: list[float] = field(default_factory=list)


POSITION_CASES: dict[str, PosCase] = {
    "hover": PosCase(lambda: Hover([1.0, -2.0, 3.0]), -1.0, 2.0),
    "smooth_step": PosCase(
        lambda: SmoothStep([0.0, 0.0, 1.0], [1.0, -2.0, 3.0], t0=0.5, duration=2.0),
        -0.5,
        3.5,
        [0.5, 2.5],
    ),
    "step_sequence": PosCase(
        lambda: StepSequence(
            [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 2.0], [0.0, 0.0, 0.5]],
            times=[0.0, 3.0, 4.0],
            duration=[2.0, 1.0, 1.5],
        ),
        -1.0,
        7.0,
        [0.0, 2.0, 3.0, 4.0, 5.5],
    ),
    "waypoints_min_jerk": PosCase(
        lambda: Waypoints(
            [[0, 0, 0], [1, 0, 1], [1, 2, 1], [-1, 0, 2]], [0.0, 1.5, 3.0, 5.0], "min_jerk"
        ),
        -1.0,
        6.0,
        [0.0, 1.5, 3.0, 5.0],
    ),
    "waypoints_min_snap": PosCase(
        lambda: Waypoints(
            [[0, 0, 0], [1, 0, 1], [1, 2, 1], [-1, 0, 2]], [0.0, 1.5, 3.0, 5.0], "min_snap"
        ),
        -1.0,
        6.0,
        [0.0, 1.5, 3.0, 5.0],
    ),
    "circle": PosCase(
        lambda: Circle([1.0, -1.0, 2.0], 1.5, 4.0, phase=0.3, ramp_time=2.0, t0=0.5, duration=10.0),
        -1.0,
        12.0,
        [0.5, 2.5, 8.5, 10.5],
    ),
    "circle_default_ramp": PosCase(lambda: Circle([0, 0, 1], 0.8, 3.0), -1.0, 10.0, [0, 3]),
    "helix": PosCase(
        lambda: Helix([0.0, 0.0, 1.0], 1.0, 5.0, 0.3, ramp_time=2.5, phase=1.0, duration=12.0),
        -1.0,
        14.0,
        [0.0, 2.5, 9.5, 12.0],
    ),
    "helix_descending": PosCase(
        lambda: Helix([2.0, 1.0, 5.0], 0.5, 2.0, -0.4, ramp_time=1.0, t0=1.0),
        0.0,
        8.0,
        [1.0, 2.0],
    ),
    "lemniscate": PosCase(
        lambda: Lemniscate([0.0, 0.0, 1.5], 2.0, 1.0, 8.0, ramp_time=4.0, duration=20.0),
        -1.0,
        22.0,
        [0.0, 4.0, 16.0, 20.0],
    ),
    "lemniscate_fast": PosCase(
        lambda: Lemniscate([1.0, 1.0, 1.0], 0.5, 0.7, 2.0, ramp_time=1.0), -0.5, 6.0, [0, 1]
    ),
}

YAW_CASES: dict[str, tuple[Callable[[], YawProfile], float, float, list[float]]] = {
    "constant": (lambda: ConstantYaw(0.7), -1.0, 2.0, []),
    "step": (lambda: YawStep(0.2, -1.5, t0=1.0, duration=2.0), -1.0, 4.0, [1.0, 3.0]),
    "rate": (
        lambda: YawRate(0.8, ramp_time=1.5, psi0=0.3, t0=0.5, duration=6.0),
        -1.0,
        8.0,
        [0.5, 2.0, 5.0, 6.5],
    ),
    "rate_default": (lambda: YawRate(-1.0, 2.0), -1.0, 6.0, [0.0, 2.0]),
}


# ----------------------------------------------------------------------------- polynomials


def test_smoothstep7_values_and_end_conditions() -> None:
    s0 = smoothstep7(0.0)
    s1 = smoothstep7(1.0 - 1e-15)
    assert float(s0.d0) == 0.0
    assert float(smoothstep7(1.0).d0) == 1.0
    for k in (1, 2, 3):
        assert abs(float(s0[k])) < 1e-12
        assert abs(float(s1[k])) < 1e-9
    assert float(s0.d4) == pytest.approx(840.0)
    assert float(s1.d4) == pytest.approx(-840.0)
    assert float(smoothstep7(0.5).d0) == pytest.approx(0.5)
    tau = np.linspace(0.0, 1.0, 101)
    assert np.all(np.diff(smoothstep7(tau).d0) > 0.0)
    # Clamping outside [0, 1].
    out = smoothstep7(np.array([-2.0, -1e-9, 1.0, 3.0]))
    np.testing.assert_array_equal(out.d0, [0.0, 0.0, 1.0, 1.0])
    for k in range(1, 5):
        np.testing.assert_array_equal(out[k], 0.0)


@pytest.mark.parametrize("fn", [smoothstep7, smoothstep5, smoothstep7_integral])
def test_step_polynomial_derivatives(fn: Callable) -> None:
    tau = np.linspace(-0.3, 1.3, 333) + 1e-4
    tau = tau[np.min(np.abs(tau[:, None] - np.array([0.0, 1.0])), axis=1) > 1e-3]
    mid, plus, minus = fn(tau), fn(tau + H), fn(tau - H)
    for k in range(1, 5):
        _assert_close((plus[k - 1] - minus[k - 1]) / (2 * H), mid[k], f"d{k}")


def test_smoothstep5_is_min_jerk_quintic() -> None:
    tau = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(smoothstep5(tau).d0, 10 * tau**3 - 15 * tau**4 + 6 * tau**5)
    assert float(smoothstep5(0.0).d3) == pytest.approx(60.0)


def test_smoothstep7_integral() -> None:
    assert float(smoothstep7_integral(1.0).d0) == pytest.approx(0.5)
    np.testing.assert_allclose(smoothstep7_integral([3.0, -1.0]).d0, [2.5, 0.0])
    tau = np.array([0.1, 0.4, 0.9])
    np.testing.assert_allclose(smoothstep7_integral(tau).d1, smoothstep7(tau).d0)


def test_ramp_profile() -> None:
    t0, tr, dur = 0.5, 2.0, 7.0
    t = _times(-1.0, 9.0, [t0, t0 + tr, t0 + dur - tr, t0 + dur])
    mid, plus, minus = (ramp_profile(x, t0, tr, dur) for x in (t, t + H, t - H))
    for k in range(1, 5):
        _assert_close((plus[k - 1] - minus[k - 1]) / (2 * H), mid[k], f"R{k}")
    full = np.array([3.0, 4.0])
    np.testing.assert_allclose(ramp_profile(full, t0, tr, dur).d0, full - t0 - tr / 2)
    np.testing.assert_allclose(ramp_profile(full, t0, tr, dur).d1, 1.0)
    after = ramp_profile(np.array([t0 + dur, 20.0]), t0, tr, dur)
    np.testing.assert_allclose(after.d0, dur - tr)
    np.testing.assert_allclose(after.d1, 0.0, atol=1e-15)
    np.testing.assert_array_equal(ramp_profile(np.array([-5.0, t0]), t0, tr).d0, 0.0)


# ------------------------------------------------------------- finite-difference checks


@pytest.mark.parametrize("name", sorted(POSITION_CASES))
def test_position_derivatives_match_finite_differences(name: str) -> None:
    case = POSITION_CASES[name]
    ref = case.make()
    t = _times(case.lo, case.hi, case.breaks)
    assert t.size > 400
    assert_position_derivatives(ref, t)
    d = ref.derivatives(t)
    for arr in d:
        assert arr.shape == (t.size, 3)
        assert np.all(np.isfinite(arr))


@pytest.mark.parametrize("name", sorted(YAW_CASES))
def test_yaw_derivatives_match_finite_differences(name: str) -> None:
    make, lo, hi, breaks = YAW_CASES[name]
    t = _times(lo, hi, breaks)
    assert_yaw_derivatives(make(), t)


class _Corrupted(PositionReference):
    """Wrap a reference and perturb one derivative level (to show the checker can fail)."""

    def __init__(self, inner: PositionReference, level: int, factor: float) -> None:
        self.inner, self.level, self.factor = inner, level, factor

    @property
    def end_time(self) -> float:
        return self.inner.end_time

    def _evaluate(self, t: NDArray) -> PositionDerivatives:
        d = list(self.inner.derivatives(t))
        d[self.level] = d[self.level] * self.factor
        return PositionDerivatives(*d)


@pytest.mark.parametrize("level", [1, 2, 3, 4])
@pytest.mark.parametrize("name", ["circle", "lemniscate", "waypoints_min_snap"])
def test_finite_difference_check_detects_wrong_derivative(name: str, level: int) -> None:
    case = POSITION_CASES[name]
    t = _times(case.lo, case.hi, case.breaks)
    with pytest.raises(AssertionError):
        assert_position_derivatives(_Corrupted(case.make(), level, 1.001), t)


def test_trajectory3d_derivatives() -> None:
    traj = Trajectory3D(
        Circle([0, 0, 1], 1.0, 4.0, ramp_time=2.0), YawRate(0.5, 1.0, psi0=-0.2, t0=0.3)
    )
    t = _times(-1.0, 8.0, [0.0, 2.0, 0.3, 1.3])
    s = traj.sample(t)
    sp, sm = traj.sample(t + H), traj.sample(t - H)
    for lo_name, hi_name in [
        ("pos", "vel"),
        ("vel", "acc"),
        ("acc", "jerk"),
        ("jerk", "snap"),
        ("yaw", "yaw_rate"),
        ("yaw_rate", "yaw_acc"),
    ]:
        fd = (getattr(sp, lo_name) - getattr(sm, lo_name)) / (2 * H)
        _assert_close(fd, getattr(s, hi_name), hi_name)


# ------------------------------------------------------------------------ circle & helix


def test_circle_radius_speed_and_start_at_rest() -> None:
    center, r, period, phase, tr, t0 = np.array([1.0, -1.0, 2.0]), 1.5, 4.0, 0.3, 2.0, 0.5
    ref = Circle(center, r, period, phase=phase, ramp_time=tr, t0=t0)
    t = np.linspace(-1.0, 20.0, 2001)
    d = ref.derivatives(t)
    rad = np.linalg.norm(d.pos[:, :2] - center[:2], axis=1)
    np.testing.assert_allclose(rad, r, rtol=1e-12)  # constant radius, during the ramp too
    np.testing.assert_allclose(d.pos[:, 2], center[2])
    np.testing.assert_array_equal(d.vel[:, 2], 0.0)
    speed = np.linalg.norm(d.vel, axis=1)
    full = t >= t0 + tr
    np.testing.assert_allclose(speed[full], 2 * math.pi * r / period, rtol=1e-12)
    assert np.all(speed[~full] < 2 * math.pi * r / period + 1e-12)
    # Centripetal acceleration after the ramp: v^2 / r, pointing to the center.
    w = 2 * math.pi / period
    np.testing.assert_allclose(np.linalg.norm(d.acc[full], axis=1), w**2 * r, rtol=1e-10)
    np.testing.assert_allclose(
        d.acc[full, :2], -(w**2) * (d.pos[full, :2] - center[:2]), atol=1e-10
    )
    # Starts at rest on the circle at angle `phase`, and holds before t0.
    s0 = ref.derivatives(np.array([-3.0, t0]))
    start = center + r * np.array([math.cos(phase), math.sin(phase), 0.0])
    np.testing.assert_allclose(s0.pos, np.stack([start, start]), atol=1e-15)
    for k in range(1, 5):
        np.testing.assert_allclose(s0[k], 0.0, atol=1e-15)


def test_circle_counterclockwise_period() -> None:
    ref = Circle([0, 0, 0], 1.0, 2.0, ramp_time=1.0)
    t = np.linspace(1.0, 5.0, 50)
    np.testing.assert_allclose(ref.derivatives(t + 2.0).pos, ref.derivatives(t).pos, atol=1e-12)
    d = ref.derivatives(t)
    ang_mom = d.pos[:, 0] * d.vel[:, 1] - d.pos[:, 1] * d.vel[:, 0]
    assert np.all(ang_mom > 0.0)


def test_circle_stops_at_rest_after_duration() -> None:
    ref = Circle([0, 0, 1], 1.0, 3.0, ramp_time=1.0, t0=1.0, duration=8.0)
    assert ref.end_time == 9.0
    d = ref.derivatives(np.array([9.0, 10.0, 100.0]))
    np.testing.assert_allclose(d.pos, np.repeat(d.pos[:1], 3, axis=0), atol=1e-15)
    for k in range(1, 5):
        np.testing.assert_allclose(d[k], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(d.pos[:, :2], axis=1), 1.0)


def test_helix_radius_climb_and_rest() -> None:
    center, r, period, climb, tr = np.array([0.5, 0.0, 1.0]), 1.2, 5.0, 0.3, 2.5
    ref = Helix(center, r, period, climb, tr)
    t = np.linspace(0.0, 30.0, 1501)
    d = ref.derivatives(t)
    np.testing.assert_allclose(np.linalg.norm(d.pos[:, :2] - center[:2], axis=1), r, rtol=1e-12)
    full = t >= tr
    np.testing.assert_allclose(
        np.linalg.norm(d.vel[full, :2], axis=1), 2 * math.pi * r / period, rtol=1e-12
    )
    np.testing.assert_allclose(d.vel[full, 2], climb, rtol=1e-12)
    np.testing.assert_allclose(d.acc[full, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(d.pos[full, 2], center[2] + climb * (t[full] - tr / 2))
    # Constant pitch: z gained per turn = climb * period.
    p = ref.derivatives(np.array([10.0, 10.0 + period])).pos
    np.testing.assert_allclose(p[1] - p[0], [0.0, 0.0, climb * period], atol=1e-12)
    s0 = ref.derivatives(0.0)
    np.testing.assert_allclose(s0.pos[0], center + np.array([r, 0.0, 0.0]))
    for k in range(1, 5):
        np.testing.assert_array_equal(s0[k], 0.0)


# ---------------------------------------------------------------------------- lemniscate


def test_lemniscate_bounds_rest_and_period() -> None:
    center, a, b, period, tr = np.array([1.0, 2.0, 1.5]), 2.0, 0.8, 6.0, 3.0
    ref = Lemniscate(center, a, b, period, tr)
    t = np.linspace(-1.0, 40.0, 20001)
    d = ref.derivatives(t)
    dx, dy = d.pos[:, 0] - center[0], d.pos[:, 1] - center[1]
    assert np.all(np.abs(dx) <= a * (1 + 1e-12))
    assert np.all(np.abs(dy) <= b * (1 + 1e-12))
    assert np.max(dx) > 0.9999 * a and np.min(dx) < -0.9999 * a
    assert np.max(dy) > 0.9999 * b and np.min(dy) < -0.9999 * b
    np.testing.assert_allclose(d.pos[:, 2], center[2])
    # Starts at rest at the crossing point.
    s0 = ref.derivatives(np.array([-1.0, 0.0]))
    np.testing.assert_allclose(s0.pos, np.stack([center, center]), atol=1e-15)
    for k in range(1, 5):
        np.testing.assert_array_equal(s0[k], 0.0)
    # Periodic after the ramp; crossing point passed with velocity (a w, 2 b w).
    tt = np.linspace(tr, tr + 10.0, 41)
    np.testing.assert_allclose(
        ref.derivatives(tt + period).pos, ref.derivatives(tt).pos, atol=1e-12
    )
    w = 2 * math.pi / period
    t_cross = tr / 2 + period  # theta = w (t - tr/2) = 2 pi
    dc = ref.derivatives(t_cross)
    np.testing.assert_allclose(dc.pos[0], center, atol=1e-12)
    np.testing.assert_allclose(dc.vel[0], [a * w, 2 * b * w, 0.0], rtol=1e-12)


# ------------------------------------------------------------------------ steps/waypoints


@pytest.mark.parametrize("method", ["min_jerk", "min_snap"])
def test_waypoints_hit_at_rest(method: str) -> None:
    pts = np.array([[0, 0, 0], [1, 0, 1], [1, 2, 1], [-1, 0, 2.0]])
    times = np.array([0.0, 1.5, 3.0, 5.0])
    ref = Waypoints(pts, times, method)  # type: ignore[arg-type]
    d = ref.derivatives(times)
    np.testing.assert_allclose(d.pos, pts, atol=1e-12)
    np.testing.assert_allclose(d.vel, 0.0, atol=1e-12)
    np.testing.assert_allclose(d.acc, 0.0, atol=1e-12)
    # Clamped before the first and after the last waypoint.
    out = ref.derivatives(np.array([-10.0, -1e-9, 5.0 + 1e-9, 50.0]))
    np.testing.assert_array_equal(out.pos, pts[[0, 0, -1, -1]])
    for k in range(1, 5):
        np.testing.assert_array_equal(out[k], 0.0)
    # Between two waypoints the motion is a straight line, monotone along the segment.
    seg = ref.derivatives(np.linspace(1.5, 3.0, 50)).pos
    direction = pts[2] - pts[1]
    prog = (seg - pts[1]) @ direction / (direction @ direction)
    np.testing.assert_allclose(seg, pts[1] + prog[:, None] * direction, atol=1e-12)
    assert np.all(np.diff(prog) > 0.0)
    assert ref.end_time == 5.0


def test_waypoints_min_snap_continuity_at_joints() -> None:
    pts = np.array([[0, 0, 0], [1, 0, 1], [1, 2, 1], [-1, 0, 2.0]])
    times = np.array([0.0, 1.5, 3.0, 5.0])
    snap_ref = Waypoints(pts, times, "min_snap")
    jerk_ref = Waypoints(pts, times, "min_jerk")
    eps = 1e-7
    left, right = snap_ref.derivatives(times - eps), snap_ref.derivatives(times + eps)
    for k, name in [(0, "pos"), (1, "vel"), (2, "acc"), (3, "jerk")]:
        scale = max(1.0, float(np.max(np.abs(snap_ref.derivatives(np.linspace(0, 5, 501))[k]))))
        assert np.max(np.abs(left[k] - right[k])) < 1e-5 * scale, name
    np.testing.assert_allclose(snap_ref.derivatives(times).jerk, 0.0, atol=1e-12)
    # ... whereas min-jerk (quintic) jerk jumps at the interior waypoints: 60 delta / T^3.
    jl, jr = jerk_ref.derivatives(times[1:-1] - eps), jerk_ref.derivatives(times[1:-1] + eps)
    jump = np.linalg.norm(jr.jerk - jl.jerk, axis=1)
    dt = np.diff(times)
    expected = np.linalg.norm(
        60 * (pts[2:] - pts[1:-1]) / dt[1:, None] ** 3
        - 60 * (pts[1:-1] - pts[:-2]) / dt[:-1, None] ** 3,
        axis=1,
    )
    np.testing.assert_allclose(jump, expected, rtol=1e-4)
    assert np.all(jump > 1.0)


def test_smooth_step_profile() -> None:
    a, b = np.array([0.0, 1.0, 2.0]), np.array([3.0, -1.0, 2.5])
    ref = SmoothStep(a, b, t0=1.0, duration=2.0)
    d = ref.derivatives(np.array([0.0, 1.0, 2.0, 3.0, 10.0]))
    np.testing.assert_allclose(d.pos, [a, a, (a + b) / 2, b, b], atol=1e-15)
    # Peak speed at mid-step: s'(1/2) = 35/16.
    np.testing.assert_allclose(d.vel[2], (b - a) * 35 / 16 / 2.0)
    np.testing.assert_allclose(d[1][[0, 1, 3, 4]], 0.0, atol=1e-15)
    np.testing.assert_allclose(d.acc[[0, 1, 3, 4]], 0.0, atol=1e-15)
    np.testing.assert_allclose(d.jerk[[0, 1, 3, 4]], 0.0, atol=1e-15)
    assert ref.end_time == 3.0


def test_step_sequence_holds_between_steps() -> None:
    pts = [[0, 0, 1], [1, 0, 1], [1, 1, 2]]
    ref = StepSequence(pts, times=[1.0, 5.0], duration=2.0)
    d = ref.derivatives(np.array([0.0, 1.0, 3.0, 4.0, 5.0, 7.0, 9.0]))
    np.testing.assert_allclose(d.pos, np.array(pts)[[0, 0, 1, 1, 1, 2, 2]], atol=1e-15)
    np.testing.assert_allclose(d.vel, 0.0, atol=1e-15)
    assert ref.end_time == 7.0
    with pytest.raises(ValueError, match="overlap"):
        StepSequence(pts, times=[1.0, 2.0], duration=2.0)
    with pytest.raises(ValueError, match="start times"):
        StepSequence(pts, times=[1.0], duration=2.0)


def test_hover_constant() -> None:
    ref = Hover([1.0, 2.0, 3.0])
    d = ref.derivatives(np.linspace(-5, 5, 7))
    np.testing.assert_array_equal(d.pos, np.tile([1.0, 2.0, 3.0], (7, 1)))
    for k in range(1, 5):
        np.testing.assert_array_equal(d[k], 0.0)


# ---------------------------------------------------------------------------------- yaw


def test_yaw_step_and_rate_values() -> None:
    step = YawStep(0.2, -1.5, t0=1.0, duration=2.0)
    y = step.derivatives(np.array([0.0, 1.0, 2.0, 3.0, 9.0]))
    np.testing.assert_allclose(y.yaw, [0.2, 0.2, -0.65, -1.5, -1.5])
    np.testing.assert_allclose(y.yaw_rate[[0, 1, 3, 4]], 0.0, atol=1e-15)
    rate = YawRate(0.8, ramp_time=1.5, psi0=0.3, t0=0.5)
    r = rate.derivatives(np.array([0.0, 0.5, 2.0, 5.0, 50.0]))
    np.testing.assert_allclose(r.yaw[:2], 0.3)
    np.testing.assert_allclose(r.yaw_rate, [0.0, 0.0, 0.8, 0.8, 0.8])
    np.testing.assert_allclose(r.yaw_acc, 0.0, atol=1e-15)
    np.testing.assert_allclose(r.yaw[3], 0.3 + 0.8 * (5.0 - 0.5 - 0.75))
    assert rate.end_time == math.inf
    stopped = YawRate(0.8, 1.0, duration=4.0)
    np.testing.assert_allclose(stopped.derivatives([4.0, 10.0]).yaw, 0.8 * 3.0)
    c = ConstantYaw(0.7).derivatives([0.0, 1.0])
    np.testing.assert_array_equal(c.yaw, 0.7)


# ------------------------------------------------------------------ samples, composition


def test_as_array_column_order() -> None:
    n = 4
    t = np.arange(n, dtype=float)
    vals = {
        name: np.full((n, 3), 10.0 * (i + 1)) + np.arange(3.0)
        for i, name in enumerate(("pos", "vel", "acc", "jerk", "snap"))
    }
    s = ReferenceSamples(
        t=t, **vals, yaw=np.full(n, 100.0), yaw_rate=np.full(n, 200.0), yaw_acc=np.full(n, 300.0)
    )
    arr = s.as_array()
    assert arr.shape == (n, NREF) == (n, 18)
    assert (REF_POS, REF_VEL, REF_ACC, REF_JERK, REF_SNAP) == (0, 3, 6, 9, 12)
    assert (REF_YAW, REF_YAW_RATE, REF_YAW_ACC) == (15, 16, 17)
    for off, name in [
        (REF_POS, "pos"),
        (REF_VEL, "vel"),
        (REF_ACC, "acc"),
        (REF_JERK, "jerk"),
        (REF_SNAP, "snap"),
    ]:
        np.testing.assert_array_equal(arr[:, off : off + 3], vals[name])
    np.testing.assert_array_equal(arr[:, REF_YAW], 100.0)
    np.testing.assert_array_equal(arr[:, REF_YAW_RATE], 200.0)
    np.testing.assert_array_equal(arr[:, REF_YAW_ACC], 300.0)
    back = ReferenceSamples.from_array(t, arr)
    np.testing.assert_array_equal(back.as_array(), arr)
    assert len(back) == n
    with pytest.raises(ValueError):
        ReferenceSamples.from_array(t, arr[:, :17])


def test_trajectory3d_combines_components() -> None:
    pos = Lemniscate([0, 0, 1], 1.0, 0.5, 4.0, 2.0, duration=10.0)
    yaw = YawStep(0.0, 1.0, t0=2.0, duration=15.0)
    traj = Trajectory3D(pos, yaw)
    t = np.linspace(-1.0, 20.0, 77)
    s = traj.sample(t)
    p, y = pos.derivatives(t), yaw.derivatives(t)
    arr = traj.sample_array(t)
    np.testing.assert_array_equal(arr, s.as_array())
    np.testing.assert_array_equal(arr[:, REF_POS : REF_POS + 3], p.pos)
    np.testing.assert_array_equal(arr[:, REF_SNAP : REF_SNAP + 3], p.snap)
    np.testing.assert_array_equal(arr[:, REF_YAW], y.yaw)
    np.testing.assert_array_equal(arr[:, REF_YAW_ACC], y.yaw_acc)
    assert traj.end_time == 17.0
    # Default yaw is zero; a position reference alone samples with zero yaw.
    s2 = Trajectory3D(pos).sample(t)
    np.testing.assert_array_equal(s2.yaw, 0.0)
    np.testing.assert_array_equal(pos.sample(t).as_array(), s2.as_array())
    with pytest.raises(TypeError):
        Trajectory3D(yaw)  # type: ignore[arg-type]


def test_time_argument_handling() -> None:
    ref = Trajectory3D(Circle([0, 0, 1], 1.0, 4.0), ConstantYaw(0.1))
    assert len(ref.sample(1.0)) == 1
    assert ref.sample([0.0, 1.0, 2.0]).pos.shape == (3, 3)
    with pytest.raises(ValueError):
        ref.sample(np.zeros((2, 2)))
    with pytest.raises(ValueError):
        ref.sample([0.0, math.nan])


@pytest.mark.parametrize(
    "make",
    [
        lambda: Circle([0, 0, 0], -1.0, 2.0),
        lambda: Circle([0, 0, 0], 1.0, 0.0),
        lambda: Circle([0, 0], 1.0, 2.0),
        lambda: Circle([0, 0, 0], 1.0, 2.0, ramp_time=0.0),
        lambda: Helix([0, 0, 0], 1.0, 2.0, 0.1, ramp_time=2.0, duration=3.0),
        lambda: Lemniscate([0, 0, 0], 1.0, -1.0, 2.0),
        lambda: Waypoints([[0, 0, 0], [1, 1, 1]], [0.0, 0.0]),
        lambda: Waypoints([[0, 0, 0], [1, 1, 1]], [0.0, 1.0], "cubic"),  # type: ignore[arg-type]
        lambda: Waypoints([[0, 0, 0]], [0.0]),
        lambda: SmoothStep([0, 0, 0], [1, 1, 1], 0.0, 0.0),
        lambda: YawStep(0.0, 1.0, 0.0, -1.0),
        lambda: YawRate(1.0, ramp_time=-1.0),
    ],
)
def test_invalid_parameters_raise(make: Callable[[], object]) -> None:
    with pytest.raises(ValueError):
        make()
