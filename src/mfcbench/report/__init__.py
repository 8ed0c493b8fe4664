"""Reports of a results folder: self-contained HTML, PDF, tables and folder comparisons."""

from .compare import CompareError, Comparison, compare_runs, format_comparison, write_baseline
from .html import write_html
from .pdf import expected_pdf_pages, write_pdf
from .tables import UnknownMetricError, format_table, wide_table

__all__ = [
    "CompareError",
    "Comparison",
    "UnknownMetricError",
    "compare_runs",
    "expected_pdf_pages",
    "format_comparison",
    "format_table",
    "wide_table",
    "write_baseline",
    "write_html",
    "write_pdf",
]
