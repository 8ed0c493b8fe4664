"""Compact inline SVG: the same points, fewer bytes."""

from __future__ import annotations

import io
import re

import pytest

from mfcbench.report.svgcompact import PATH_DECIMALS, compact_d, compact_svg

_TOKEN = re.compile(r"[A-Za-z]|-?(?:\d+\.?\d*|\.\d+)")
_ARITY = {"m": 2, "l": 2, "q": 4, "c": 6, "z": 0}


def absolute(d: str) -> list[tuple[str, list[float]]]:
    """An independent reader of SVG path data (absolute and relative M L Q C Z with implicit
    repetition): (command, absolute coordinates) per segment."""
    tokens = _TOKEN.findall(d)
    out: list[tuple[str, list[float]]] = []
    x = y = 0.0
    sx = sy = 0.0
    cmd = ""
    i = 0
    while i < len(tokens):
        if tokens[i].isalpha():
            cmd = tokens[i]
            i += 1
            if cmd in "zZ":
                out.append(("Z", []))
                x, y = sx, sy
                continue
        n = _ARITY[cmd.lower()]
        vals = [float(v) for v in tokens[i : i + n]]
        i += n
        rel = cmd.islower()
        pts = [v + ((x if j % 2 == 0 else y) if rel else 0.0) for j, v in enumerate(vals)]
        out.append((cmd.upper(), pts))
        x, y = pts[-2], pts[-1]
        if cmd in "Mm":
            sx, sy = x, y
            cmd = "l" if rel else "L"
    return out


def test_relative_path_has_the_rounded_points() -> None:
    d = (
        "M 84.04 392.0 L 84.44 333.0 L 85.0 359.5 L 86.1 -12.46 z "
        "M 10 10 C 11.111 12.222 13.333 14.444 15.555 16.666 Q 17.77 18.88 19.99 20.01 L 1 1"
    )
    got = absolute(compact_d(d))
    want = [
        (c, [round(v * 10**PATH_DECIMALS) / 10**PATH_DECIMALS for v in p]) for c, p in absolute(d)
    ]
    assert [c for c, _ in got] == [c for c, _ in want]
    for (_, p), (_, q) in zip(got, want, strict=True):
        assert p == pytest.approx(q, abs=1e-9)


def test_points_on_a_straight_run_and_repeats_are_dropped_turns_kept() -> None:
    # (1,0) and (2,0) lie on the way from (0,0) to (3,0); (3,0) repeats; (2,0) after (3,0)
    # turns back and must stay, as must the lone zero-length subpath (a dot with round caps)
    d = "M 0 0 L 1 0 L 2 0 L 3 0 L 3 0 L 2 0 L 2 5 M 7 7 L 7 7"
    pts = [tuple(p) for _, p in absolute(compact_d(d))]
    assert pts == [(0, 0), (3, 0), (2, 0), (2, 5), (7, 7), (7, 7)]


def test_decimals_and_short_syntax() -> None:
    out = compact_d("M 0.123456 -0.987654 L 100.05 -200.04 L 0.5 0.5")
    numbers = re.findall(r"-?[\d.]+", out)
    assert all(len(n.split(".")[1]) <= PATH_DECIMALS for n in numbers if "." in n)
    # no separator before a minus sign, no leading zero, no trailing ".0"
    assert out == "M.1-1l99.9-199-99.5 200.5"
    assert compact_d("M 1 1 A 2 2 0 0 1 3 3") == "M 1 1 A 2 2 0 0 1 3 3"  # not matplotlib's


def test_svg_styles_become_classes_and_ids_stay_resolved() -> None:
    svg = (
        '<svg xmlns="http://www.w3.org/2000/svg"><defs><style type="text/css">'
        "*{stroke-linecap: butt}</style></defs>\n"
        '  <g id="figure_1">\n'
        '   <g id="line2d_1"><path d="M 0 0 L 1.23456 1" clip-path="url(#p0a)" '
        'style="fill: none; stroke-opacity: 0.28"/>\n'
        '   <path d="M 0 1 L 2 2" clip-path="url(#p0a)" style="fill: none; stroke-opacity: 0.28"/>'
        '</g>\n  </g>\n <text x="1.23456" y="2" style="font-size: 7px" '
        'transform="rotate(-0 1.23456 2)"> a b </text>'
        '<defs><clipPath id="p0a"><rect x="0.004" y="0" width="10.2649" height="5"/>'
        "</clipPath></defs></svg>"
    )
    out = compact_svg(svg, "k0")
    assert out.count('class="k0_0"') == 2 and ".k0_0{fill:none;stroke-opacity:0.28}" in out
    assert 'style="font-size: 7px"' in out  # used once: kept inline
    assert "figure_1" not in out and "<g>" not in out
    assert "rotate" not in out and 'x="1.2"' in out and 'width="10.3"' in out
    assert "> a b </text>" in out  # text keeps its spaces
    ids = re.findall(r'\bid="([^"]+)"', out)
    assert ids and set(re.findall(r"url\(#([^)]+)\)", out)) <= set(ids)
    assert out.count("clip-path=") == 1  # both paths in one clipped group


def test_long_data_path_in_whole_tenths_under_scale() -> None:
    pts = [(round(i * 0.73, 6), round((i % 2) * 3.31 + 50.0, 6)) for i in range(80)]
    d = "M " + " L ".join(f"{x:.6f} {y:.6f}" for x, y in pts)
    style = "fill: none; stroke: #0072b2; stroke-dasharray: 4.44,1.11; stroke-width: 0.7"
    svg = (
        '<svg><defs><style type="text/css">*{}</style></defs>'
        f'<path d="{d}" clip-path="url(#p1)" style="{style}"/>'
        '<defs><clipPath id="p1"><rect x="0" y="0" width="60" height="60"/></clipPath></defs>'
        "</svg>"
    )
    out = compact_svg(svg, "k")
    m = re.search(r'<g clip-path="url\(#(\w+)\)"><path transform="scale\(\.1\)" d="([^"]*)"', out)
    assert m and f'id="{m[1]}"' in out  # the clip on a group, in the unscaled user space
    assert "." not in m[2]
    got = [v / 10 for _, p in absolute(m[2]) for v in p]
    assert got == pytest.approx([round(v * 10) / 10 for p in pts for v in p])
    # line width and dashes in the scaled user space: the same on the page
    assert "stroke-width: 7" in out and "stroke-dasharray: 44.4,11.1" in out


def _segments(d: str) -> set[tuple[float, ...]]:
    """The straight segments of path data, endpoints rounded to the compact decimals."""
    out = set()
    prev: list[float] | None = None
    for cmd, p in absolute(d):
        if cmd == "L" and prev is not None:
            out.add(tuple(round(v, PATH_DECIMALS) for v in (*prev, *p)))
        prev = p if cmd in "ML" else None
    return out


def test_axis_furniture_is_one_grid_path_and_one_tick_path_per_axis() -> None:
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.figure import Figure

    from mfcbench.report.style import render_context

    with render_context("t"):
        fig = Figure(figsize=(4, 3))
        FigureCanvasSVG(fig)
        axes = fig.subplots(1, 2)
        for ax in axes:
            ax.plot([0, 1, 2], [0, 1, 0.5])
        buf = io.StringIO()
        fig.savefig(buf, format="svg")
    raw = buf.getvalue()
    out = compact_svg(raw, "k")
    # tick marks of the raw SVG: its marker (one straight line) translated to every <use>
    markers = {
        m[1]: [(c, p) for c, p in absolute(m[2])]
        for m in re.finditer(r'<path id="([^"]+)" d="([^"]*)"', raw)
    }
    raw_ticks = set()
    for ref, x, y in re.findall(r'<use xlink:href="#([^"]+)" x="([^"]+)" y="([^"]+)"', raw):
        (_, a), (_, b) = markers[ref]
        pts = (a[0] + float(x), a[1] + float(y), b[0] + float(x), b[1] + float(y))
        raw_ticks.add(tuple(round(v, PATH_DECIMALS) for v in pts))
    raw_grid = set().union(
        *(
            _segments(d)
            for d in re.findall(
                r'<path d="([^"]*)" clip-path="[^"]*" style="[^"]*'
                r"stroke-opacity: 0.35",
                raw,
            )
        )
    )
    assert len(raw_ticks) >= 16 and len(raw_grid) >= 16
    assert "<use" not in out  # every tick mark drawn by a path
    tick_cls = re.findall(r"\.(k_\d+)\{stroke:#000000;stroke-width:0\.8\}", out)
    grid_cls = re.findall(r"\.(k_\d+)\{[^}]*stroke-opacity:0\.35", out)
    assert len(tick_cls) == len(grid_cls) == 1
    ticks = re.findall(rf'<path d="([^"]*)" class="{tick_cls[0]}"', out)
    grids = re.findall(rf'<path d="([^"]*)"[^>]* class="{grid_cls[0]}"', out)
    # one path per axis (two x and two y axes), the same segments as before
    assert len(ticks) == len(grids) == 4
    got_ticks = set().union(*(_segments(d) for d in ticks))
    got_grid = set().union(*(_segments(d) for d in grids))
    assert got_ticks == raw_ticks and got_grid == raw_grid
    # the four spines of each axes: one path each, four segments
    spines = [d for d in re.findall(r'<path d="([^"]*)" class="k_\d+"', out) if d.count("M") == 4]
    assert len(spines) >= 2
