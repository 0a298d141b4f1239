"""telecrane: telescopic boom crane simulation and neural fractional-order control.

Implements Tuan & Duong, "Neural fractional-order control of telescopic truck cranes",
Applied Mathematical Modelling 108 (2022) 807-824, with the resolutions of the project's
model specification (``docs/model.md``).

Subpackages
-----------
fractional
    Fractional calculus (operators, whole-signal and streaming methods, Mittag-Leffler,
    fractional ODE solver). Knows nothing of cranes.
crane
    The 5-DOF crane plant. Knows nothing of controllers.
controllers
    NFOC, robust FOC core, SMC, PID.
simulate
    Joins plant, controller and disturbances.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["__version__"]
