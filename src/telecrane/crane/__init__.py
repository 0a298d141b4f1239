"""The 5-DOF telescopic boom crane (Liebherr LTF 1060) of Tuan & Duong 2022, Section 2.

Public API
----------
CraneParams, ModelOptions, SpringReferences
    Table 1 parameters, the paper's switchable readings, spring rest positions.
CraneModel, Reduced
    M(q) qdd + b .* qdot + G + F = Q, reduced dynamics (9)-(14), energy, python-control adapter.
kernels
    Numba twins of the model for compiled loops (``rhs_nb``, ``reduced_nb``, ...).
operating_point
    Section 4.1: initial state, target, holding inputs (``scenario``, its former name, is a
    deprecated alias).
statics
    The model's statics: static deformations (63)-(64) and the springs' rest positions.
drawing
    ``draw_crane``: a matplotlib drawing from the model's own kinematics.
geometry
    ``crane_geometry(params, q)``: the outline at a pose (polygons, segments; JSON-able), which
    the drawing, ``telecrane animate`` and any other view draw from.
"""

from __future__ import annotations

from types import ModuleType

from telecrane.crane import kernels, operating_point, statics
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
    "operating_point",
    "scenario",
    "statics",
]


def __getattr__(name: str) -> ModuleType:
    """``telecrane.crane.scenario``: the deprecated module, imported (and warning) on use."""
    if name == "scenario":
        import importlib

        return importlib.import_module("telecrane.crane.scenario")
    raise AttributeError(f"module 'telecrane.crane' has no attribute {name!r}")
