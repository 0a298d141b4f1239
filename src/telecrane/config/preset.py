"""The preset arguments of :func:`telecrane.scenario.paper_scenario`, checked once.

A scenario file's ``[preset]`` table and the ``[base]`` table of sweeps, tuning specifications
and comparisons (:mod:`telecrane.config.base`) name the paper's Section 4.1 scenario by the same
four keys, :data:`PRESET_KEYS`::

    controller = "nfoc"          # a registered controller (telecrane.controllers.controller_names)
    alpha = 0.9                  # 0 < alpha <= 1 (the fractional order)
    disturbance = "wind+faults"  # one of telecrane.disturbances.DISTURBANCES
    uncertainty = { mp = 0.5 }   # relative changes of the true plant, each > -1

:func:`check_preset` checks their values (one set of messages, naming the key as
``'<prefix>.<key>'``) and returns the keyword arguments of ``paper_scenario``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from telecrane.disturbances import DISTURBANCES
from telecrane.errors import ConfigError
from telecrane.validation import is_number, type_name

__all__ = ["PRESET_KEYS", "check_preset", "controller_names", "crane_param_names"]

#: Keys of a ``[preset]`` table (the arguments of ``paper_scenario``).
PRESET_KEYS: tuple[str, ...] = ("controller", "alpha", "disturbance", "uncertainty")


def controller_names() -> list[str]:
    """The registered controller names (the valid ``controller`` values)."""
    from telecrane.controllers import controller_names as names

    return list(names())


def crane_param_names() -> list[str]:
    """The fields of :class:`telecrane.crane.CraneParams` (the valid ``uncertainty`` keys)."""
    from telecrane.crane import CraneParams

    return [f.name for f in dataclasses.fields(CraneParams)]


def check_preset(preset: Mapping[str, Any], source: str, prefix: str = "preset") -> dict[str, Any]:
    """The ``paper_scenario`` keyword arguments of the preset keys in ``preset``, checked.

    Parameters
    ----------
    preset
        A table holding some of :data:`PRESET_KEYS` (other keys are the caller's to refuse).
    source
        What starts every message (a file name; empty for none).
    prefix
        The table the keys are named in (``'preset.alpha'``, ``'base.alpha'``).

    Returns
    -------
    dict
        ``controller`` (str), ``alpha`` (float), ``disturbance`` (str) and ``uncertainty``
        (dict of float), for the keys given.

    Raises
    ------
    ConfigError
        An unknown controller, an alpha outside (0, 1] or not a number, an unknown
        disturbance, or an uncertainty that is not a table of relative changes > -1 of crane
        parameters.
    """
    head = f"{source}: " if source else ""
    out: dict[str, Any] = {}
    if "controller" in preset:
        c = preset["controller"]
        valid = controller_names()
        if not isinstance(c, str) or (valid and c not in valid):
            raise ConfigError(f"{head}key '{prefix}.controller' must be one of {valid}, got {c!r}")
        out["controller"] = c
    if "alpha" in preset:
        a = preset["alpha"]
        if not is_number(a) or not (0.0 < a <= 1.0):
            raise ConfigError(
                f"{head}key '{prefix}.alpha' must be a number with 0 < alpha <= 1 (the "
                f"fractional order; the paper uses 1, 0.95 and 0.9), got {a!r}"
            )
        out["alpha"] = float(a)
    if "disturbance" in preset:
        d = preset["disturbance"]
        if d not in DISTURBANCES:
            raise ConfigError(
                f"{head}key '{prefix}.disturbance' must be one of {list(DISTURBANCES)}, got {d!r}"
            )
        out["disturbance"] = d
    if "uncertainty" in preset:
        out["uncertainty"] = _check_uncertainty(preset["uncertainty"], head, prefix)
    return out


def _check_uncertainty(u: Any, head: str, prefix: str) -> dict[str, float]:
    if not isinstance(u, Mapping):
        raise ConfigError(
            f"{head}key '{prefix}.uncertainty' must be a table of relative parameter "
            f"changes, e.g. {{ mp = 1.0, bp = -0.2 }}, got {type_name(u)}"
        )
    valid = crane_param_names()
    for k, v in u.items():
        if valid and k not in valid:
            raise ConfigError(
                f"{head}unknown parameter {k!r} in '{prefix}.uncertainty'; valid "
                f"parameters are {valid}"
            )
        if not is_number(v) or not v > -1.0:
            raise ConfigError(
                f"{head}key '{prefix}.uncertainty.{k}' must be a relative change > -1 "
                f"(e.g. 0.2 for +20 %), got {v!r}"
            )
    return {k: float(v) for k, v in u.items()}
