"""telecrane: telescopic boom crane simulation and neural fractional-order control.

Implements Tuan & Duong, "Neural fractional-order control of telescopic truck cranes",
Applied Mathematical Modelling 108 (2022) 807-824, with the resolutions of the project's
model specification (``docs/model.md``).

The most used names are available at the top level (imported lazily, so ``import telecrane``
stays fast)::

    import telecrane as tc

    res = tc.simulate(tc.paper_scenario(controller="nfoc", alpha=0.9, disturbance="wind+faults"))
    print(tc.metrics.output_metrics(res))

(``tc.simulate`` is :func:`telecrane.simulation.simulate`; the former module
``telecrane.simulate`` is a deprecated, callable alias of it.)

Subpackages
-----------
fractional
    Fractional calculus (operators, whole-signal and streaming methods, Mittag-Leffler,
    fractional ODE solver). Knows nothing of cranes.
crane
    The 5-DOF crane plant. Knows nothing of controllers.
disturbances
    Wind pulse (62), actuator faults (8), parameter uncertainty.
controllers
    NFOC, robust FOC core (oracle), SMC, PID, stabilised PID.
simulation, scenario, results, metrics
    The one place plant, controller and disturbances meet; labelled results; metrics.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

_LAZY = {
    "Scenario": "telecrane.scenario",
    "paper_scenario": "telecrane.scenario",
    "run_case": "telecrane.simulation",
    "simulate": "telecrane.simulation",
    "SimulationResult": "telecrane.results",
    "CraneParams": "telecrane.crane",
    "CraneModel": "telecrane.crane",
    "ModelOptions": "telecrane.crane",
    "make_controller": "telecrane.controllers",
}
_SUBMODULES = (
    "fractional",
    "crane",
    "disturbances",
    "controllers",
    "scenario",
    "simulation",
    "results",
    "metrics",
    "config",
    "sweep",
    "tuning",
)

__all__ = ["__version__", *sorted(_LAZY), *_SUBMODULES]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _SUBMODULES:
        return importlib.import_module(f"telecrane.{name}")
    raise AttributeError(f"module 'telecrane' has no attribute {name!r}")
