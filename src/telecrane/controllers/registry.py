"""Registry of the controllers: names, config classes and factories."""

from __future__ import annotations

import dataclasses
import inspect
from typing import Any

from telecrane.controllers.base import Controller
from telecrane.controllers.foc import FOC, FOCConfig
from telecrane.controllers.nfoc import NFOC, NFOCConfig
from telecrane.controllers.nfoc_robust import NFOCRobust, NFOCRobustConfig
from telecrane.controllers.pid import PID, PIDConfig, StabilisedPID, StabilisedPIDConfig
from telecrane.controllers.smc import SMC, SMCConfig
from telecrane.errors import ConfigError

_REGISTRY: dict[str, tuple[type[Controller], type]] = {
    "nfoc": (NFOC, NFOCConfig),
    "nfoc-robust": (NFOCRobust, NFOCRobustConfig),
    "foc": (FOC, FOCConfig),
    "smc": (SMC, SMCConfig),
    "pid": (PID, PIDConfig),
    "pid-stabilised": (StabilisedPID, StabilisedPIDConfig),
}

#: Names accepted by :func:`make_controller` (the built-in ones; see :func:`controller_names`).
CONTROLLERS: tuple[str, ...] = tuple(_REGISTRY)


def controller_names() -> tuple[str, ...]:
    """Every registered controller name, the built-in ones first."""
    return tuple(_REGISTRY)


def register_controller(name: str, controller_class: type, config_class: type) -> None:
    """Make a user-defined controller known by ``name`` everywhere a controller name is used.

    ``controller_class`` derives from :class:`telecrane.controllers.Controller` and implements
    ``compile`` (its kernel is then also the NumPy engine's ``step``; ``docs/controllers.md``
    has a complete example); ``config_class`` is its frozen configuration dataclass with a
    class attribute ``name`` equal to ``name``. No file of this package needs editing: after
    the call, ``make_controller(name)``, ``paper_scenario(controller=name)`` and scenario files
    with ``controller = "<name>"`` build it (in this process; worker processes of sweeps
    import only the built-in controllers).

    Raises
    ------
    ConfigError
        If ``name`` is taken or the classes do not fit the contract.
    """
    if not isinstance(name, str) or not name or name in _REGISTRY:
        raise ConfigError(
            f"register_controller: expected a new, non-empty name, got {name!r} (taken: "
            f"{list(_REGISTRY)})."
        )
    if not dataclasses.is_dataclass(config_class) or getattr(config_class, "name", None) != name:
        raise ConfigError(
            f"register_controller({name!r}): config_class must be a dataclass whose class "
            f"attribute 'name' is {name!r}, got {config_class!r}."
        )
    if not (isinstance(controller_class, type) and issubclass(controller_class, Controller)):
        raise ConfigError(
            f"register_controller({name!r}): controller_class must derive from "
            f"telecrane.controllers.Controller, got {controller_class!r}."
        )
    if inspect.isabstract(controller_class):
        missing = sorted(getattr(controller_class, "__abstractmethods__", ()))
        raise ConfigError(
            f"register_controller({name!r}): {controller_class.__name__} does not implement "
            f"{missing}; implement compile(model, ref, x0, Ts, n_steps) -> CompiledController."
        )
    _REGISTRY[name] = (controller_class, config_class)


def unregister_controller(name: str) -> None:
    """Forget a controller added with :func:`register_controller` (built-ins stay)."""
    if name in CONTROLLERS or name not in _REGISTRY:
        raise ConfigError(
            f"unregister_controller: expected a name added with register_controller, got "
            f"{name!r} (added: {[n for n in _REGISTRY if n not in CONTROLLERS]})."
        )
    del _REGISTRY[name]


def _lookup(name: object) -> tuple[type[Controller], type]:
    if not isinstance(name, str) or name not in _REGISTRY:
        raise ConfigError(f"unknown controller {name!r}: expected one of {list(_REGISTRY)}.")
    return _REGISTRY[name]


def make_config(name: str, **overrides: Any) -> Any:
    """The config dataclass of controller ``name`` with Table 2 defaults and ``overrides``.

    Unknown override keys are errors that list the valid fields.
    """
    _, cfg_cls = _lookup(name)
    valid = [f.name for f in dataclasses.fields(cfg_cls)]
    unknown = sorted(set(overrides) - set(valid))
    if unknown:
        raise ConfigError(
            f"controller {name!r}: unknown option(s) {unknown}; valid options are {valid}."
        )
    return cfg_cls(**overrides)


def controller_from_config(config: object) -> Controller:
    """Build the controller that a config dataclass describes."""
    for ctrl_cls, cfg_cls in _REGISTRY.values():
        if type(config) is cfg_cls:
            return ctrl_cls(config)
    raise ConfigError(
        f"controller_from_config: expected one of "
        f"{[c.__name__ for _, c in _REGISTRY.values()]}, got {type(config).__name__}."
    )


def make_controller(name: str, **overrides: Any) -> Controller:
    """Build controller ``name`` (one of :data:`CONTROLLERS`) with config ``overrides``.

    Examples
    --------
    >>> ctrl = make_controller("nfoc", alpha=0.95)
    >>> ctrl.config.alpha
    0.95
    """
    return controller_from_config(make_config(name, **overrides))


def config_from_dict(d: dict[str, Any]) -> Any:
    """Inverse of ``config.to_dict()``: ``{"name": ..., field: value, ...}`` -> config."""
    if not isinstance(d, dict) or "name" not in d:
        raise ConfigError(
            f"config_from_dict: expected a dict with a 'name' key (one of {list(CONTROLLERS)}), "
            f"got {d!r}."
        )
    rest = {k: v for k, v in d.items() if k != "name"}
    return make_config(d["name"], **rest)
