"""The C emitters of the control laws: one module per law, found by :func:`law_for`.

A law module (any module of this package whose name does not start with ``_``) calls
:func:`register_law` at import for each controller name it serves. Its emitter receives a
:class:`LawContext` (the scenario, its resolved set-up and the controller compiled by telecrane,
whose parameter tuple holds the very numbers the C tables are made of) and returns a
:class:`LawCode`: the C sources of the law (files of ``telecrane/export/csrc``), its tables,
its parameter initializer, its state members and the C statements of reset and step.
:mod:`telecrane.export.c_controller` wraps that into the fixed ABI.

Adding a controller (e.g. ``nfoc-robust``): write its law once in C
(``csrc/tc_<law>.[ch]``, reusing ``tc_law.h`` / ``tc_stream.h``), add a module
``laws/<law>.py`` with an ``emit(ctx)`` and ``register_law("<name>", emit)``; nothing else
changes.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from telecrane.errors import ConfigError

__all__ = ["LawCode", "LawContext", "Member", "law_for", "register_law", "registered_laws"]


@dataclass(frozen=True)
class Member:
    """One array member of the generated state struct: ``<ctype> <name>[<count>]``."""

    name: str
    """C identifier inside the state struct."""
    count: int
    """Number of elements (at least 1 is written: C99 has no empty arrays)."""
    ctype: str = "tc_real"
    """Element type."""
    init: str = "zero"
    """How reset sets it: "zero", or the name of a ``static const`` table of ``count`` reals."""


@dataclass(frozen=True)
class LawContext:
    """What an emitter is given."""

    scenario: Any
    """The :class:`telecrane.scenario.Scenario`."""
    setup: Any
    """Its resolved set-up (``telecrane.simulation.prepare``: plant, nominal, x0, ref, n, ...)."""
    params: Any
    """The compiled controller's parameter tuple (limits unwrapped)."""
    state: Any
    """The compiled controller's initial state tuple (limits unwrapped)."""
    cname: str
    """C name of the controller (registry name with '-' -> '_')."""


@dataclass(frozen=True)
class LawCode:
    """What an emitter returns (C text is inserted verbatim into the generated file)."""

    sources: tuple[str, ...]
    """csrc files of the law (headers and C files) besides the common ones."""
    include: str
    """The law's header, included by the generated .c file."""
    tables: str
    """``static const`` tables (gains, SOE exponents and weights)."""
    params_type: str
    """C type of the law's constant parameter struct."""
    params_init: str
    """Its brace initializer (may refer to the tables)."""
    members: tuple[Member, ...]
    """State members of the law (beyond magic, k, info and the limiter's)."""
    step: str
    """C statements setting ``int rc`` from ``P`` (&params), ``s`` (state), ``k`` (long),
    ``tr`` (tc_real t), ``xr`` (tc_real[10]), ``ur`` (tc_real[3]), ``ir`` (tc_real[6])."""
    n_max: int = 0
    """Samples the law may take (0: unlimited); beyond it step returns TC_ERR_RANGE."""
    provenance: tuple[str, ...] = field(default=())
    """Comment lines saying how the tables were made."""


Emitter = Callable[[LawContext], LawCode]
_LAWS: dict[str, Emitter] = {}
_LOADED = False


def register_law(name: str, emitter: Emitter) -> None:
    """Register the C emitter of controller ``name`` (a telecrane registry name)."""
    if not isinstance(name, str) or not name:
        raise ConfigError(f"register_law: expected a controller name, got {name!r}.")
    _LAWS[name] = emitter


def _load() -> None:
    global _LOADED
    if _LOADED:
        return
    for mod in pkgutil.iter_modules(__path__):
        if not mod.name.startswith("_"):
            importlib.import_module(f"{__name__}.{mod.name}")
    _LOADED = True


def registered_laws() -> tuple[str, ...]:
    """Controller names that have a C emitter."""
    _load()
    return tuple(sorted(_LAWS))


def law_for(name: str) -> Emitter:
    """The emitter of controller ``name``, or a ConfigError listing those that exist."""
    _load()
    if name not in _LAWS:
        raise ConfigError(
            f"export c: controller {name!r} has no C form yet; expected one of "
            f"{list(registered_laws())} (see telecrane.export.laws to add one)."
        )
    return _LAWS[name]
