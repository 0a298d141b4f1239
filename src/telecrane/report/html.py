"""The HTML form of a report: its Markdown through markdown-it-py, one self-contained page.

:func:`render_html` (:func:`render_page`) writes each block as the Markdown of
:func:`telecrane.report.markdown.render_markdown` and renders it by ``markdown-it-py`` (a
dependency of ``rich``): CommonMark with GFM tables, so ``*emphasis*``, ``**strong**``,
``code`` spans and escaped ``\\|`` in cells come out as HTML, and raw HTML in the text is
escaped, never passed through. Around that:

- every heading gets an ``id`` (a slug of its text, made unique) and a ``¶`` link to itself,
  and a table of contents of the level-2 and level-3 headings follows the title;
- figures are embedded as base64 data (the page stands alone, works offline);
- the plain-text math of the report's sentences is set in Unicode and HTML, with no script:
  Greek names (``alpha`` -> α, ``lam`` -> λ, ...), ``Lhat`` -> L̂, powers ``t^alpha`` and
  ``D^{2(1-alpha)}`` as superscripts, ``E_alpha`` as a subscript. Code spans are left as they
  are. The Markdown file keeps the plain text (it is read as text and diffed).
"""

from __future__ import annotations

import base64
import html
import re
from collections.abc import Sequence
from pathlib import Path

from markdown_it import MarkdownIt
from markdown_it.rules_core import StateCore

from telecrane.report.blocks import Block, Figure, Heading
from telecrane.report.markdown import render_markdown

__all__ = ["math_html", "render_html", "render_page", "slugify"]

_GREEK = {
    "alpha": "α",
    "beta": "β",
    "eta": "η",
    "lam": "λ",
    "lambda": "λ",
    "nu": "ν",
    "phi": "φ",
    "psi": "ψ",
    "theta": "θ",
    "Gamma": "Γ",
    "Delta": "Δ",
}
_WORDS = re.compile(r"\b(" + "|".join(sorted(_GREEK, key=len, reverse=True)) + r")\b")
# base^{...}, base^-1, base^alpha; E_alpha
_POWER = re.compile(r"(?<=[A-Za-z0-9)])\^(\{[^{}]*\}|-?[A-Za-z0-9.]+)")
_SUB = re.compile(r"\b([A-Za-z])_([A-Za-z0-9]+(?:\+[A-Za-z0-9]+)*)\b")

_CSS = """
body { font-family: system-ui, -apple-system, Segoe UI, Roboto, sans-serif; max-width: 1100px;
       margin: 2em auto; padding: 0 1em; line-height: 1.45; color: #222; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.88em; }
th, td { border: 1px solid #bbb; padding: 3px 7px; text-align: right; }
th { background: #eee; } td:first-child, th:first-child { text-align: left; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-style: italic; font-size: 0.9em; }
code { background: #f4f4f4; padding: 0 3px; }
a.anchor { margin-left: 0.3em; font-size: 0.7em; color: #999; text-decoration: none; }
nav.toc { border: 1px solid #ddd; background: #fafafa; padding: 0.4em 1.2em; }
nav.toc ul { margin: 0.2em 0; }
"""


def slugify(text: str) -> str:
    """A heading's anchor: lower case, runs of other characters as one ``-``."""
    s = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return s or "section"


def math_html(text: str) -> str:
    """Escape plain text and set its math in Unicode and ``<sup>``/``<sub>`` (no script)."""

    def power(m: re.Match[str]) -> str:
        exp = m.group(1)
        exp = exp[1:-1] if exp.startswith("{") else exp
        return "\x00sup\x01" + exp.replace("-", "\u2212") + "\x00/sup\x01"

    s = _POWER.sub(power, text)
    s = _SUB.sub(lambda m: f"{m.group(1)}\x00sub\x01{m.group(2)}\x00/sub\x01", s)
    s = re.sub(r"\bLhat\b", "L\u0302", s)
    s = _WORDS.sub(lambda m: _GREEK[m.group(1)], s)
    s = html.escape(s, quote=False)
    return s.replace("\x00", "<").replace("\x01", ">")


def _math_rule(state: StateCore) -> None:
    """markdown-it core rule: text tokens (not code spans) become their math HTML."""
    for tok in state.tokens:
        if tok.type != "inline" or not tok.children:
            continue
        for child in tok.children:
            if child.type == "text":
                child.type = "html_inline"
                child.content = math_html(child.content)


def _parser() -> MarkdownIt:
    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    md.core.ruler.push("telecrane_math", _math_rule)
    return md


def _figure_html(png: Path, caption_html: str, alt: str) -> str:
    data = base64.b64encode(Path(png).read_bytes()).decode("ascii")
    mime = "image/gif" if Path(png).suffix.lower() == ".gif" else "image/png"
    return (
        f'<figure><img alt="{html.escape(alt)}" src="data:{mime};base64,{data}">'
        f"<figcaption>{caption_html}</figcaption></figure>"
    )


def _toc(headings: Sequence[tuple[int, str, str]]) -> str:
    items, depth = [], 0
    for level, slug, text_html in headings:
        d = 1 if level <= 2 else 2
        if d > depth:
            items.append("<ul>" * (d - depth))
        elif d < depth:
            items.append("</li></ul>" * (depth - d) + "</li>")
        elif items:
            items.append("</li>")
        depth = d
        items.append(f'<li><a href="#{slug}">{text_html}</a>')
    items.append("</li></ul>" * depth)
    return '<nav class="toc"><strong>Contents</strong>' + "".join(items) + "</nav>"


def render_page(blocks: Sequence[Block], title: str) -> str:
    """One self-contained HTML page of report blocks (see the module docstring)."""
    md = _parser()
    body: list[str] = []
    headings: list[tuple[int, str, str]] = []
    used: dict[str, int] = {}
    toc_at = None
    for b in blocks:
        if isinstance(b, Heading):
            level = min(max(b.level, 1), 6)
            slug = slugify(b.text)
            used[slug] = used.get(slug, 0) + 1
            if used[slug] > 1:
                slug = f"{slug}-{used[slug]}"
            inner = md.renderInline(b.text)
            body.append(
                f'<h{level} id="{slug}">{inner}<a class="anchor" href="#{slug}" '
                f'title="link to this section">¶</a></h{level}>'
            )
            if level == 1 and toc_at is None:
                toc_at = len(body)
            elif level in (2, 3):
                headings.append((level, slug, inner))
        elif isinstance(b, Figure):
            body.append(_figure_html(b.png, md.renderInline(b.caption), b.caption))
        else:
            body.append(md.render(render_markdown([b], ".")))
    if headings:
        body.insert(toc_at if toc_at is not None else 0, _toc(headings))
    head = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(title)}</title>",
        f"<style>{_CSS}</style></head><body>",
    ]
    return "\n".join([*head, *body, "</body></html>"]) + "\n"


def render_html(blocks: Sequence[Block], title: str) -> str:
    """Render blocks as one self-contained HTML page (figures embedded as base64 data).

    The Markdown of each block goes through markdown-it-py; headings get anchors, a table of
    contents follows the title, plain-text math is set in Unicode (see the module docstring).
    """
    return render_page(blocks, title)
