"""Multi-page PDF report (matplotlib PdfPages) with the content of the HTML report.

Pages, in order: summary text pages, one metrics table per case, the airframe of each case, the
metric bars, the six time-history figures of each case with a stored sample-0 history, and for
Monte Carlo folders a box plot page and a confidence interval page per case. The metadata has
no dates, so two PDFs of the same folder are byte-identical.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from functools import partial
from pathlib import Path

from matplotlib.backends.backend_pdf import PdfPages
from matplotlib.figure import Figure

from ..run.results import RunDir, atomic_write
from .content import metric_table, text_pages
from .data import ReportData, load
from .figures import (
    airframe_specs,
    case_specs,
    ci_rows,
    mc_specs,
    overview_specs,
    render_context,
    table_figure,
    text_figure,
)

__all__ = ["expected_pdf_pages", "pdf_pages", "write_pdf"]

PDF_METADATA = {
    "Title": "mfcbench report",
    "Author": "mfcbench",
    "Creator": "mfcbench",
    "Producer": "mfcbench",
    "CreationDate": None,
    "ModDate": None,
}


def pdf_pages(data: ReportData) -> list[Callable[[], Figure]]:
    """The page builders of the PDF report, in page order (nothing is drawn yet)."""
    name = str(data.scenario.get("name", "")) or "results"
    pages: list[Callable[[], Figure]] = []
    chunks = text_pages(data)
    for k, lines in enumerate(chunks):
        title = f"mfcbench report: {name}" if k == 0 else f"{name} ({k + 1}/{len(chunks)})"
        pages.append(partial(text_figure, lines, title))
    for case in data.cases:

        def metrics_page(case: str = case) -> Figure:
            t = metric_table(data, case)
            return table_figure(
                f"Metrics: case {case}",
                t.header,
                t.rows,
                t.best,
                t.diverged,
                "Mean over the samples that did not diverge; every metric is a "
                "cost, the best value of each column is bold.",
            )

        pages.append(metrics_page)
    specs = airframe_specs(data) + overview_specs(data)
    for case in data.cases:
        specs += case_specs(data, case)
    pages += [s.build for s in specs]
    for spec in mc_specs(data):
        case = str(spec.case)
        pages.append(spec.build)

        def ci_page(case: str = case) -> Figure:
            header, rows = ci_rows(data, case)
            red = {(r, len(header) - 1) for r, row in enumerate(rows) if row[-1] != "no"}
            return table_figure(
                f"Monte Carlo: case {case}, mean and 95 % CI ({data.samples} samples)",
                header,
                rows,
                red=red,
            )

        pages.append(ci_page)
    return pages


def expected_pdf_pages(run_dir: RunDir | str | Path) -> int:
    """Number of pages :func:`write_pdf` writes for this folder."""
    return len(pdf_pages(load(run_dir)))


def write_pdf(run_dir: RunDir | str | Path, out_path: str | Path) -> Path:
    """Write the PDF report of a complete results folder to ``out_path``."""
    data = load(run_dir)
    out = Path(out_path)
    buf = io.BytesIO()
    with render_context(), PdfPages(buf, metadata=PDF_METADATA) as pdf:
        for build in pdf_pages(data):
            pdf.savefig(build())
    with atomic_write(out, "wb") as fh:
        fh.write(buf.getvalue())
    return out
