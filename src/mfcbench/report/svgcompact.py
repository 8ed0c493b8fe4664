"""Smaller inline SVG with the same drawing, for matplotlib's SVG output.

matplotlib writes every path coordinate with six decimals in absolute form, every number of
an attribute with six decimals, and one ``style`` attribute per element. :func:`compact_svg`
rewrites that markup without changing what is drawn:

- path data rounded to :data:`PATH_DECIMALS` decimals of a point (0.1 pt = 0.035 mm, below a
  screen pixel or a printer dot) and written in relative commands (``m l c q``) computed from
  the rounded points, so nothing drifts; a line point exactly on the straight segment between
  its neighbours (same direction) and a repeated point are dropped (the drawing, dashes
  included, is the same); no separator before a minus sign, no leading zero;
- positions and sizes outside paths (``x y width height transform``: text positions, marker
  offsets, clip rectangles) rounded to :data:`ATTR_DECIMALS` decimals; identity rotations
  dropped (styles, e.g. opacities, are kept as they are);
- styles that occur more than once become classes of one ``<style>`` rule each (names start
  with the figure's prefix, so figures in one page do not clash);
- no style on a marker ``<use>`` whose marker path has that style itself, and the one style
  of a line's markers on their group;
- the furniture of each axis (matplotlib's ``matplotlib.axis_N`` group: one grid line, one
  tick mark ``<use>`` and one label per tick) as one path of all its grid lines (per clip and
  style) and one path of all its tick marks (the marker translated to each tick), before the
  labels: the same lines (grid lines, inside the axes, and tick marks, outside, do not
  overlap), except that translucent grid lines crossing each other are composited once;
- adjacent opaque paths of the same style and clip (the four spines of an axes) as one path;
- adjacent groups of the same clip path as one;
- no ids on groups that nothing refers to (matplotlib names every group), short ids for the
  rest (clip paths, markers), no groups without attributes, no white space between tags
  outside text elements.
"""

from __future__ import annotations

import re
from html import unescape

__all__ = ["ATTR_DECIMALS", "PATH_DECIMALS", "compact_d", "compact_svg"]

PATH_DECIMALS = 1  # path coordinates [pt]
ATTR_DECIMALS = 1  # positions and sizes outside paths [pt]

_SCALE = 10**PATH_DECIMALS
_TOKEN = re.compile(r"[A-Za-z]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_ARITY = {"M": 2, "L": 2, "Q": 4, "C": 6, "Z": 0}
_PATH_D = re.compile(r'(<path\b(?![^>]*\btransform=)[^>]*?\bd=")([^"]*)(")')
_TAG = re.compile(r"<[^>]+>")
_LONG_NUMBER = re.compile(rf"-?\d+\.\d{{{ATTR_DECIMALS + 1},}}")
_POSITION = re.compile(r'(\s(?:x|y|width|height|transform)=")([^"]*)"')
_IDENTITY_ROTATE = re.compile(r'\s+transform="rotate\(-?0(?:\.0+)? [^")]*\)"')
_STYLE_ATTR = re.compile(r'\bstyle="([^"]*)"')
_G_ID = re.compile(r'<g id="([^"]+)"')
_STYLE_OPEN = re.compile(r'<style type="text/css">')
_ID_DEF = re.compile(r'\bid="([^"]+)"')
_ID_USE = re.compile(r'(\bid="|url\(#|href="#)([^")]+)')
_GROUP = re.compile(r"<g\b[^>]*>|</g>")
_SPACE = re.compile(r"(<text\b.*?</text>)\s*|>\s+(?=<)", re.DOTALL)
_MARKER_GROUP = re.compile(r"<g\b([^>]*)>((?:\s*<use\b[^>]*/>)+)\s*</g>")
_CLIPPED = re.compile(r'<(?:path|use)\b[^>]*?( clip-path="[^"]*")[^>]*/>')


def _num(v: int, integer: bool = False) -> str:
    """A rounded coordinate (in units of 10^-PATH_DECIMALS pt) as short SVG number text, in
    points or (``integer``) in those units."""
    if integer:
        return str(v)
    sign = "-" if v < 0 else ""
    q, r = divmod(abs(v), _SCALE)
    if not r:
        return f"{sign}{q}"
    frac = f"{r:0{PATH_DECIMALS}d}".rstrip("0")
    return f"{sign}{q}.{frac}" if q else f"{sign}.{frac}"


def _join(values: list[int], integer: bool = False) -> str:
    """Numbers separated by a space, none before a minus sign."""
    out = ""
    for v in values:
        t = _num(v, integer)
        out += t if not out or t[0] == "-" else " " + t
    return out


def _parse(d: str) -> list[tuple[str, list[int]]] | None:
    """(command, absolute rounded coordinates) per segment, or None when ``d`` holds anything
    but matplotlib's absolute M, L, Q, C, z."""
    tokens = _TOKEN.findall(d)
    segs: list[tuple[str, list[int]]] = []
    i = 0
    cmd = ""
    while i < len(tokens):
        tok = tokens[i]
        if tok.isalpha():
            cmd = tok.upper()
            if tok not in "MLQCzZ":
                return None
            i += 1
            if cmd == "Z":
                segs.append(("Z", []))
                continue
        elif not cmd or cmd == "Z":
            return None
        n = _ARITY[cmd]
        vals = tokens[i : i + n]
        if len(vals) != n or any(v.isalpha() for v in vals):
            return None
        segs.append((cmd, [round(float(v) * _SCALE) for v in vals]))
        i += n
        if cmd == "M":
            cmd = "L"  # further pairs after a moveto are linetos
    return segs


def _keep_line(prev: tuple[int, int], cur: tuple[int, int], nxt: tuple[int, int]) -> bool:
    """False when ``cur`` lies on the segment prev -> nxt going the same way (or repeats)."""
    ax, ay = cur[0] - prev[0], cur[1] - prev[1]
    bx, by = nxt[0] - cur[0], nxt[1] - cur[1]
    if ax == 0 and ay == 0:
        return False
    return ax * by - ay * bx != 0 or ax * bx + ay * by < 0


def _simplify(segs: list[tuple[str, list[int]]]) -> list[tuple[str, list[int]]]:
    """Drop line points that do not change the drawing (see :func:`_keep_line`)."""
    out: list[tuple[str, list[int]]] = []
    for k, (cmd, v) in enumerate(segs):
        if cmd == "L" and out and k + 1 < len(segs) and segs[k + 1][0] == "L":
            prev = out[-1][1][-2:] if out[-1][1] else None
            if prev is not None and out[-1][0] in "ML":
                nxt = segs[k + 1][1]
                if not _keep_line((prev[0], prev[1]), (v[0], v[1]), (nxt[0], nxt[1])):
                    continue
        out.append((cmd, v))
    return out


def compact_d(d: str, integer: bool = False) -> str:
    """Path data rounded to PATH_DECIMALS and written relatively (see the module docstring);
    unchanged when it is not matplotlib's plain absolute path syntax. ``integer``: in whole
    units of 10^-PATH_DECIMALS pt (for a path drawn with ``transform="scale(...)"``)."""
    segs = _parse(d)
    if segs is None:
        return d
    return _write(_simplify(segs), integer)


def _write(segs: list[tuple[str, list[int]]], integer: bool) -> str:
    parts: list[str] = []
    x = y = 0
    start = (0, 0)
    last = ""
    for k, (cmd, v) in enumerate(segs):
        if cmd == "Z":
            parts.append("z")
            x, y = start
            last = "z"
            continue
        rel = [c - (x if j % 2 == 0 else y) for j, c in enumerate(v)]
        letter = "M" if k == 0 else cmd.lower()
        if (letter == last and letter != "m") or (letter == "l" and last == "m"):
            # implicit repetition (pairs after a relative moveto are relative linetos)
            body = _join(rel, integer)
            parts[-1] += body if body[0] == "-" else " " + body
        else:
            parts.append(letter + _join(rel, integer))
        last = letter
        x, y = v[-2], v[-1]
        if cmd == "M":
            start = (x, y)
    return "".join(parts)


def _round_number(m: re.Match[str]) -> str:
    s = f"{float(m[0]):.{ATTR_DECIMALS}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _round_tag(m: re.Match[str]) -> str:
    return _POSITION.sub(lambda a: a[1] + _LONG_NUMBER.sub(_round_number, a[2]) + '"', m[0])


_CSS_SPACE = re.compile(r"\s*([:;,])\s*")


def _css(style: str) -> str:
    """A style attribute's declarations as a CSS rule body without optional spaces."""
    return _CSS_SPACE.sub(r"\1", unescape(style))


def _classes(svg: str, prefix: str) -> str:
    """Styles used more than once as classes of a ``<style>`` rule each, named
    ``<prefix>_<n>`` (``prefix``: a letter, then letters, digits and "_")."""
    counts: dict[str, int] = {}
    for m in _STYLE_ATTR.finditer(svg):
        counts[m[1]] = counts.get(m[1], 0) + 1
    names: dict[str, str] = {}
    for style, n in counts.items():
        css = unescape(style)
        if n > 1 and not re.search(r"[<>{}\\]", css):
            names[style] = f"{prefix}_{len(names)}"
    if not names or not _STYLE_OPEN.search(svg):
        return svg
    body = _TAG.sub(
        lambda m: (
            _STYLE_ATTR.sub(lambda s: f'class="{names[s[1]]}"' if s[1] in names else s[0], m[0])
            if "style=" in m[0] and not m[0].startswith("<style")
            else m[0]
        ),
        svg,
    )
    rules = "".join(f".{name}{{{_css(style)}}}" for style, name in names.items())
    return _STYLE_OPEN.sub(lambda m: m[0] + rules, body, count=1)


def _short_ids(svg: str) -> str:
    """Ids renamed i0, i1, ... in order of definition (tags only)."""
    ids: dict[str, str] = {}
    for m in _ID_DEF.finditer(svg):
        ids.setdefault(m[1], f"i{len(ids)}")
    return _TAG.sub(
        lambda t: (
            _ID_USE.sub(lambda k: k[1] + ids.get(k[2], k[2]), t[0])
            if "#" in t[0] or "id=" in t[0]
            else t[0]
        ),
        svg,
    )


def _unwrap_groups(svg: str) -> str:
    """Drop ``<g>`` elements without attributes (they change nothing), keeping their content."""
    stack: list[bool] = []
    out: list[str] = []
    pos = 0
    for m in _GROUP.finditer(svg):
        out.append(svg[pos : m.start()])
        pos = m.end()
        tag = m[0]
        if tag == "</g>":
            if not stack.pop():
                out.append(tag)
        elif tag.endswith("/>"):
            out.append(tag)
        else:
            empty = tag == "<g>"
            stack.append(empty)
            if not empty:
                out.append(tag)
    out.append(svg[pos:])
    return "".join(out)


def _strip_space(svg: str) -> str:
    """No white space between tags, except inside text elements (where it could be text)."""
    return _SPACE.sub(lambda m: m[1] or ">", svg)


_MARKER_DEF = re.compile(r'<path id="([^"]+)" d="[^"]*" style="([^"]*)"')
_USE = re.compile(r'<use xlink:href="#([^"]+)"[^>]*?( style="([^"]*)")[^>]*/>')


def _drop_marker_style(svg: str) -> str:
    """A ``<use>`` of a marker whose style is the marker path's own (a tick: stroke only)
    without it: the referenced path's style applies either way."""
    own = dict(_MARKER_DEF.findall(svg))
    return _USE.sub(lambda m: m[0].replace(m[2], "", 1) if own.get(m[1]) == m[3] else m[0], svg)


def _hoist_marker_style(svg: str) -> str:
    """The markers of a line are ``<use>`` elements of one group, each with the same style:
    the style once on the group (inherited by each ``<use>`` as before) when there are two
    or more."""

    def one(m: re.Match[str]) -> str:
        styles = set(_STYLE_ATTR.findall(m[2]))
        n = m[2].count("<use")
        if n < 2 or len(styles) != 1 or "style=" in m[1] or n != m[2].count("style="):
            return m[0]
        style = styles.pop()
        uses = _STYLE_ATTR.sub("", m[2]).replace(' "/>', '"/>').replace(" />", "/>")
        return f'<g{m[1]} style="{style}">{uses}</g>'

    return _MARKER_GROUP.sub(one, svg)


def _group_clips(svg: str) -> str:
    """Adjacent elements with the same clip path in one clipped group (the same clipping)."""
    out: list[str] = []
    pos = 0
    run: list[str] = []
    clip = ""

    def flush() -> None:
        if len(run) > 1:
            out.append(f"<g{clip}>" + "".join(t.replace(clip, "", 1) for t in run) + "</g>")
        else:
            out.extend(run)
        run.clear()

    for m in _CLIPPED.finditer(svg):
        if m.start() != pos or m[1] != clip:
            flush()
            out.append(svg[pos : m.start()])
            clip = m[1]
        run.append(m[0])
        pos = m.end()
    flush()
    out.append(svg[pos:])
    return "".join(out)


_LONG_PATH = re.compile(r'<path d="([^"]{400,})"((?: clip-path="[^"]*")?) style="([^"]*)"/>')
_SCALED_STYLE = re.compile(r"(stroke-width|stroke-dasharray|stroke-dashoffset):([^;]*)")
_UNSCALED_STYLE = re.compile(r"^(?:\s*(?:fill|stroke(?:-[a-z]+)?|opacity|fill-opacity):[^;]*;?)*$")


def _scale_style(m: re.Match[str]) -> str:
    values = re.sub(
        r"[\d.]+(?:e[-+]?\d+)?", lambda v: f"{float(v[0]) * _SCALE:.6g}", m[2], flags=re.I
    )
    return f"{m[1]}:{values}"


def _integer_path(m: re.Match[str]) -> str:
    """A long path (a curve of data) in whole units of 10^-PATH_DECIMALS pt under
    ``scale(...)``: no decimal point in its numbers. Stroke width and dashes are scaled by the
    inverse, and its clip path moves to a group (a clip path takes the user space of the element
    that refers to it, which the transform would change)."""
    d, clip, style = m[1], m[2], m[3]
    segs = _parse(d)
    if segs is None or not _UNSCALED_STYLE.match(style):
        return m[0]
    style = _SCALED_STYLE.sub(_scale_style, style)
    if "stroke-width" not in style:
        style += f"; stroke-width: {_SCALE}"  # the initial value, 1 user unit
    path = (
        f'<path transform="scale({_num(1)})" d="{_write(_simplify(segs), True)}" style="{style}"/>'
    )
    return f"<g{clip}>{path}</g>" if clip else path


_AXIS_OPEN = re.compile(r'<g id="matplotlib\.axis_\d+">')
_AXIS_PATH = re.compile(r'<path d="([^"]*)"((?: clip-path="[^"]*")?) style="([^"]*)"\s*/>')
_AXIS_USE = re.compile(r'<use xlink:href="#([^"]+)" x="([^"]+)" y="([^"]+)"[^>]*/>')
_MARKER = re.compile(r'<path id="([^"]+)" d="([^"]*)" style="([^"]*)"\s*/>')
_EMPTY = re.compile(r"<defs>\s*</defs>|<g>\s*</g>")


def _group_end(svg: str, start: int) -> int:
    """The index after the ``</g>`` that closes the group opened just before ``start``."""
    depth = 1
    for m in _GROUP.finditer(svg, start):
        if m[0] == "</g>":
            depth -= 1
            if not depth:
                return m.end()
        elif not m[0].endswith("/>"):
            depth += 1
    return len(svg)


def _tick_line(d: str) -> tuple[float, float, float, float] | None:
    """The two points of a marker that is one straight line (a tick mark), else None."""
    segs = _TOKEN.findall(d)
    if len(segs) != 6 or segs[0] != "M" or segs[3] != "L":
        return None
    try:
        x0, y0, x1, y1 = (float(v) for v in (segs[1], segs[2], segs[4], segs[5]))
    except ValueError:
        return None
    return x0, y0, x1, y1


_Markers = dict[str, tuple[tuple[float, float, float, float], str]]


def _merge_axis(body: str, markers: _Markers) -> str:
    """One axis group's grid lines as one path per (clip, style) and its tick marks as one
    path per marker, ahead of the rest of the group (marker definitions, labels)."""
    grids: dict[tuple[str, str], list[str]] = {}
    ticks: dict[str, list[str]] = {}

    def grid(m: re.Match[str]) -> str:
        grids.setdefault((m[2], m[3]), []).append(" ".join(m[1].split()))
        return ""

    def tick(m: re.Match[str]) -> str:
        if m[1] not in markers:
            return m[0]
        (x0, y0, x1, y1), _ = markers[m[1]]
        x, y = float(m[2]), float(m[3])
        seg = f"M {x + x0:.6f} {y + y0:.6f} L {x + x1:.6f} {y + y1:.6f}"
        ticks.setdefault(m[1], []).append(seg)
        return ""

    rest = _AXIS_USE.sub(tick, _AXIS_PATH.sub(grid, body))
    merged = [
        f'<path d="{" ".join(ds)}"{clip} style="{style}"/>' for (clip, style), ds in grids.items()
    ]
    merged += [f'<path d="{" ".join(ds)}" style="{markers[k][1]}"/>' for k, ds in ticks.items()]
    return "".join(merged) + rest


def _merge_axes(svg: str) -> str:
    """Every axis group's furniture merged by :func:`_merge_axis`; marker definitions that
    nothing refers to any more dropped."""
    markers: _Markers = {}
    for mid, d, style in _MARKER.findall(svg):
        line = _tick_line(d)
        if line is not None:
            markers[mid] = (line, style)
    if not markers:
        return svg
    out: list[str] = []
    pos = 0
    for m in _AXIS_OPEN.finditer(svg):
        if m.start() < pos:
            continue
        end = _group_end(svg, m.end())
        out += [svg[pos : m.end()], _merge_axis(svg[m.end() : end - 4], markers), "</g>"]
        pos = end
    out.append(svg[pos:])
    svg = "".join(out)
    used = set(re.findall(r'href="#([^"]+)"', svg))
    svg = _MARKER.sub(lambda m: m[0] if m[1] in used or m[1] not in markers else "", svg)
    return _EMPTY.sub("", svg)


_SAME = re.compile(r'<path d="([^"]*)"((?: clip-path="[^"]*")? class="[^"]*")/>')


def _merge_adjacent(svg: str, prefix: str) -> str:
    """Adjacent paths of the same clip and class as one path when the class is opaque and
    not dashed (no overlap composited twice before either, dashes restart per subpath)."""
    opaque = {
        name
        for name, css in re.findall(rf"\.({re.escape(prefix)}_\d+)\{{([^}}]*)\}}", svg)
        if "opacity" not in css and "dasharray" not in css
    }
    out: list[str] = []
    pos = 0
    run: list[re.Match[str]] = []

    def flush() -> None:
        if run:
            out.append(f'<path d="{"".join(p[1] for p in run)}"{run[0][2]}/>')
            run.clear()

    for m in _SAME.finditer(svg):
        cls = re.search(r'class="([^"]*)"', m[2])
        same = bool(run) and m.start() == pos and m[2] == run[0][2]
        if not same:
            flush()
            out.append(svg[pos : m.start()])
        if cls is not None and cls[1] in opaque:
            run.append(m)
        else:
            flush()
            out.append(m[0])
        pos = m.end()
    flush()
    out.append(svg[pos:])
    return "".join(out)


_CLIP_GROUP = re.compile(r'<g( clip-path="[^"]*")>((?:(?!<g\b|</g>).)*)</g>', re.DOTALL)


def _join_clip_groups(svg: str) -> str:
    """Adjacent groups with the same clip path and nothing else (a data line, then its
    markers) as one group."""
    out: list[str] = []
    pos = 0
    clip = ""
    for m in _CLIP_GROUP.finditer(svg):
        if out and m.start() == pos and m[1] == clip:
            out[-1] = out[-1][:-4] + m[2] + "</g>"
        else:
            out += [svg[pos : m.start()], m[0]]
        clip = m[1]
        pos = m.end()
    out.append(svg[pos:])
    return "".join(out)


def compact_svg(svg: str, prefix: str) -> str:
    """``svg`` (matplotlib's output) with the same drawing in fewer bytes (module docstring);
    ``prefix`` starts the names of the classes it introduces."""
    svg = _merge_axes(svg)
    svg = _LONG_PATH.sub(_integer_path, svg)
    svg = _PATH_D.sub(lambda m: m[1] + compact_d(m[2]) + m[3], svg)
    svg = _IDENTITY_ROTATE.sub("", svg)
    svg = _TAG.sub(_round_tag, svg)
    used = set(re.findall(r'(?:url\(#|href="#)([^")]+)', svg))
    svg = _G_ID.sub(lambda m: f'<g id="{m[1]}"' if m[1] in used else "<g", svg)
    svg = _hoist_marker_style(_drop_marker_style(_short_ids(svg)))
    svg = _strip_space(_unwrap_groups(svg))
    svg = _join_clip_groups(_group_clips(svg))
    return _merge_adjacent(_classes(svg, prefix), prefix)
