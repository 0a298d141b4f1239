"""Deprecated location of :mod:`telecrane.report.html` (kept for one release)."""

from __future__ import annotations

import warnings

from telecrane.report.html import math_html, render_page, slugify

__all__ = ["math_html", "render_page", "slugify"]

warnings.warn(
    "telecrane.report_html moved to telecrane.report.html; import from there",
    DeprecationWarning,
    stacklevel=2,
)
