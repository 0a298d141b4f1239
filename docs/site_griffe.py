"""Griffe extension of the documentation site: Sphinx roles in the docstrings as code spans.

The package's numpydoc docstrings use Sphinx cross-reference roles (``:func:`simulate```,
``:class:`~telecrane.crane.CraneModel```) and reST literal-block markers (``so::``), which
mkdocstrings would show as typed. Before rendering, each role becomes an inline code span (``~``
keeps the last dotted part, as in Sphinx) and a trailing ``::`` becomes ``:``; the docstrings in
the code stay as they are.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?(?:func|meth|class|mod|attr|data|obj|exc|const|ref):`(~?)([^`]+)`")


def sphinx_to_markdown(text: str) -> str:
    """Replace Sphinx roles by code spans and reST ``::`` markers by ``:``."""

    def role(m: re.Match[str]) -> str:
        target = m.group(2)
        return f"`{target.rsplit('.', 1)[-1] if m.group(1) else target}`"

    text = _ROLE.sub(role, text)
    text = re.sub(r"(?m)(\S)::$", r"\1:", text)
    return re.sub(r"(?m)^(\s*)::$", "", text)


class SphinxRoles(griffe.Extension):
    """Rewrite every loaded docstring with :func:`sphinx_to_markdown`."""

    def on_object(self, *, obj: Any, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = sphinx_to_markdown(obj.docstring.value)
