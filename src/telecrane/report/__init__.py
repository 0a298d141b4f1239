"""Tables and reports: a tiny document model rendered to Markdown and self-contained HTML.

A report is a list of blocks (:class:`Heading`, :class:`Para`, :class:`Table`,
:class:`Figure`, :class:`Bullets`; :mod:`telecrane.report.blocks`). :func:`render_markdown`
(:mod:`telecrane.report.markdown`) writes figures as relative links; :func:`render_html`
(:mod:`telecrane.report.html`) renders that Markdown with markdown-it-py (anchors, a table of
contents, Unicode math) and embeds the figures as base64 so the HTML file stands alone.

This package only formats. The reports' text is written where their numbers are computed:
the reproduction's in :mod:`telecrane.reproduce.narrative`, the comparison's in
:mod:`telecrane.compare.report`.
"""

from telecrane.report.blocks import (
    Block,
    Bullets,
    Figure,
    Heading,
    Para,
    Table,
    fmt,
    table_to_csv_rows,
)
from telecrane.report.html import render_html
from telecrane.report.markdown import render_markdown

__all__ = [
    "Block",
    "Bullets",
    "Figure",
    "Heading",
    "Para",
    "Table",
    "fmt",
    "render_html",
    "render_markdown",
    "table_to_csv_rows",
]
