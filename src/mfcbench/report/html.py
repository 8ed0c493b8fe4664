"""One self-contained HTML report: inline CSS and inline SVG figures, no scripts, no requests.

Every string from the results folder is escaped with :func:`html.escape`. The output depends on
the folder only (manifest times, fixed SVG id salts, stable order): two reports of the same
folder are byte-identical.
"""

from __future__ import annotations

import io
import re
from html import escape
from pathlib import Path

from ..run.results import RunDir, atomic_write
from .content import (
    MetricTable,
    case_facts,
    disturbances,
    metric_table,
    scenario_facts,
    version_facts,
)
from .data import ReportData, load
from .figures import (
    FigureSpec,
    airframe_owners,
    airframe_specs,
    case_specs,
    ci_rows,
    mc_specs,
    overview_specs,
    render_context,
)

__all__ = ["render_html", "svg_figure", "write_html"]

_CSS = """
:root { --fg: #1b1b1b; --muted: #5f6368; --line: #d0d4d9; --best: #1a7f37; --bad: #d62728; }
* { box-sizing: border-box; }
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--fg);
  margin: 0 auto; max-width: 1200px; padding: 1.5rem; }
h1 { font-size: 1.7rem; margin: 0 0 .3rem; } h2 { border-bottom: 2px solid var(--line);
  padding-bottom: .2rem; margin-top: 2.2rem; } h3 { margin-top: 1.4rem; }
.sub, .note, footer { color: var(--muted); } code, pre { font-family: ui-monospace, Menlo,
  Consolas, monospace; font-size: 12px; }
pre { background: #f6f8fa; border: 1px solid var(--line); padding: .7rem; overflow-x: auto; }
nav ul { columns: 3; list-style: none; padding: 0; } nav a { color: #0b57d0; }
dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: .15rem 1rem;
  margin: .5rem 0; }
dl.facts dt { font-weight: 600; } dl.facts dd { margin: 0; overflow-wrap: anywhere; }
.case-info { display: flex; gap: 1.5rem; align-items: flex-start; flex-wrap: wrap; }
.case-info figure { max-width: 360px; }
table { border-collapse: collapse; margin: .5rem 0 1rem; font-size: 12.5px; }
th, td { border: 1px solid var(--line); padding: .25rem .5rem; }
th { background: #f1f3f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.best { color: var(--best); font-weight: 700; background: #e6f4ea; }
td.diverged, .alert { color: var(--bad); font-weight: 700; }
.alert { border: 2px solid var(--bad); padding: .5rem .8rem; background: #fdecea; }
figure { margin: 1rem 0; } figcaption { color: var(--muted); font-size: 12.5px; }
figure svg { max-width: 100%; height: auto; display: block; }
footer { border-top: 1px solid var(--line); margin-top: 3rem; padding-top: .6rem; font-size: 12px; }
""".strip()

_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.DOTALL)
_TAG = re.compile(r"<[^>]+>")
_IDS = re.compile(r'(\bid="|url\(#|href="#)([^")]+)')


def _prefix_ids(svg: str, prefix: str) -> str:
    """Make the ids of one inline SVG unique in the page (tags only, never text content)."""
    return _TAG.sub(lambda m: _IDS.sub(lambda k: f"{k[1]}{prefix}{k[2]}", m[0]), svg)


def svg_figure(spec: FigureSpec) -> str:
    """The figure as inline SVG markup (no XML prolog, no metadata, ids salted by its key)."""
    with render_context(f"mfcbench-{spec.key}"):
        fig = spec.build()
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    text = buf.getvalue()
    text = _METADATA.sub("", text[text.index("<svg") :], count=1)
    text = _prefix_ids(text, f"{spec.key}-")
    label = escape(spec.caption, quote=True)
    return text.replace("<svg ", f'<svg role="img" aria-label="{label}" ', 1).strip()


def _facts(pairs: list[tuple[str, str]]) -> str:
    items = "".join(f"<dt>{escape(k)}</dt><dd>{escape(v)}</dd>" for k, v in pairs)
    return f'<dl class="facts">{items}</dl>'


def _figure(spec: FigureSpec) -> str:
    return f"<figure>{svg_figure(spec)}<figcaption>{escape(spec.caption)}</figcaption></figure>"


def _table(
    header: list[str],
    rows: list[list[str]],
    best: set[tuple[int, int]],
    bad: set[tuple[int, int]],
    cls: str,
) -> str:
    head = "".join(f"<th>{escape(h)}</th>" for h in header)
    body = []
    for i, row in enumerate(rows):
        cells = []
        for j, cell in enumerate(row):
            if j == 0:
                cells.append(f'<th scope="row">{escape(cell)}</th>')
                continue
            classes = ["num"] if cell[:1].isdigit() or cell[:1] in "-[" else []
            text = escape(cell)
            if (i, j) in best:
                classes.append("best")
                text = f"<strong>{text}</strong>"
            if (i, j) in bad:
                classes.append("diverged")
            attr = f' class="{" ".join(classes)}"' if classes else ""
            cells.append(f"<td{attr}>{text}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (
        f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table>'
    )


def _metric_table(t: MetricTable) -> str:
    return _table(t.header, t.rows, t.best, t.diverged, "metrics")


def render_html(data: ReportData) -> str:
    """The report as one HTML string."""
    name = str(data.scenario.get("name", "")) or "results"
    cases = list(enumerate(data.cases, start=1))
    out: list[str] = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        '<head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>mfcbench report: {escape(name)}</title>",
        f"<style>\n{_CSS}\n</style>",
        "</head>",
        "<body>",
        f"<header><h1>mfcbench report: {escape(name)}</h1>",
        f'<p class="sub">scenario file {escape(str(data.scenario.get("file", "")))}, sha256 '
        f"<code>{escape(str(data.scenario.get('sha256', '')))}</code>, created "
        f"{escape(str(data.manifest.get('created_utc', '')))} (UTC)</p></header>",
    ]
    toc = [
        '<li><a href="#summary">Scenario</a></li>',
        '<li><a href="#metrics">Metrics</a></li>',
        '<li><a href="#overview">Overview</a></li>',
    ]
    toc += [f'<li><a href="#case-{i}">Case {escape(c)}</a></li>' for i, c in cases]
    if data.samples > 1:
        toc.append('<li><a href="#monte-carlo">Monte Carlo</a></li>')
    toc.append('<li><a href="#versions">Versions</a></li>')
    out.append(f"<nav><ul>{''.join(toc)}</ul></nav>")

    # scenario summary
    out.append('<section id="summary"><h2>Scenario</h2>')
    out.append(_facts(scenario_facts(data)))
    diverged = [
        (c, k, data.diverged_note(c, k)) for c in data.cases for k in data.controllers_of(c)
    ]
    diverged = [d for d in diverged if d[2]]
    if diverged:
        items = "".join(
            f"<li>case {escape(c)}, controller {escape(k)}: {escape(n)}</li>"
            for c, k, n in diverged
        )
        out.append(
            f'<div class="alert">Diverged runs (their metrics are NaN and left out of the '
            f"means):<ul>{items}</ul></div>"
        )
    dist = disturbances(data)
    if dist:
        out.append(f"<h3>Disturbances</h3><pre>{escape(dist)}</pre>")
    owners = airframe_owners(data)
    drawings = iter(airframe_specs(data))
    for i, case in cases:
        out.append(f'<h3 id="case-info-{i}">Case {escape(case)}</h3><div class="case-info">')
        if owners[i - 1] == i - 1:
            drawing = _figure(next(drawings))
        else:
            first = escape(data.cases[owners[i - 1]])
            drawing = f'<p class="note">Same rotor layout as case {first} (drawn above).</p>'
        out.append(_facts(case_facts(data, case)) + drawing + "</div>")
    text = str(data.scenario.get("text", ""))
    out.append(
        f"<details><summary>Scenario file {escape(str(data.scenario.get('file', '')))}"
        f"</summary><pre>{escape(text)}</pre></details></section>"
    )

    # metric tables
    out.append(
        '<section id="metrics"><h2>Metrics</h2><p class="note">Mean over the samples '
        "that did not diverge. Every metric is a cost (lower is better); the best value "
        "of each column is in bold. Chattering is the sum over u_z, u_phi, u_theta, "
        "u_psi.</p>"
    )
    for i, case in cases:
        out.append(f'<h3 id="metrics-{i}">Case {escape(case)}</h3>')
        out.append(_metric_table(metric_table(data, case)))
    out.append("</section>")

    out.append('<section id="overview"><h2>Overview</h2>')
    out += [_figure(s) for s in overview_specs(data)]
    out.append("</section>")

    for i, case in cases:
        out.append(f'<section id="case-{i}"><h2>Case {escape(case)}</h2>')
        specs = case_specs(data, case)
        if not specs:
            out.append('<p class="note">No time history was stored for sample 0.</p>')
        missing = [
            c for c in data.controllers_of(case) if c not in data.history_controllers(case, 0)
        ]
        if specs and missing:
            out.append(f'<p class="note">No stored history for: {escape(", ".join(missing))}.</p>')
        out += [_figure(s) for s in specs]
        out.append("</section>")

    if data.samples > 1:
        out.append(
            f'<section id="monte-carlo"><h2>Monte Carlo ({data.samples} samples)</h2>'
            '<p class="note">Mean and 95 % confidence interval (t-distribution) over the '
            "samples that did not diverge.</p>"
        )
        for (i, case), spec in zip(cases, mc_specs(data), strict=True):
            header, rows = ci_rows(data, case)
            bad = {(r, len(header) - 1) for r, row in enumerate(rows) if row[-1] != "no"}
            out.append(f'<h3 id="mc-{i}">Case {escape(case)}</h3>')
            out.append(_table(header, rows, set(), bad, "ci") + _figure(spec))
        out.append("</section>")

    out.append(
        f'<footer id="versions"><h2>Versions</h2>{_facts(version_facts(data))}'
        "<p>Generated by mfcbench from the results folder only.</p></footer>"
    )
    out += ["</body>", "</html>", ""]
    return "\n".join(out)


def write_html(run_dir: RunDir | str | Path, out_path: str | Path) -> Path:
    """Write the HTML report of a complete results folder to ``out_path``."""
    data = load(run_dir)
    out = Path(out_path)
    text = render_html(data)
    with atomic_write(out, "wb") as fh:
        fh.write(text.encode("utf-8"))
    return out
