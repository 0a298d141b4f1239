"""The 5-DOF telescopic boom crane (Liebherr LTF 1060) of Tuan & Duong 2022, Section 2.

Public API
----------
CraneParams, ModelOptions, SpringReferences
    Table 1 parameters, the paper's switchable readings, spring rest positions.
CraneModel, Reduced
    M(q) qdd + b .* qdot + G + F = Q, reduced dynamics (9)-(14), energy, python-control adapter.
kernels
    Numba twins of the model for compiled loops (``rhs_nb``, ``reduced_nb``, ...).
scenario
    Section 4.1: static deformations (63)-(64), initial state, target, holding inputs.
drawing
    ``draw_crane``: a matplotlib drawing from the model's own kinematics.
geometry
    ``crane_geometry(params, q)``: the outline at a pose (polygons, segments; JSON-able), which
    the drawing, ``telecrane animate`` and any other view draw from.
"""

from __future__ import annotations

from telecrane.crane import kernels, scenario
from telecrane.crane.model import INPUT_NAMES, STATE_NAMES, STATE_UNITS, CraneModel, Reduced
from telecrane.crane.params import CraneParams, ModelOptions, SpringReferences

__all__ = [
    "INPUT_NAMES",
    "STATE_NAMES",
    "STATE_UNITS",
    "CraneModel",
    "CraneParams",
    "ModelOptions",
    "Reduced",
    "SpringReferences",
    "kernels",
    "scenario",
]
