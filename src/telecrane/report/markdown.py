"""Markdown of report blocks (GitHub-flavoured; figures as relative links).

Tables are written without pandas' ``to_markdown`` (it needs ``tabulate``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from telecrane.report.blocks import Block, Bullets, Figure, Heading, Para, Table

__all__ = ["render_markdown"]


def _md_cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks: Sequence[Block], base_dir: str | Path) -> str:
    """Render blocks as GitHub-flavoured Markdown; figure links relative to ``base_dir``."""
    base = Path(base_dir)
    out: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append("#" * b.level + " " + b.text)
        elif isinstance(b, Para):
            out.append(b.text)
        elif isinstance(b, Bullets):
            out.append("\n".join(f"- {it}" for it in b.items))
        elif isinstance(b, Table):
            lines = []
            if b.caption:
                lines.append(f"**{b.caption}**")
                lines.append("")
            lines.append("| " + " | ".join(_md_cell(h) for h in b.header) + " |")
            lines.append("|" + "|".join(" --- " for _ in b.header) + "|")
            for r in b.rows:
                lines.append("| " + " | ".join(_md_cell(c) for c in r) + " |")
            for note in b.notes:
                lines.append("")
                lines.append(f"*{note}*")
            out.append("\n".join(lines))
        elif isinstance(b, Figure):
            rel = _rel(b.png, base)
            extra = f" ([SVG]({_rel(b.svg, base)}))" if b.svg is not None else ""
            out.append(f"![{b.caption}]({rel})\n\n*{b.caption}*{extra}")
        else:  # pragma: no cover - the union is closed
            raise TypeError(f"render_markdown: unknown block {type(b).__name__}")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def _rel(p: Path, base: Path) -> str:
    try:
        return Path(p).resolve().relative_to(base.resolve()).as_posix()
    except ValueError:
        return Path(p).as_posix()
