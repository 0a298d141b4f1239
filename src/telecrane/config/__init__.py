"""The configuration layer: one path grammar, one strict merge, scenario files.

paths
    The one dotted-path grammar (``plant.mp``, ``x0.1``, ``controller.rho[0][1]``) and the
    get / assign / nest / strict-merge operations on ``Scenario.to_dict()`` that scenario files,
    sweeps, tuning and comparisons share.
files
    Scenario files: TOML <-> :class:`telecrane.scenario.Scenario` (preset and resolved layouts).
preset
    The preset keys (``controller``, ``alpha``, ``disturbance``, ``uncertainty``) of
    ``paper_scenario``, checked once for scenario files and ``[base]`` tables.
base
    The one ``[base]`` grammar of sweeps, tuning specifications and comparisons
    (:func:`~telecrane.config.base.parse_base` -> :class:`~telecrane.config.base.BaseSpec`).

The one type check of user values is :mod:`telecrane.validation`; the list of disturbance presets
is :data:`telecrane.disturbances.DISTURBANCES`. The names of the scenario-file API are re-exported
here (``from telecrane.config import load_scenario`` keeps working).
"""

from telecrane.config.files import (
    DISTURBANCES,
    FILE_KEYS,
    FORMAT_VERSION,
    PRESET_KEYS,
    RESOLVED_REQUIRED,
    dump_scenario,
    dumps_toml,
    load_scenario,
    merge_overrides,
    read_text_file,
    scenario_from_mapping,
    shipped_scenarios,
)

__all__ = [
    "DISTURBANCES",
    "FILE_KEYS",
    "FORMAT_VERSION",
    "PRESET_KEYS",
    "RESOLVED_REQUIRED",
    "dump_scenario",
    "dumps_toml",
    "load_scenario",
    "merge_overrides",
    "read_text_file",
    "scenario_from_mapping",
    "shipped_scenarios",
]
