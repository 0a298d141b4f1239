"""Deprecated: moved to :mod:`telecrane.crane.operating_point` (the paper's initial state,
target and holding inputs; the statics are in :mod:`telecrane.crane.statics`).

Importing this module warns (``DeprecationWarning``) for one release.
"""

from __future__ import annotations

import warnings

from telecrane.crane.operating_point import (
    PAPER_TARGET,
    holding_inputs,
    initial_state,
    spring_references,
    static_deformations,
    target,
)

__all__ = [
    "PAPER_TARGET",
    "holding_inputs",
    "initial_state",
    "spring_references",
    "static_deformations",
    "target",
]

warnings.warn(
    "telecrane.crane.scenario moved to telecrane.crane.operating_point; import from there",
    DeprecationWarning,
    stacklevel=2,
)
