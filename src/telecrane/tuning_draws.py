"""Deprecated: robust tuning over draws moved to :mod:`telecrane.tuning.draws`.

This module re-exports its names for one release; import from ``telecrane.tuning.draws``.
"""

from __future__ import annotations

import warnings

from telecrane.tuning.draws import (
    DRAW_KEYS,
    DrawCases,
    aggregate_scores,
    check_quantile,
    parse_draws,
)

__all__ = ["DRAW_KEYS", "DrawCases", "aggregate_scores", "check_quantile", "parse_draws"]

warnings.warn(
    "telecrane.tuning_draws moved to telecrane.tuning.draws; import from there",
    DeprecationWarning,
    stacklevel=2,
)
