"""reports/README.md quotes only numbers that the generated files beside it hold."""

from __future__ import annotations

import bisect
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORTS = ROOT / "reports"
# what `make study` and `make tune` generate: findings, tables, paired tables, tuning records
GENERATED = ("findings.md", "table.md", "paired.md")
NUMBER = re.compile(r"(?<![\w.])\d+\.\d+(?:e[+-]?\d+)?")


def _generated_numbers() -> list[float]:
    files = [p for name in GENERATED for p in sorted(REPORTS.glob(f"*/{name}"))]
    files += sorted((ROOT / "scenarios").glob("*-tuning.json"))
    return sorted(float(m) for p in files for m in NUMBER.findall(p.read_text()))


def _held(quoted: str, numbers: list[float]) -> bool:
    """A generated number that rounds to ``quoted`` at its decimals (the tables print six
    significant digits, the prose three)."""
    mantissa = quoted.split("e")[0]
    value = float(quoted)
    half = 0.5 * 10.0 ** -len(mantissa.split(".")[1]) * (value / float(mantissa))
    i = bisect.bisect_left(numbers, value - half * (1 + 1e-9))
    return i < len(numbers) and numbers[i] <= value + half * (1 + 1e-9)


def test_every_decimal_in_reports_readme_is_in_a_generated_file() -> None:
    text = (REPORTS / "README.md").read_text()
    numbers = _generated_numbers()
    quoted = sorted(set(NUMBER.findall(text)))
    assert quoted, "reports/README.md quotes no figure: the test would check nothing"
    missing = [q for q in quoted if not _held(q, numbers)]
    assert not missing, f"reports/README.md quotes figures no generated file holds: {missing}"


def test_a_figure_nothing_generated_holds_is_caught() -> None:
    numbers = _generated_numbers()
    assert _held("0.5", [0.49, 0.7]) and not _held("0.5", [0.44, 0.56])
    assert not _held("123456.789", numbers)
