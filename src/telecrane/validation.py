"""The one type check of user-given values against the value they replace.

Scenario files (both layouts), :func:`telecrane.scenario.paper_scenario`, sweep overrides and
tuning specifications all end in a value replacing a default: a number must stay a number (a
string ``"0.95"`` or a boolean ``true`` is refused, not coerced by ``float()``), a boolean a
boolean, a string a string, a list of numbers a list of numbers. :func:`check_like` is that
check; :func:`compatible` its predicate; :func:`short` and :func:`type_name` the pieces of its
message (a long value is cut, never echoed whole).

The helpers every parser of user files shares live here too: :func:`check_keys` (unknown keys
of a table), :func:`real` (a finite real number, never a string or boolean) and :func:`plain`
(NumPy scalars, tuples and dataclasses to JSON-able Python values).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from telecrane.errors import ConfigError

__all__ = [
    "check_fields",
    "check_keys",
    "check_like",
    "compatible",
    "expected",
    "is_number",
    "plain",
    "real",
    "short",
    "type_name",
]


def is_number(v: Any) -> bool:
    """True for an int or float (NumPy scalars included), False for booleans and strings."""
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(
        v, bool | np.bool_
    )


def type_name(v: Any) -> str:
    """The TOML-ish type name of ``v`` for messages (``boolean``, ``float``, ``array``...)."""
    if isinstance(v, bool | np.bool_):
        return "boolean"
    if isinstance(v, int | np.integer):
        return "integer"
    if isinstance(v, float | np.floating):
        return "float"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list | tuple | np.ndarray):
        return "array"
    if isinstance(v, Mapping):
        return "table"
    if v is None:
        return "none"
    return type(v).__name__


def short(v: Any, limit: int = 60) -> str:
    """``repr(v)`` cut to ``limit`` characters (an array of a million values stays one line)."""
    if isinstance(v, np.ndarray):
        v = v.tolist() if v.size <= 20 else f"<array of shape {v.shape}>"
    r = repr(v)
    return r if len(r) <= limit else r[: limit - 3] + "..."


def _flatten(v: Any) -> list:
    if isinstance(v, list | tuple | np.ndarray):
        out = []
        for x in v:
            out.extend(_flatten(x))
        return out
    return [v]


def compatible(default: Any, new: Any) -> bool:
    """Whether ``new`` may replace ``default`` (same kind; an integer may replace a float).

    ``None`` as default accepts anything, and ``None`` as value is left to the field's own
    validation (an optional field set to "none", e.g. from a saved ``scenario.json``). Tables
    are compatible with tables only; their keys are checked by the caller.
    """
    if default is None or new is None:
        return True
    if isinstance(default, bool | np.bool_):
        return isinstance(new, bool | np.bool_)
    if is_number(default):
        return is_number(new)
    if isinstance(default, str):
        return isinstance(new, str)
    if isinstance(default, list | tuple | np.ndarray):
        if not isinstance(new, list | tuple | np.ndarray):
            return False
        flat_d = _flatten(default)
        if flat_d and all(is_number(d) for d in flat_d):
            return all(is_number(x) for x in _flatten(new))
        return True
    if isinstance(default, Mapping) or dataclasses.is_dataclass(default):
        return isinstance(new, Mapping) or type(new) is type(default)
    return True


def check_like(default: Any, new: Any, where: str) -> None:
    """Raise :class:`ConfigError` unless ``new`` may replace ``default`` (:func:`compatible`).

    The message names ``where`` (a dotted key), the expected type with the default as an
    example, what came, and how to write it.
    """
    if compatible(default, new):
        return
    kind = type_name(default)
    if kind == "array" and all(is_number(d) for d in _flatten(default)):
        kind = "array of numbers"
    got = type_name(new)
    if got == "array":
        bad = [x for x in _flatten(new) if not is_number(x)]
        if bad:
            got = f"array holding a {type_name(bad[0])} {short(bad[0])}"
    hint = ""
    if "number" in kind or kind in ("float", "integer"):
        hint = '; write numbers without quotes (0.95, not "0.95"; not true/false)'
    elif kind == "boolean":
        hint = "; write true or false without quotes"
    article = "an" if kind[0] in "aeiou" else "a"
    raise ConfigError(
        f"{where}: expected {article} {kind} (like the default {short(default)}), got {got} "
        f"{short(new)}{hint}"
    )


def check_fields(defaults: Any, values: Mapping[str, Any], where: str) -> None:
    """:func:`check_like` for every ``values[key]`` against the field ``key`` of ``defaults``.

    ``defaults`` is a dataclass instance (e.g. a controller's default configuration); keys
    it lacks are left to the caller's unknown-key check.
    """
    for key, val in values.items():
        if hasattr(defaults, key):
            check_like(getattr(defaults, key), val, f"{where}.{key}")


def check_keys(
    table: Mapping[str, Any], allowed: Iterable[str], where: str, *, each: bool = False
) -> None:
    """Raise :class:`ConfigError` if ``table`` holds a key not in ``allowed``.

    Parameters
    ----------
    table
        The user's table (a parsed TOML table or a dict).
    allowed
        The valid keys.
    where
        What starts the message (``"[sweep]"``, ``"scenario.plant"``, ...).
    each
        False (specification files): every unknown key in one message, ``"unknown key(s)
        ['a', 'b']; valid keys are [...]"``. True (scenario dictionaries): the first unknown
        key alone, ``"unknown key 'a'; valid keys: x, y"``, the valid keys in their own order.
    """
    valid = list(allowed)
    unknown = [k for k in table if k not in valid]
    if not unknown:
        return
    if each:
        raise ConfigError(
            f"{where}: unknown key {unknown[0]!r}; valid keys: {', '.join(valid)}. "
            "Check the spelling (keys are case-sensitive)."
        )
    raise ConfigError(
        f"{where}: unknown key(s) {unknown}; valid keys are {sorted(valid)}. Remove or rename them."
    )


def expected(where: str, what: str, got: Any, fix: str = "") -> ConfigError:
    """The one-line error ``"<where>: expected <what>, got <value>. <fix>"`` (to raise)."""
    return ConfigError(f"{where}: expected {what}, got {short(got)}. {fix}".rstrip())


def real(value: Any, where: str) -> float:
    """``value`` as a finite float; a string, boolean, NaN or infinity is a :class:`ConfigError`.

    Parameters
    ----------
    value
        The user's value (int, float or a NumPy number).
    where
        The dotted key named in the message.
    """
    if not is_number(value):
        raise ConfigError(
            f"{where}: expected a number, got {short(value)} ({type_name(value)}); write an "
            'integer or float without quotes (0.5, not "0.5"; not true/false).'
        )
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(f"{where}: expected a finite number, got {short(value)}.")
    return x


def plain(v: Any) -> Any:
    """``v`` with NumPy scalars/arrays, tuples and dataclasses turned into plain Python values.

    Dataclass instances become dicts of their fields, tuples and arrays lists, NumPy scalars
    Python scalars, dict keys strings; other values are returned unchanged. The result is
    JSON/TOML-able when the leaves are numbers, strings, booleans or None.
    """
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, tuple | list):
        return [plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return plain(v.tolist())
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    if isinstance(v, np.generic):
        return v.item()
    return v
