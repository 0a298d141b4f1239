"""``Scenario.to_dict()`` and back: the helpers of :meth:`telecrane.scenario.Scenario.from_dict`.

A scenario dictionary holds plain values only (dicts, lists, str, float, int, bool, None). This
module turns its tables back into the frozen dataclasses of a :class:`~telecrane.scenario.Scenario`,
strictly: an unknown key names itself and lists the valid ones (:func:`telecrane.validation.
check_keys`), a value of the wrong type is refused before the dataclass sees it
(:func:`telecrane.validation.check_fields`), and the dataclass's own ``__post_init__`` checks
the ranges. :func:`scenario_kwargs` is the whole of ``from_dict`` but the final constructor call.

On ``plant`` and ``uncertainty`` (the paper's Section 4.3): ``uncertainty`` records the relative
changes that made ``plant`` from ``nominal``; a dict without ``plant`` gets it derived, a dict
with both must have them agree (:func:`params_close`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import fields
from typing import Any, TypeVar

from telecrane.crane.params import CraneParams, ModelOptions
from telecrane.disturbances import ActuatorFaults, ParameterUncertainty, WindPulse
from telecrane.errors import ConfigError
from telecrane.scenario_fields import DivergenceBounds, SensorNoise
from telecrane.validation import check_fields, check_keys, plain

__all__ = [
    "apply_uncertainty",
    "clip",
    "controller_from_dict",
    "controller_to_dict",
    "dataclass_from_dict",
    "params_close",
    "scenario_kwargs",
]

T = TypeVar("T")

#: The dataclass of each table of a scenario dictionary (``controller`` aside: its class
#: depends on its ``name``). ``wind``, ``faults`` and ``limits`` may also be None.
_TABLES: dict[str, type] = {
    "plant": CraneParams,
    "nominal": CraneParams,
    "model_options": ModelOptions,
    "sensor_noise": SensorNoise,
    "bounds": DivergenceBounds,
    "wind": WindPulse,
    "faults": ActuatorFaults,
}
_OPTIONAL = ("wind", "faults", "limits")


def _limits_cls() -> type:
    from telecrane.controllers import ActuatorLimits

    return ActuatorLimits


def clip(message: str, limit: int = 500) -> str:
    """A message cut in its middle if long (it may embed a huge value); keeps the fix at its end."""
    if len(message) <= limit:
        return message
    return f"{message[: limit // 2]} ... {message[-limit // 2 + 50 :]}"


def _tuplify(v: list) -> list:
    return [tuple(_tuplify(x)) if isinstance(x, list) else x for x in v]


_DEFAULTS: dict[type, Any] = {}


def _defaults_of(cls: type) -> Any:
    """The default instance of a parameter dataclass (None if it needs arguments)."""
    if cls not in _DEFAULTS:
        try:
            _DEFAULTS[cls] = cls()
        except (TypeError, ValueError):
            _DEFAULTS[cls] = None
    return _DEFAULTS[cls]


def dataclass_from_dict(cls: type[T], d: Any, where: str) -> T:
    """An instance of the parameter dataclass ``cls`` from the table ``d`` (strictly).

    ``d`` may already be a ``cls``. ``where`` is the table's key (``"plant"``, ``"wind"``...).
    """
    if isinstance(d, cls):
        return d
    if not isinstance(d, dict):
        raise ConfigError(
            f"scenario.{where}: expected a table/dict of {cls.__name__} fields, got {d!r}."
        )
    check_keys(d, [f.name for f in fields(cls)], f"scenario.{where}", each=True)  # type: ignore[arg-type]
    defaults = _defaults_of(cls)
    if defaults is not None:
        check_fields(defaults, d, f"scenario.{where}")
    kw = {k: (tuple(_tuplify(v)) if isinstance(v, list) else v) for k, v in d.items()}
    try:
        return cls(**kw)
    except ConfigError as exc:
        raise ConfigError(f"scenario.{where}: {exc}") from exc
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"scenario.{where}: {exc}") from exc


def controller_to_dict(cfg: Any) -> dict[str, Any]:
    """A controller configuration as a plain table, its registry ``name`` first."""
    d: dict[str, Any] = {"name": cfg.name}
    for f in fields(cfg):
        if f.name != "name":
            d[f.name] = plain(getattr(cfg, f.name))
    return d


def controller_from_dict(d: Any) -> Any:
    """The controller configuration of a ``{name = ..., field = ...}`` table (strictly)."""
    from telecrane.controllers import make_config

    if dataclasses.is_dataclass(d) and hasattr(d, "name"):
        return d
    if isinstance(d, str):
        d = {"name": d}
    if not isinstance(d, dict) or "name" not in d:
        raise ConfigError(
            "scenario.controller: expected a table with a 'name' (e.g. {name = 'nfoc', "
            f"alpha = 0.9}}), got {d!r}."
        )
    rest = {k: (tuple(_tuplify(v)) if isinstance(v, list) else v) for k, v in d.items()}
    name = rest.pop("name")
    try:
        default_cfg = make_config(name)
    except ConfigError as exc:
        raise ConfigError(f"scenario.controller.name: {exc}") from exc
    valid = ["name", *(f.name for f in fields(default_cfg) if f.name != "name")]
    check_keys(d, valid, f"scenario.controller ({name})", each=True)
    check_fields(default_cfg, rest, "scenario.controller")
    try:
        return make_config(name, **rest)
    except (TypeError, ValueError) as exc:
        raise ConfigError(clip(f"scenario.controller: {exc}")) from None


def apply_uncertainty(unc: Mapping[str, float], nominal: CraneParams) -> CraneParams:
    """``nominal`` with the relative changes ``unc`` applied (``{"mp": 1.0}``: +100 %)."""
    try:
        return ParameterUncertainty(dict(unc)).apply(nominal)
    except ConfigError as exc:
        raise ConfigError(f"scenario.uncertainty: {exc}") from exc


def params_close(a: CraneParams, b: CraneParams) -> bool:
    """Whether every parameter of ``a`` and ``b`` agrees to 1e-12 (relative)."""
    import math

    for f in fields(CraneParams):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if not math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-15):
            return False
    return True


def _table(key: str, val: Any) -> Any:
    if key == "controller":
        return controller_from_dict(val)
    if key in _OPTIONAL and val is None:
        return None
    if key == "limits":
        return dataclass_from_dict(_limits_cls(), val, key)
    if key in _TABLES:
        return dataclass_from_dict(_TABLES[key], val, key)
    if key == "uncertainty":
        if val is None:
            return {}
        if not isinstance(val, dict):
            raise ConfigError(
                f"scenario.uncertainty: expected a table of relative changes such as "
                f"{{mp = 1.0}}, got {val!r}."
            )
        return dict(val)
    return val


def scenario_kwargs(d: Mapping[str, Any], valid: list[str]) -> dict[str, Any]:
    """The ``Scenario(**kwargs)`` of a scenario dictionary; ``valid`` are its field names.

    Raises
    ------
    ConfigError
        An unknown key (at any level), a wrong type, or ``plant`` and ``uncertainty`` that
        disagree.
    """
    check_keys(d, valid, "scenario", each=True)
    kw = {key: _table(key, val) for key, val in d.items()}
    nominal = kw.get("nominal", CraneParams())
    unc = kw.get("uncertainty", {})
    if unc:
        applied = apply_uncertainty(unc, nominal)
        if "plant" not in kw:
            kw["plant"] = applied
        elif not params_close(kw["plant"], applied):
            raise ConfigError(
                "scenario: 'plant' and 'uncertainty' disagree (plant is not nominal with "
                f"the relative changes {unc} applied); give only one of them, e.g. drop "
                "'plant' to derive it from nominal and uncertainty."
            )
    elif "plant" not in kw:
        kw["plant"] = nominal
    return kw
