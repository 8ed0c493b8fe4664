"""One self-contained HTML report: inline CSS, inline SVG figures, one inline script (table
sorting), no requests.

Order: the verdict (who wins, by how much, where the ranking changes), the headline metrics
figure, each case (collapsible: its metrics table and figures), the Monte Carlo distributions,
and an appendix with the scenario, the airframes, the versions and the scenario file.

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
from .content import case_facts, disturbances, metric_table, scenario_facts, version_facts
from .data import ReportData, load
from .figures import (
    WIDTH_IN,
    DrawingSpec,
    FigureSpec,
    airframe_owners,
    airframe_specs,
    case_specs,
    mc_specs,
    overview_specs,
    render_context,
)
from .formats import Table
from .svgcompact import compact_svg
from .verdict import case_table, headline, pivot_table, ranking, ranking_lines

__all__ = ["SORT_SCRIPT", "render_html", "svg_figure", "write_html"]

_CSS = """
:root { --fg: #1b1b1b; --muted: #5f6368; --line: #d0d4d9; --best: #0b5d1e; --bad: #b3261e; }
* { box-sizing: border-box; }
body { font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--fg);
  margin: 0 auto; max-width: 1180px; padding: 1.5rem; }
h1 { font-size: 1.6rem; margin: 0 0 .3rem; } h2 { border-bottom: 2px solid var(--line);
  padding-bottom: .2rem; margin-top: 2.2rem; } h3 { margin: 1.3rem 0 .3rem; font-size: 1.05rem; }
.sub, .note, footer { color: var(--muted); } .note { font-size: 12.5px; margin: .2rem 0 .8rem; }
code, pre { font-family: ui-monospace, Menlo, Consolas, monospace; font-size: 12px; }
pre { background: #f6f8fa; border: 1px solid var(--line); padding: .7rem; overflow-x: auto; }
nav ul { columns: 3; list-style: none; padding: 0; margin: .6rem 0; } nav a { color: #0b57d0; }
dl.facts { display: grid; grid-template-columns: max-content 1fr; gap: .15rem 1rem;
  margin: .5rem 0; }
dl.facts dt { font-weight: 600; } dl.facts dd { margin: 0; overflow-wrap: anywhere; }
.case-info { display: flex; gap: 1.5rem; align-items: flex-start; flex-wrap: wrap; }
.case-info figure { max-width: 340px; }
.table-wrap { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; margin: .3rem 0 .4rem; font-size: 12.5px; }
th, td { border: 1px solid var(--line); padding: .22rem .5rem; }
thead th { background: #f1f3f4; vertical-align: bottom; text-align: right; white-space: nowrap; }
thead th:first-child, thead th.text { text-align: left; }
tbody th { text-align: left; font-weight: 600; white-space: nowrap; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.text { text-align: left; }
.best { color: var(--best); font-weight: 700; background: #e6f4ea; }
.diverged, .alert { color: var(--bad); font-weight: 700; }
.alert { border: 2px solid var(--bad); padding: .5rem .8rem; background: #fdecea; }
table.sortable thead th { cursor: pointer; user-select: none; }
table.sortable thead th::after { content: " \\2195"; color: #9aa0a6; font-weight: 400; }
table.sortable thead th[aria-sort="ascending"]::after { content: " \\25B2"; color: var(--fg); }
table.sortable thead th[aria-sort="descending"]::after { content: " \\25BC"; color: var(--fg); }
ul.ranking { padding-left: 1.2rem; } ul.ranking li { margin: .15rem 0; }
details.case { border: 1px solid var(--line); border-radius: 4px; margin: .6rem 0;
  padding: .2rem .8rem; }
details.case > summary { cursor: pointer; font-weight: 600; padding: .35rem 0; }
figure { margin: 1rem 0; } figcaption { color: var(--muted); font-size: 12.5px; }
figure svg { max-width: 100%; height: auto; display: block; }
footer { border-top: 1px solid var(--line); margin-top: 3rem; padding-top: .6rem; font-size: 12px; }
""".strip()

# Sorts a table by the clicked header: numeric cells by data-v (cells without a value last),
# text cells by their text; a second click reverses. A link to a collapsed case opens it.
# Self-contained, no network.
SORT_SCRIPT = """
document.querySelectorAll("table.sortable").forEach(function (table) {
  var heads = table.tHead.rows[0].cells;
  Array.prototype.forEach.call(heads, function (th, j) {
    th.tabIndex = 0;
    var sort = function () {
      var asc = th.getAttribute("aria-sort") !== "ascending";
      Array.prototype.forEach.call(heads, function (h) { h.removeAttribute("aria-sort"); });
      th.setAttribute("aria-sort", asc ? "ascending" : "descending");
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      rows.sort(function (a, b) {
        var x = a.cells[j], y = b.cells[j];
        var u = x.getAttribute("data-v"), v = y.getAttribute("data-v");
        if (th.hasAttribute("data-num")) {
          if (u === null || v === null) { return (u === null) - (v === null); }
          return asc ? parseFloat(u) - parseFloat(v) : parseFloat(v) - parseFloat(u);
        }
        var c = x.textContent.localeCompare(y.textContent);
        return asc ? c : -c;
      });
      rows.forEach(function (r) { body.appendChild(r); });
    };
    th.addEventListener("click", sort);
    th.addEventListener("keydown", function (e) { if (e.key === "Enter") { sort(); } });
  });
});
function openTarget() {
  var el = document.getElementById(decodeURIComponent(location.hash.slice(1)));
  if (el && el.tagName === "DETAILS") { el.open = true; }
}
window.addEventListener("hashchange", openTarget);
openTarget();
""".strip()

_METADATA = re.compile(r"\s*<metadata>.*?</metadata>", re.DOTALL)
_TAG = re.compile(r"<[^>]+>")
_IDS = re.compile(r'(\bid="|url\(#|href="#)([^")]+)')


def _prefix_ids(svg: str, prefix: str) -> str:
    """Make the ids of one inline SVG unique in the page (tags only, never text content)."""
    return _TAG.sub(lambda m: _IDS.sub(lambda k: f"{k[1]}{prefix}{k[2]}", m[0]), svg)


def short_key(fig_key: str) -> str:
    """The prefix of a figure's ids and classes in the page: its key with each word after the
    first shortened to its initial ("c5-inputs" -> "c5i"; figure kinds differ in their
    initials, and a test checks that the ids of a page are unique)."""
    return re.sub(r"[^\w]", "_", re.sub(r"-([A-Za-z])[A-Za-z]*", r"\1", fig_key))


def svg_markup(fig_key: str, caption: str, build: object) -> str:
    """A figure as inline SVG markup (no XML prolog, no metadata, ids and classes prefixed
    by its short key)."""
    with render_context(f"mfcbench-{fig_key}"):
        fig = build()  # type: ignore[operator]
        buf = io.StringIO()
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    text = buf.getvalue()
    text = _METADATA.sub("", text[text.index("<svg") :], count=1)
    short = short_key(fig_key)
    text = _prefix_ids(compact_svg(text, short), f"{short}-")
    label = escape(caption, quote=True)
    return text.replace("<svg ", f'<svg role="img" aria-label="{label}" ', 1).strip()


def svg_figure(spec: FigureSpec | DrawingSpec) -> str:
    if isinstance(spec, FigureSpec):
        return svg_markup(spec.key, spec.caption, lambda: spec.build(WIDTH_IN))
    return svg_markup(spec.key, spec.caption, spec.build)


def _facts(pairs: list[tuple[str, str]]) -> str:
    items = "".join(f"<dt>{escape(k)}</dt><dd>{escape(v)}</dd>" for k, v in pairs)
    return f'<dl class="facts">{items}</dl>'


def _figure(spec: FigureSpec | DrawingSpec) -> str:
    return f"<figure>{svg_figure(spec)}<figcaption>{escape(spec.caption)}</figcaption></figure>"


def table_html(table: Table, *, caption: bool = False) -> str:
    """A sortable table: numeric cells right-aligned with their full-precision value in
    data-v, the best cells marked (bold, class best), diverged cells flagged."""
    heads = []
    for j, col in enumerate(table.columns):
        attrs = ' scope="col"'
        if col.numeric:
            attrs += " data-num"
        elif j:
            attrs += ' class="text"'
        heads.append(f"<th{attrs}>{escape(col.header)}</th>")
    body = []
    for row in table.rows:
        cells = []
        for j, cell in enumerate(row):
            classes = []
            if cell.best:
                classes.append("best")
            if cell.bad:
                classes.append("diverged")
            text = escape(cell.text)
            if cell.best:
                text = f"<strong>{text}</strong>"
            if j == 0:
                cls = f' class="{" ".join(classes)}"' if classes else ""
                cells.append(f'<th scope="row"{cls}>{text}</th>')
                continue
            classes.insert(0, "num" if table.columns[j].numeric else "text")
            value = "" if cell.value is None else f' data-v="{cell.value!r}"'
            cells.append(f'<td class="{" ".join(classes)}"{value}>{text}</td>')
        body.append("<tr>" + "".join(cells) + "</tr>")
    cap = f"<caption>{escape(table.title)}</caption>" if caption else ""
    return (
        f'<div class="table-wrap"><table class="sortable {escape(table.css)}">{cap}'
        f"<thead><tr>{''.join(heads)}</tr></thead><tbody>{''.join(body)}</tbody></table></div>"
    )


def _winner(data: ReportData, case: str) -> str:
    rows = headline(data, case)
    if not rows:
        return ""
    rank = ranking(rows)
    best = {h.controller: h for h in rows}[rank[0]]
    return f"{best.controller} wins, {best.rmse_mm:.3g} mm"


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
        f'<p class="sub">{len(data.cases)} cases, {len(data.controllers)} controllers, '
        f"{data.samples} sample(s) each; created "
        f"{escape(str(data.manifest.get('created_utc', '')))} (UTC) from "
        f"{escape(str(data.scenario.get('file', '')))}</p></header>",
    ]
    toc = [
        '<li><a href="#verdict">Verdict</a></li>',
        '<li><a href="#overview">Headline metrics</a></li>',
    ]
    toc += [f'<li><a href="#case-{i}">Case {escape(c)}</a></li>' for i, c in cases]
    if data.samples > 1:
        toc.append('<li><a href="#monte-carlo">Monte Carlo</a></li>')
    toc.append('<li><a href="#appendix">Appendix: scenario and versions</a></li>')
    out.append(f"<nav><ul>{''.join(toc)}</ul></nav>")

    # verdict
    out.append('<section id="verdict"><h2>Verdict</h2>')
    pivot = pivot_table(data)
    out.append(table_html(pivot))
    out.append(f'<p class="note">{escape(pivot.note)}</p>')
    out.append('<ul class="ranking">')
    out += [
        f"<li><strong>{escape(case)}</strong>: {escape(text)}</li>"
        for case, text in ranking_lines(data)
    ]
    out.append("</ul>")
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
            f"medians and means):<ul>{items}</ul></div>"
        )
    note = ""
    for i, case in cases:
        t = case_table(data, case)
        note = t.note
        out.append(f'<h3 id="verdict-{i}">Case {escape(case)}</h3>{table_html(t)}')
    if note:
        out.append(f'<p class="note">{escape(note)} Click a column header to sort.</p>')
    out.append("</section>")

    out.append('<section id="overview"><h2>Headline metrics</h2>')
    out += [_figure(s) for s in overview_specs(data)]
    out.append("</section>")

    out.append('<section id="cases"><h2>Cases</h2>')
    for i, case in cases:
        info = data.case_info(case)
        dist = str(info.get("disturbances", "")) or "none"
        opened = " open" if i == 1 else ""
        out.append(
            f'<details class="case" id="case-{i}"{opened}><summary>Case {escape(case)}: '
            f"{escape(_winner(data, case))}</summary>"
        )
        out.append(f'<p class="note">Disturbances: {escape(dist)}</p>')
        t = metric_table(data, case)
        out.append(table_html(t) + f'<p class="note">{escape(t.note)}</p>')
        specs = case_specs(data, case)
        if not specs:
            out.append('<p class="note">No time history was stored for sample 0.</p>')
        missing = [
            c for c in data.controllers_of(case) if c not in data.history_controllers(case, 0)
        ]
        if specs and missing:
            out.append(f'<p class="note">No stored history for: {escape(", ".join(missing))}.</p>')
        out += [_figure(s) for s in specs]
        out.append("</details>")
    out.append("</section>")

    if data.samples > 1:
        out.append(
            f'<section id="monte-carlo"><h2>Monte Carlo ({data.samples} samples)</h2>'
            '<p class="note">Boxes: quartiles and median, whiskers at 1.5 times the '
            "interquartile range; every sample is a dot. Diverged samples are counted above "
            "their controller.</p>"
        )
        for (i, case), spec in zip(cases, mc_specs(data), strict=True):
            opened = " open" if i == 1 else ""
            out.append(
                f'<details class="case" id="mc-{i}"{opened}><summary>Case {escape(case)}'
                f"</summary>{_figure(spec)}</details>"
            )
        out.append("</section>")

    # appendix: scenario, cases, airframes, versions, the scenario file
    out.append('<section id="appendix"><h2>Appendix: scenario and versions</h2>')
    out.append(_facts(scenario_facts(data)))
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
    out.append(f'<h3 id="versions">Versions</h3>{_facts(version_facts(data))}')
    text = str(data.scenario.get("text", ""))
    out.append(
        f"<details><summary>Scenario file {escape(str(data.scenario.get('file', '')))}"
        f"</summary><pre>{escape(text)}</pre></details></section>"
    )
    out.append("<footer><p>Generated by mfcbench from the results folder only.</p></footer>")
    out.append(f"<script>\n{SORT_SCRIPT}\n</script>")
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
