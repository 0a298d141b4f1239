"""Deprecated location of :mod:`telecrane.simulation.plant` (kept for one release).

The disturbed plant's compiled kernels moved to :mod:`telecrane.simulation.plant`, the bound
check and its reason codes to :mod:`telecrane.simulation.divergence` (the
:class:`~telecrane.simulation.divergence.Divergence` enum); the old names are re-exported here
with a ``DeprecationWarning``.
"""

from __future__ import annotations

import warnings

from telecrane.simulation.divergence import Divergence, check_bounds_nb
from telecrane.simulation.plant import WORK_SHAPE, plant_f_nb, rk4_step_nb, work_array

__all__ = [
    "EXTENSION",
    "NONFINITE",
    "OK",
    "PSI_HIGH",
    "PSI_LOW",
    "ROPE",
    "THETA",
    "WORK_SHAPE",
    "check_bounds_nb",
    "plant_f_nb",
    "rk4_step_nb",
    "work_array",
]

warnings.warn(
    "telecrane.plant moved to telecrane.simulation.plant (reason codes: "
    "telecrane.simulation.divergence.Divergence); import from there",
    DeprecationWarning,
    stacklevel=2,
)

#: The former reason codes (now :class:`~telecrane.simulation.divergence.Divergence`).
OK = Divergence.OK
NONFINITE = Divergence.NONFINITE_STATE
ROPE = Divergence.ROPE_LENGTH
THETA = Divergence.SWING
PSI_LOW = Divergence.LUFF_LOW
PSI_HIGH = Divergence.LUFF_HIGH
EXTENSION = Divergence.EXTENSION
