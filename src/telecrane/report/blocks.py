"""The blocks of a report: a tiny document model, and the number format of its tables.

A report is a list of blocks (:class:`Heading`, :class:`Para`, :class:`Table`,
:class:`Figure`, :class:`Bullets`); :mod:`telecrane.report.markdown` and
:mod:`telecrane.report.html` render it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Block", "Bullets", "Figure", "Heading", "Para", "Table", "fmt", "table_to_csv_rows"]


@dataclass(frozen=True)
class Heading:
    """A section heading; ``level`` 1 is the title."""

    text: str
    level: int = 2


@dataclass(frozen=True)
class Para:
    """A paragraph of plain text (``**bold**`` and ``code`` spans are passed through)."""

    text: str


@dataclass(frozen=True)
class Bullets:
    """A bulleted list."""

    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    """A table: header row, body rows (already formatted strings) and an optional caption."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        n = len(self.header)
        for i, r in enumerate(self.rows):
            if len(r) != n:
                raise ValueError(f"Table: row {i} has {len(r)} cells, the header has {n}: {r!r}")


@dataclass(frozen=True)
class Figure:
    """A figure: path of its PNG (relative links are made against the report's folder)."""

    png: Path
    caption: str
    svg: Path | None = None


Block = Heading | Para | Bullets | Table | Figure


def fmt(v: Any, digits: int = 4) -> str:
    """Format a number for a table: ``X`` for None, ``inf``/``n/a`` spelled out, ``digits``
    significant digits, scientific notation outside [1e-3, 1e4)."""
    if v is None:
        return "X"
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return str(v)
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0:
        return "0"
    if abs(x) >= 1e4 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def table_to_csv_rows(t: Table) -> list[list[str]]:
    """The header and rows of a :class:`Table` as lists (for :mod:`csv`)."""
    return [list(t.header), *[list(r) for r in t.rows]]
