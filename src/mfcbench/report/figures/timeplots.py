"""Time-history figures of one case (sample 0): tracking (XY plane, altitude, heading), error
norms on log axes, and small multiples (one row or panel per controller, shared axes) of the
control inputs and the rotor speeds with their saturation limits.

Every curve is a vector polyline reduced to its per-pixel min/max envelope
(:func:`mfcbench.report.style.envelope`), so spikes survive and files stay small. Controllers
keep their colour, line style and marker; a diverged run ends with a black cross and a dotted
line at the divergence time, and the axis ranges follow the runs that did not diverge.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.ticker import LogLocator, MaxNLocator
from numpy.typing import NDArray

from ..data import ReportData, fmt_num
from ..style import DIVERGED_COLOR, REF_STYLE, ControllerStyle, envelope
from ..style import tex_safe as _t
from .layout import Frame, axis_px, legend_handles

__all__ = [
    "draw_errors",
    "draw_inputs",
    "draw_rotors",
    "draw_tracking",
    "errors_height",
    "inputs_height",
    "rotors_height",
    "tracking_height",
]

Series = Callable[[pd.DataFrame], NDArray[np.float64]]
LIMIT_STYLE = {"color": "#444444", "ls": (0, (2, 2)), "lw": 0.8}


def histories(data: ReportData, case: str) -> dict[str, pd.DataFrame]:
    return {c: data.history(case, c, 0) for c in data.history_controllers(case, 0)}


def _reference(data: ReportData, case: str, hist: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """The reference columns of the longest non-diverged run (all controllers share them)."""
    ok = [c for c in hist if diverged_at(data, case, c) is None]
    return max((hist[c] for c in (ok or list(hist))), key=len)


def diverged_at(data: ReportData, case: str, ctrl: str) -> float | None:
    """Divergence time of sample 0 (NaN when unknown), None when it did not diverge."""
    for s, t in data.diverged_runs(case, ctrl):
        if s == 0:
            return t if t is not None else math.nan
    return None


def col(name: str) -> Series:
    def get(h: pd.DataFrame) -> NDArray[np.float64]:
        if name not in h:
            return np.full(len(h), np.nan)
        return h[name].to_numpy(dtype=float)

    return get


def _heading_deg(name: str) -> Series:
    def get(h: pd.DataFrame) -> NDArray[np.float64]:
        v = col(name)(h)
        ok = np.isfinite(v)
        out = np.full_like(v, np.nan)
        out[ok] = np.degrees(np.unwrap(v[ok]))
        return out

    return get


def _pos_error(h: pd.DataFrame) -> NDArray[np.float64]:
    e = [col(f"{c}_ref")(h) - col(c)(h) for c in ("x", "y", "z")]
    return np.asarray(np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2))


def _heading_error(h: pd.DataFrame) -> NDArray[np.float64]:
    e = col("psi_ref")(h) - col("psi")(h)
    return np.asarray(np.abs(np.degrees((e + math.pi) % (2 * math.pi) - math.pi)))


def _markers(
    ax: Axes, t: NDArray[np.float64], y: NDArray[np.float64], k: int, n: int, st: ControllerStyle
) -> None:
    """Six markers per line at staggered times (greyscale and colour-blind readers)."""
    if t.size < 2:
        return
    span = t[-1] - t[0]
    tm = t[0] + span * (np.arange(6) + (k + 0.5) / max(n, 1)) / 6.0
    ym = np.interp(tm, t, y)
    ax.plot(tm, ym, ls="", marker=st.marker, color=st.color, ms=3.6, mec="white", mew=0.4)


def _line(
    ax: Axes,
    data: ReportData,
    case: str,
    ctrl: str,
    t: NDArray[np.float64],
    y: NDArray[np.float64],
    *,
    k: int = 0,
    n: int = 1,
    markers: bool = True,
    lw: float = 1.0,
    color: str | None = None,
    solid: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    st = data.styles[ctrl]
    te, ye = envelope(t, y, axis_px(ax))
    ax.plot(te, ye, color=color or st.color, ls="-" if solid else st.dash, lw=lw)
    if markers:
        _markers(ax, te, ye, k, n, st)
    return te, ye


def _divergence_mark(
    ax: Axes, at: float | None, te: NDArray[np.float64], ye: NDArray[np.float64]
) -> tuple[float, float] | None:
    if at is None:
        return None
    if not math.isnan(at):
        ax.axvline(at, color=DIVERGED_COLOR, ls=":", lw=0.9)
    return (float(te[-1]), float(ye[-1])) if te.size else None


def _clip_ends(ax: Axes, ends: list[tuple[float, float]], log: bool = False) -> None:
    lo, hi = ax.get_ylim()
    for t_end, y_end in ends:
        y = min(max(y_end, lo), hi)
        ax.plot([t_end], [y], "x", color=DIVERGED_COLOR, ms=7, mew=1.8, clip_on=False, zorder=5)


def _range(values: list[NDArray[np.float64]], pad: float = 0.08) -> tuple[float, float] | None:
    v = np.concatenate([x[np.isfinite(x)] for x in values]) if values else np.zeros(0)
    if not v.size:
        return None
    lo, hi = float(v.min()), float(v.max())
    span = hi - lo if hi > lo else max(abs(hi), 1e-6)
    return lo - pad * span, hi + pad * span


def _time_axes(ax: Axes, last: bool) -> None:
    ax.xaxis.set_major_locator(MaxNLocator(7))
    ax.yaxis.set_major_locator(MaxNLocator(5))
    if last:
        ax.set_xlabel("t [s]")
        ax.xaxis.set_tick_params(labelbottom=True)


def _sampling_note(data: ReportData, case: str) -> str:
    period = data.case_info(case).get("history_period_s")
    dts = [float(c["dt_s"]) for c in data.manifest.get("controllers", []) if "dt_s" in c]
    if period is None or not dts:
        return ""
    text = f"Stored every {1e3 * float(period):.3g} ms, controller period {1e3 * min(dts):.3g} ms"
    if float(period) > min(dts) * 1.0001:
        text += " (coarser than the controller: samples skipped)"
    return text + "."


# ---- tracking ----------------------------------------------------------------------------------


def tracking_height(w: float, n_ctrl: int) -> float:
    return 0.5 + 0.19 * math.ceil(n_ctrl / 5) + 0.55 * w


def draw_tracking(frame: Frame, data: ReportData, case: str) -> None:
    """XY plane (equal axes) beside altitude z(t) and heading psi(t), reference dashed."""
    hist = histories(data, case)
    ref = _reference(data, case, hist)
    ctrls = list(hist)
    frame.header(f"{case}: tracking (sample 0)", legend_handles(data, ctrls, case, ref=True))
    top = frame.top + 0.1
    gs = frame.fig.add_gridspec(
        2,
        2,
        left=0.7 / frame.w,
        right=1.0 - 0.2 / frame.w,
        top=1.0 - top / frame.h,
        bottom=0.45 / frame.h,
        width_ratios=[1.0, 1.25],
        wspace=0.22,
        hspace=0.12,
    )
    ax_xy = frame.fig.add_subplot(gs[:, 0])
    ax_z = frame.fig.add_subplot(gs[0, 1])
    ax_psi = frame.fig.add_subplot(gs[1, 1], sharex=ax_z)
    # XY plane: the path is not a time series; draw it at a fixed stride of about 1000 points
    keep: list[NDArray[np.float64]] = []
    rx, ry = col("x_ref")(ref), col("y_ref")(ref)
    ax_xy.plot(rx, ry, **REF_STYLE, zorder=4)
    keep += [np.column_stack([rx, ry])]
    for ctrl, h in hist.items():
        st = data.styles[ctrl]
        x, y = col("x")(h), col("y")(h)
        ok = np.isfinite(x) & np.isfinite(y)
        x, y = x[ok], y[ok]
        step = max(1, x.size // 1000)
        ax_xy.plot(x[::step], y[::step], color=st.color, ls=st.dash, lw=1.0)
        if x.size:
            ax_xy.plot(x[-1], y[-1], ls="", marker=st.marker, color=st.color, ms=4)
        if diverged_at(data, case, ctrl) is None:
            keep.append(np.column_stack([x, y]))
        elif x.size:
            ax_xy.plot(x[-1], y[-1], "x", color=DIVERGED_COLOR, ms=7, mew=1.8, zorder=5)
    pts = np.concatenate(keep)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if pts.size:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        c, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2 * 1.1, 1e-3)
        ax_xy.set_xlim(c[0] - half, c[0] + half)
        ax_xy.set_ylim(c[1] - half, c[1] + half)
    ax_xy.set_aspect("equal", adjustable="box")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.set_title("XY plane (marker: end of run)", loc="left")
    for ax, name, value, ref_value in (
        (ax_z, "altitude z [m]", col("z"), col("z_ref")),
        (ax_psi, "heading ψ [deg]", _heading_deg("psi"), _heading_deg("psi_ref")),
    ):
        tr = col("t")(ref)
        yr = ref_value(ref)
        keep_v = [yr]
        ends = []
        for k, (ctrl, h) in enumerate(hist.items()):
            te, ye = _line(ax, data, case, ctrl, col("t")(h), value(h), k=k, n=len(hist))
            end = _divergence_mark(ax, diverged_at(data, case, ctrl), te, ye)
            if end is None:
                keep_v.append(ye)
            else:
                ends.append(end)
        te, ye = envelope(tr, yr, axis_px(ax))
        ax.plot(te, ye, **REF_STYLE, zorder=4)
        r = _range(keep_v)
        if r:
            ax.set_ylim(*r)
        _clip_ends(ax, ends)
        ax.set_ylabel(name)
        _time_axes(ax, ax is ax_psi)
    ax_z.xaxis.set_tick_params(labelbottom=False)


# ---- errors ------------------------------------------------------------------------------------


def errors_height(w: float, n_ctrl: int) -> float:
    return 0.5 + 0.19 * math.ceil(n_ctrl / 5) + 0.4 + 0.75 + 2 * 1.7


RMS_WINDOW_S = 0.5


def moving_rms(
    t: NDArray[np.float64], y: NDArray[np.float64], window_s: float
) -> NDArray[np.float64]:
    """Centred moving RMS over ``window_s`` (samples assumed equally spaced; NaN stays NaN)."""
    if t.size < 2:
        return y.copy()
    dt = float(np.nanmedian(np.diff(t)))
    k = max(1, round(window_s / dt)) if dt > 0 else 1
    sq = np.where(np.isfinite(y), y * y, 0.0)
    n = np.isfinite(y).astype(float)
    kern = np.ones(k)
    num = np.convolve(sq, kern, mode="same")
    den = np.convolve(n, kern, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.sqrt(num / den)
    out[~np.isfinite(y)] = np.nan
    return out


def draw_errors(frame: Frame, data: ReportData, case: str) -> None:
    """3-D position error norm and absolute heading error over time, on log axes: the
    instantaneous value faint, its moving RMS as the controller's line."""
    hist = histories(data, case)
    ctrls = list(hist)
    frame.header(
        f"{case}: tracking errors (sample 0, log scale)",
        legend_handles(data, ctrls, case),
        subtitle=f"Lines: {RMS_WINDOW_S:g} s centred moving RMS; faint: instantaneous value.",
    )
    axes = frame.grid(2, 1, sharex=True, hspace=0.25).ravel()
    for ax, name, fn, floor in (
        (axes[0], "|e_pos| [m]", _pos_error, 1e-6),
        (axes[1], "|e_ψ| [deg]", _heading_error, 1e-4),
    ):
        keep: list[NDArray[np.float64]] = []
        ends = []
        for k, (ctrl, h) in enumerate(hist.items()):
            t = col("t")(h)
            y = fn(h)
            st = data.styles[ctrl]
            # faint context: an envelope of a third of the resolution (its columns still keep
            # every extreme), a third of the bytes of the noisiest curves of the report
            te, ye = envelope(t, np.where(y > floor, y, floor), axis_px(ax) // 3)
            ax.plot(te, ye, color=st.color, lw=0.4, alpha=0.28)
            rms = moving_rms(t, y, RMS_WINDOW_S)
            te, ye = _line(
                ax, data, case, ctrl, t, np.where(rms > floor, rms, floor), k=k, n=len(hist), lw=1.1
            )
            end = _divergence_mark(ax, diverged_at(data, case, ctrl), te, ye)
            if end is None:
                keep.append(ye)
            else:
                ends.append(end)
        ax.set_yscale("log")
        v = np.concatenate(keep) if keep else np.zeros(0)
        v = v[np.isfinite(v) & (v > floor)]
        if v.size:
            hi = float(v.max())
            lo = max(float(np.percentile(v, 1.0)), hi * 1e-5)
            ax.set_ylim(lo / 2.0, hi * 2.0)
        ax.yaxis.set_major_locator(LogLocator(numticks=8))
        _clip_ends(ax, ends, log=True)
        ax.set_ylabel(name)
        ax.xaxis.set_major_locator(MaxNLocator(8))
    axes[-1].set_xlabel("t [s]")


# ---- small multiples: inputs and rotor speeds -------------------------------------------------

_INPUTS = (
    ("u_z", "u_z [N]"),
    ("u_phi", "u_φ [N m]"),
    ("u_theta", "u_θ [N m]"),
    ("u_psi", "u_ψ [N m]"),
)


def inputs_height(w: float, n_ctrl: int) -> float:
    return 0.5 + 0.3 + 0.9 + n_ctrl * 1.0


def _limits(data: ReportData, case: str) -> dict[str, Any]:
    lim: dict[str, Any] = data.case_info(case).get("limits") or {}
    return lim


def draw_inputs(frame: Frame, data: ReportData, case: str) -> None:
    """One row per controller, one column per input (shared y per column), the reach of each
    input at the rotor speed limits dashed (noted in the column title when off scale)."""
    hist = histories(data, case)
    ctrls = list(hist)
    note = _sampling_note(data, case)
    frame.header(
        f"{case}: control inputs as applied (sample 0)",
        subtitle="One row per controller, shared axes per column; dashed: the reach of each "
        f"input with every rotor at a speed limit. {note}",
    )
    axes = frame.grid(
        len(ctrls),
        4,
        top=frame.top + 0.42,
        sharex=True,
        sharey="col",
        left=0.95,
        hspace=0.12,
        wspace=0.5,
        bottom=0.45,
    )
    lim = _limits(data, case)
    u_min, u_max = lim.get("u_min"), lim.get("u_max")
    for j, (name, label) in enumerate(_INPUTS):
        keep: list[NDArray[np.float64]] = []
        ends: list[tuple[Axes, tuple[float, float]]] = []
        for i, ctrl in enumerate(ctrls):
            ax = axes[i, j]
            h = hist[ctrl]
            te, ye = _line(
                ax, data, case, ctrl, col("t")(h), col(name)(h), markers=False, lw=0.7, solid=True
            )
            end = _divergence_mark(ax, diverged_at(data, case, ctrl), te, ye)
            if end is None:
                keep.append(ye)
            else:
                ends.append((ax, end))
        r = _range(keep)
        title = label
        if r is not None:
            lo, hi = r
            span = hi - lo
            off = []
            for bound in (u_min[j] if u_min else None, u_max[j] if u_max else None):
                if bound is None:
                    continue
                if lo - 1.0 * span <= bound <= hi + 1.0 * span:
                    lo, hi = min(lo, bound - 0.05 * span), max(hi, bound + 0.05 * span)
                    for i in range(len(ctrls)):
                        axes[i, j].axhline(bound, **LIMIT_STYLE)
                else:
                    off.append(fmt_num(bound, 3))
            axes[0, j].set_ylim(lo, hi)
            if off:
                symmetric = len(off) == 2 and off[0] == "-" + off[1]
                title += f"\nlimits {'±' + off[1] if symmetric else ' / '.join(off)} off scale"
        axes[0, j].set_title(title, loc="left", fontsize=7.5)
        for ax, end in ends:
            _clip_ends(ax, [end])
    for i, ctrl in enumerate(ctrls):
        axes[i, 0].set_ylabel(_t(ctrl), color=data.styles[ctrl].color, fontweight="bold")
        for j in range(4):
            ax = axes[i, j]
            ax.yaxis.set_major_locator(MaxNLocator(3))
            ax.xaxis.set_major_locator(MaxNLocator(5))
            if i == len(ctrls) - 1:
                ax.set_xlabel("t [s]")


def rotors_height(w: float, n_ctrl: int) -> float:
    ncols = min(3, max(1, n_ctrl))
    return 0.5 + 0.3 + 0.75 + math.ceil(n_ctrl / ncols) * 1.55


def draw_rotors(frame: Frame, data: ReportData, case: str) -> None:
    """One panel per controller (shared axes): every rotor speed, darkest = rotor 1, and the
    speed limits omega_min, omega_max dashed."""
    hist = histories(data, case)
    ctrls = list(hist)
    note = _sampling_note(data, case)
    lim = _limits(data, case)
    w_lo, w_hi = lim.get("omega_min_rad_s"), lim.get("omega_max_rad_s")
    limits = ""
    if w_lo is not None and w_hi is not None:
        limits = (
            f" Dashed: speed limits {fmt_num(float(w_lo), 4)} and {fmt_num(float(w_hi), 4)} rad/s."
        )
    frame.header(
        f"{case}: rotor speeds (sample 0)",
        subtitle=f"One panel per controller, shared axes; every rotor, rotor 1 darkest.{limits} "
        f"{note}",
    )
    ncols = min(3, max(1, len(ctrls)))
    nrows = math.ceil(len(ctrls) / ncols)
    axes = frame.grid(
        nrows,
        ncols,
        top=frame.top + 0.3,
        sharex=True,
        sharey=True,
        hspace=0.35,
        wspace=0.25,
        left=0.7,
    )
    keep: list[NDArray[np.float64]] = []
    flat = axes.ravel()
    ends_of: dict[int, list[tuple[float, float]]] = {}
    for k_ax, (ax, ctrl) in enumerate(zip(flat, ctrls, strict=False)):
        h = hist[ctrl]
        n = sum(1 for c in h.columns if str(c).startswith("omega_"))
        st = data.styles[ctrl]
        ends: list[tuple[float, float]] = []
        for r in range(n):
            shade = _shade(st.color, r / max(n - 1, 1) * 0.6)
            te, ye = _line(
                ax,
                data,
                case,
                ctrl,
                col("t")(h),
                col(f"omega_{r + 1}")(h),
                markers=False,
                lw=0.6,
                color=shade,
                solid=True,
            )
            end = _divergence_mark(ax, diverged_at(data, case, ctrl), te, ye)
            if end is None:
                keep.append(ye)
            else:
                ends.append(end)
        ax.set_title(_t(ctrl), loc="left", color=st.color)
        for bound in (w_lo, w_hi):
            if bound is not None:
                ax.axhline(float(bound), **LIMIT_STYLE)
        ends_of[k_ax] = ends
    bounds = [np.array([float(b)]) for b in (w_lo, w_hi) if b is not None]
    y_range = _range(keep + bounds, pad=0.04)
    if y_range:
        flat[0].set_ylim(*y_range)
    for k_ax, ax in enumerate(flat[: len(ctrls)]):
        _clip_ends(ax, ends_of.get(k_ax, []))
        ax.xaxis.set_major_locator(MaxNLocator(6))
        ax.yaxis.set_major_locator(MaxNLocator(4))
    for ax in flat[len(ctrls) :]:
        ax.set_visible(False)
    for k, ax in enumerate(flat[: len(ctrls)]):
        if k % ncols == 0:
            ax.set_ylabel("Ω [rad/s]")
        if k >= len(ctrls) - ncols:
            ax.set_xlabel("t [s]")
            ax.xaxis.set_tick_params(labelbottom=True)


def _shade(color: str, amount: float) -> str:
    """``color`` mixed with white by ``amount`` in [0, 1]."""
    c = color.lstrip("#")
    rgb = [int(c[i : i + 2], 16) for i in (0, 2, 4)]
    mixed = [round(v + (255 - v) * amount) for v in rgb]
    return "#" + "".join(f"{v:02x}" for v in mixed)
