"""Figure scaffolding in inches: a canvas, a header (title and controller legend) and a grid of
panels with fixed margins, on a whole figure (HTML) or on a part of an A4 page (PDF)."""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure, FigureBase
from matplotlib.lines import Line2D

from ..data import ReportData
from ..style import DIVERGED_COLOR, REF_STYLE
from ..style import tex_safe as _t

__all__ = ["PX_PER_IN", "Frame", "axis_px", "legend_handles", "new_figure"]

PX_PER_IN = 35  # envelope resolution: one min/max pair per 1/35 in of axis width


def new_figure(w: float, h: float, layout: Literal["constrained"] | None = None) -> Figure:
    fig = Figure(figsize=(w, h), layout=layout)
    FigureCanvasAgg(fig)
    return fig


def legend_handles(
    data: ReportData,
    controllers: list[str],
    case: str | None = None,
    *,
    ref: bool = False,
    markers: bool = True,
) -> tuple[list[Any], list[str]]:
    """Legend entries: the reference (dashed black), then each controller with its colour,
    line style and marker, and its divergence note."""
    handles: list[Any] = []
    labels: list[str] = []
    if ref:
        handles.append(Line2D([], [], **REF_STYLE))
        labels.append("reference")
    for c in controllers:
        st = data.styles[c]
        handles.append(
            Line2D([], [], color=st.color, ls=st.dash, lw=1.6, marker=st.marker if markers else "")
        )
        note = data.diverged_note(case, c) if case is not None else ""
        labels.append(_t(f"{c} ({note})" if note else c))
    if any(data.diverged_note(case, c) for c in controllers) if case is not None else False:
        handles.append(Line2D([], [], color=DIVERGED_COLOR, marker="x", ls=":", mew=1.5))
        labels.append("divergence")
    return handles, labels


@dataclass
class Frame:
    """A drawing area of ``w`` x ``h`` inches: a whole figure or a subfigure of a page."""

    fig: FigureBase
    w: float
    h: float
    top: float = 0.0  # inches used by the header

    def header(
        self,
        title: str,
        handles: tuple[list[Any], list[str]] | None = None,
        *,
        subtitle: str = "",
        max_cols: int = 7,
    ) -> None:
        """Bold title line, an optional grey subtitle (wrapped to the width) and, under them,
        the legend in as many columns as fit."""
        y = 0.06
        self.fig.text(
            0.5 / self.w,
            1.0 - y / self.h,
            _t(title),
            ha="left",
            va="top",
            fontsize=9.5,
            fontweight="bold",
        )
        y += 0.24
        if subtitle:
            lines = textwrap.wrap(subtitle, max(20, int((self.w - 0.7) / 0.058)))
            self.fig.text(
                0.5 / self.w,
                1.0 - y / self.h,
                _t("\n".join(lines)),
                ha="left",
                va="top",
                fontsize=7.5,
                color="#5f6368",
                linespacing=1.25,
            )
            y += 0.14 * len(lines) + 0.06
        if handles and handles[1]:
            hs, labels = handles
            entry = max(0.75 + 0.065 * len(lab) for lab in labels)
            fit = max(1, min(len(labels), max_cols, int((self.w - 0.6) // entry)))
            rows = math.ceil(len(labels) / fit)
            ncol = math.ceil(len(labels) / rows)
            self.fig.legend(
                hs,
                labels,
                loc="upper left",
                bbox_to_anchor=(0.45 / self.w, 1.0 - y / self.h),
                ncols=ncol,
                frameon=False,
                handlelength=3.2,
                columnspacing=1.4,
                borderaxespad=0.0,
            )
            y += 0.19 * rows + 0.08
        self.top = y

    def grid(
        self,
        nrows: int,
        ncols: int,
        *,
        top: float | None = None,
        bottom: float = 0.45,
        left: float = 0.75,
        right: float = 0.2,
        hspace: float = 0.3,
        wspace: float = 0.55,
        sharex: bool | Literal["col", "row", "all"] = False,
        sharey: bool | Literal["col", "row", "all"] = False,
        width_ratios: list[float] | None = None,
        height_ratios: list[float] | None = None,
    ) -> np.ndarray:
        """``nrows`` x ``ncols`` axes inside fixed margins [in] (spaces between panels in
        inches too, converted to matplotlib's fractions of the mean panel size)."""
        t = (self.top + 0.08) if top is None else top
        pw = (self.w - left - right - wspace * (ncols - 1)) / ncols
        ph = (self.h - t - bottom - hspace * (nrows - 1)) / nrows
        gs = self.fig.add_gridspec(
            nrows,
            ncols,
            left=left / self.w,
            right=1.0 - right / self.w,
            top=1.0 - t / self.h,
            bottom=bottom / self.h,
            wspace=wspace / max(pw, 0.1),
            hspace=hspace / max(ph, 0.1),
            width_ratios=width_ratios,
            height_ratios=height_ratios,
        )
        axes: np.ndarray = gs.subplots(sharex=sharex, sharey=sharey, squeeze=False)
        return axes


def axis_px(ax: Axes) -> int:
    """Width of an axes in envelope pixels (display units are 1/dpi in)."""
    dpi = float(ax.figure.dpi) if ax.figure is not None else 100.0
    return max(50, int(ax.bbox.width / dpi * PX_PER_IN))
