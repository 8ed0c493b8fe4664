"""The PDF report: A4 portrait pages, vector figures, embedded TrueType fonts, an outline.

Pages, in order: the verdict (winner table, ranking lines, one table per case), every case's
full metrics table, the headline metrics figure, each case with a stored history (tracking and
errors on one page, inputs and rotor speeds on the next), the Monte Carlo distributions, and
an appendix (scenario, cases and airframes, versions, the scenario file).

matplotlib's PdfPages writes the pages (``pdf.fonttype`` 42: TrueType, no Type 3 font) but
cannot write a document outline; pypdf adds one bookmark per section afterwards. Neither adds
dates or random identifiers, so two PDFs of the same folder are byte-identical.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from matplotlib import _path
from matplotlib.backends.backend_pdf import Op, PdfFile, PdfPages, Verbatim
from matplotlib.figure import Figure
from pypdf import PdfReader, PdfWriter

from ..run.results import RunDir, atomic_write
from .content import case_facts, disturbances, metric_table, scenario_facts, version_facts
from .data import ReportData, load
from .figures import (
    FigureSpec,
    airframe_specs,
    case_specs,
    mc_specs,
    overview_specs,
    render_context,
)
from .figures.airframe import draw_airframe
from .figures.pages import Page, subfigure_at, table_height
from .verdict import case_table, pivot_table, ranking_lines

__all__ = ["PDF_METADATA", "Outline", "expected_pdf_pages", "pdf_pages", "write_pdf"]

PDF_METADATA = {
    "Title": "mfcbench report",
    "Author": "mfcbench",
    "Creator": "mfcbench",
    "Producer": "mfcbench",
    "CreationDate": None,
    "ModDate": None,
}


@dataclass
class Outline:
    """Page builders in order and the first page of every section (the bookmarks)."""

    pages: list[Callable[[], Figure]] = field(default_factory=list)
    sections: list[tuple[str, int]] = field(default_factory=list)

    def section(self, title: str) -> None:
        self.sections.append((title, len(self.pages)))


def _figure_pages(out: Outline, section: str, specs: list[FigureSpec], per_page: int) -> None:
    """Figures stacked on A4 pages, ``per_page`` at a time, shrunk together to fit."""
    for k in range(0, len(specs), per_page):
        group = specs[k : k + per_page]

        def build(group: list[FigureSpec] = group, number: int = len(out.pages) + 1) -> Figure:
            page = Page(section, number)
            heights = [s.height(page.width) for s in group]
            scale = min(1.0, (page.free - 0.1 * len(group)) / sum(heights))
            for spec, h in zip(group, heights, strict=True):
                page.block(h * scale, spec.draw)
            return page.fig

        out.pages.append(build)


def _verdict_pages(out: Outline, data: ReportData, name: str) -> None:
    out.section("Verdict")
    pivot = pivot_table(data)
    tables = [case_table(data, c) for c in data.cases]
    lines = ranking_lines(data)

    first = Page("Verdict", 1, f"mfcbench report: {name}")
    free = first.free - table_height(pivot) - 0.2 * len(lines) - 0.8
    n_first = 0
    for t in tables:
        if free < table_height(t):
            break
        free -= table_height(t)
        n_first += 1
    del first

    def page_one() -> Figure:
        page = Page("Verdict", 1, f"mfcbench report: {name}")
        page.paragraph(
            f"{len(data.cases)} cases, {len(data.controllers)} controllers, {data.samples} "
            f"sample(s) each; results created {data.manifest.get('created_utc', '')} (UTC) "
            f"from {data.scenario.get('file', '')}.",
            8.0,
            color="#5f6368",
        )
        page.table(pivot, 8.0)
        for case, text in lines:
            page.paragraph(f"{case}: {text}", 8.0)
        page.y += 0.1
        for t in tables[:n_first]:
            page.table(t)
        return page.fig

    out.pages.append(page_one)
    rest = tables[n_first:]
    while rest:
        chunk: list = []
        free = 11.69 - 2 * 0.55 - 0.85
        while rest and (not chunk or free >= table_height(rest[0])):
            free -= table_height(rest[0])
            chunk.append(rest.pop(0))

        def more(chunk: list = chunk, number: int = len(out.pages) + 1) -> Figure:
            page = Page("Verdict", number)
            for t in chunk:
                page.table(t)
            return page.fig

        out.pages.append(more)


def _table_pages(out: Outline, section: str, tables: list) -> None:
    rest = list(tables)
    while rest:
        chunk: list = []
        free = 11.69 - 2 * 0.55 - 0.85
        while rest and (not chunk or free >= table_height(rest[0]) + 0.3):
            free -= table_height(rest[0]) + 0.3
            chunk.append(rest.pop(0))

        def build(chunk: list = chunk, number: int = len(out.pages) + 1) -> Figure:
            page = Page(section, number)
            for t in chunk:
                page.table(t, 7.0)
            return page.fig

        out.pages.append(build)


def _appendix_pages(out: Outline, data: ReportData) -> None:
    out.section("Appendix: scenario and versions")
    facts: list[tuple[str, str, bool]] = [("Scenario", "", True)]
    facts += [(k, v, False) for k, v in scenario_facts(data)]
    for case in data.cases:
        facts.append((f"Case {case}", "", True))
        facts += [(k, v, False) for k, v in case_facts(data, case)]
    dist = disturbances(data)
    if dist:
        facts.append(("Disturbances (from the scenario file)", "", True))
        facts += [("", line, False) for line in dist.splitlines()]
    facts.append(("Versions", "", True))
    facts += [(k, v, False) for k, v in version_facts(data)]
    text_lines = str(data.scenario.get("text", "")).splitlines()

    # facts: a page holds about 9.7 in of 8 pt lines (0.2 in per fact and wrapped line)
    chunks: list[list[tuple[str, str, bool]]] = [[]]
    used = 0.0
    for item in facts:
        cost = 0.4 if item[2] else 0.2 + 0.145 * ((len(item[0]) + len(item[1])) // 100)
        if used + cost > 9.4:
            chunks.append([])
            used = 0.0
        chunks[-1].append(item)
        used += cost
    for chunk in chunks:

        def build(chunk: list = chunk, number: int = len(out.pages) + 1) -> Figure:
            page = Page("Appendix", number)
            for label, value, head in chunk:
                if head:
                    page.y += 0.08
                    page.heading(label, 10.0)
                else:
                    page.paragraph(f"{label}: {value}" if label else value, 8.0, indent=0.15)
            return page.fig

        out.pages.append(build)
    drawings = airframe_specs(data)
    for k in range(0, len(drawings), 4):
        group = drawings[k : k + 4]

        def airframes(group: list = group, number: int = len(out.pages) + 1) -> Figure:
            page = Page("Appendix: airframes", number, "Rotor layouts (top view, front up)")
            cell_w, cell_h = page.width / 2, min(4.6, (page.free - 0.2) / 2)
            for j, spec in enumerate(group):
                x = 0.55 + cell_w * (j % 2)
                y = page.y + (cell_h + 0.2) * (j // 2)
                draw_airframe(subfigure_at(page.fig, x, y, cell_w, cell_h), spec.info, spec.title)
            return page.fig

        out.pages.append(airframes)
    per_page = 88
    for k in range(0, max(len(text_lines), 1), per_page):
        lines = text_lines[k : k + per_page]

        def scenario_text(
            lines: list[str] = lines, number: int = len(out.pages) + 1, first: bool = k == 0
        ) -> Figure:
            page = Page(
                "Appendix: scenario file",
                number,
                f"Scenario file {data.scenario.get('file', '')}" if first else "",
            )
            wrapped: list[str] = []
            for line in lines:
                line = line.expandtabs(4).rstrip()
                while len(line) > 118:
                    wrapped.append(line[:118])
                    line = "    " + line[118:]
                wrapped.append(line)
            page.lines(wrapped, 6.5, mono=True)
            return page.fig

        out.pages.append(scenario_text)


def pdf_outline(data: ReportData) -> Outline:
    """The page builders of the PDF report, in page order, and its sections."""
    name = str(data.scenario.get("name", "")) or "results"
    out = Outline()
    _verdict_pages(out, data, name)
    out.section("All metrics")
    halves = []
    for case in data.cases:
        t = metric_table(data, case)
        n = len(t.columns)
        split = 7  # tracking metrics, then effort, energy, saturation, divergence
        halves.append(t.subset(list(range(1, split)), f"{t.title}: tracking"))
        halves.append(t.subset(list(range(split, n)), f"{t.title}: effort", t.note))
    _table_pages(out, "All metrics", halves)
    out.section("Headline metrics")
    _figure_pages(out, "Headline metrics", overview_specs(data), 1)
    for case in data.cases:
        specs = case_specs(data, case)
        if not specs:
            continue
        out.section(f"Case {case}")
        _figure_pages(out, f"Case {case}", specs, 2)
    mc = mc_specs(data)
    if mc:
        out.section("Monte Carlo")
        _figure_pages(out, "Monte Carlo", mc, 2)
    _appendix_pages(out, data)
    return out


def pdf_pages(data: ReportData) -> list[Callable[[], Figure]]:
    return pdf_outline(data).pages


def expected_pdf_pages(run_dir: RunDir | str | Path) -> int:
    """Number of pages :func:`write_pdf` writes for this folder."""
    return len(pdf_pages(load(run_dir)))


def _add_outline(pdf: bytes, sections: list[tuple[str, int]]) -> bytes:
    """The same PDF with one top-level bookmark per section (pypdf)."""
    writer = PdfWriter(clone_from=PdfReader(io.BytesIO(pdf)))
    for title, page in sections:
        writer.add_outline_item(title=title, page_number=page)
    writer.page_mode = "/UseOutlines"
    writer.add_metadata({f"/{k}": v for k, v in PDF_METADATA.items() if v is not None})
    buf = io.BytesIO()
    writer.write(buf)
    return buf.getvalue()


PDF_PATH_DECIMALS = 2  # path coordinates [pt] (0.0035 mm; matplotlib writes 6 decimals)


@contextmanager
def path_precision(decimals: int = PDF_PATH_DECIMALS) -> Iterator[None]:
    """matplotlib's PDF writer with path coordinates to ``decimals`` decimals of a point
    instead of six (the same call as ``PdfFile.pathOperations``, its precision changed): the
    curves' digits are most of a report's PDF and beyond a printer's resolution."""
    original = PdfFile.__dict__["pathOperations"]

    def operations(
        path: Any, transform: Any, clip: Any = None, simplify: Any = None, sketch: Any = None
    ) -> list[Any]:
        codes = [Op.moveto.value, Op.lineto.value, b"", Op.curveto.value, Op.closepath.value]
        text = _path.convert_to_string(  # type: ignore[attr-defined]
            path, transform, clip, simplify, sketch, decimals, codes, True
        )
        return [Verbatim(text)]

    PdfFile.pathOperations = staticmethod(operations)  # type: ignore[method-assign]
    try:
        yield
    finally:
        PdfFile.pathOperations = original  # type: ignore[method-assign]


def write_pdf(run_dir: RunDir | str | Path, out_path: str | Path) -> Path:
    """Write the PDF report of a complete results folder to ``out_path``."""
    data = load(run_dir)
    out = Path(out_path)
    outline = pdf_outline(data)
    buf = io.BytesIO()
    with render_context(), path_precision(), PdfPages(buf, metadata=PDF_METADATA) as pdf:
        for build in outline.pages:
            pdf.savefig(build())
    data_out = _add_outline(buf.getvalue(), outline.sections)
    with atomic_write(out, "wb") as fh:
        fh.write(data_out)
    return out
