"""Export telecrane's control laws and crane model out of Python (issue 12).

- :mod:`telecrane.export.c_controller`: ``generate(scenario, out_dir)`` writes a control law as
  portable C99 (``telecrane export c``).
- :mod:`telecrane.export.build`: the C compiler helper and the shipped C sources
  (``csrc/tc_real.h``, ``csrc/tc_crane.[ch]``: the crane model; ``csrc/tc_plant.[ch]``: wind,
  faults and the RK4 step; reused by the FMU export).
"""

from __future__ import annotations

from telecrane.export.build import (
    build_shared,
    c_compiler,
    crane_sources,
    csrc_dir,
    plant_sources,
)

__all__ = ["build_shared", "c_compiler", "crane_sources", "csrc_dir", "plant_sources"]
