"""Deprecated: moved to :mod:`telecrane.paper.published` (import from ``telecrane.paper``)."""

import warnings

from telecrane.paper.published import *  # noqa: F403
from telecrane.paper.published import __all__  # noqa: F401

warnings.warn(
    "telecrane.paper_data moved to telecrane.paper.published; import from telecrane.paper",
    DeprecationWarning,
    stacklevel=2,
)
