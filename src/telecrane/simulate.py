"""Deprecated location of :mod:`telecrane.simulation` (kept for one release).

``from telecrane.simulate import simulate, run_case`` keeps working and warns; import from
:mod:`telecrane.simulation` instead. The module itself is callable, ``telecrane.simulate(scn)``
being :func:`telecrane.simulation.simulate` (importing this submodule rebinds the attribute
``telecrane.simulate`` from the function to the module, so both spellings must run).
"""

from __future__ import annotations

import sys
import types
import warnings

from telecrane.results import SimulationResult
from telecrane.simulation import ENGINES, build_controller, run_case, simulate
from telecrane.simulation.prepared import prepare as _setup  # noqa: F401 (former private)

__all__ = ["ENGINES", "build_controller", "run_case", "simulate"]

warnings.warn(
    "telecrane.simulate moved to telecrane.simulation; import from there",
    DeprecationWarning,
    stacklevel=2,
)


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`telecrane.simulation.simulate`."""

    def __call__(self, *args: object, **kwargs: object) -> SimulationResult:
        return simulate(*args, **kwargs)  # type: ignore[arg-type]


sys.modules[__name__].__class__ = _CallableModule
