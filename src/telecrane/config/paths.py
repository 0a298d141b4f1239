"""The one dotted-path grammar of telecrane's configuration layer.

Scenario files, sweeps, tuning specifications and comparisons all name a value inside the
nested mapping of :meth:`telecrane.scenario.Scenario.to_dict` by a *path*::

    path   := part ("." part)*
    part   := name index*  |  integer
    name   := a Python identifier (a key of a table)
    index  := "[" integer ("," integer)* "]"

An integer part indexes a list (``x0.1`` is the second entry of ``x0``), and brackets are the
same thing written the other way: ``controller.rho[0][1]``, ``controller.rho[0, 1]`` and
``controller.rho.0.1`` are one path. :func:`parse` turns a path into its parts
(``("controller", "rho", 0, 1)``); :func:`dotted` and :func:`bracketed` write parts back in either
spelling; :func:`get`, :func:`assign` read and write an existing path of a nested dict/list;
:func:`nest` turns ``{path: value}`` overrides into a nested mapping and :func:`merge_strict`
merges one into a base with the strict rules of scenario files (unknown keys and type changes are
errors, :mod:`telecrane.validation`).
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Mapping
from typing import Any

from telecrane.errors import ConfigError
from telecrane.validation import compatible, short, type_name

__all__ = [
    "Part",
    "assign",
    "bracketed",
    "dotted",
    "get",
    "leaf_paths",
    "merge_strict",
    "nest",
    "parse",
    "unknown_path_error",
]

#: One step of a path: a table key or a list index.
Part = str | int

_NAME = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\s*\d+\s*(?:,\s*\d+\s*)*\])*)$")
_GRAMMAR = (
    "expected dotted names like 'plant.mp', 'x0.1' or 'controller.rho[0][1]' "
    "(no empty parts, indices as integers)"
)


def parse(path: str) -> tuple[Part, ...]:
    """The parts of ``path``: ``"controller.rho[0, 1]"`` -> ``("controller", "rho", 0, 1)``.

    Raises
    ------
    ConfigError
        If ``path`` is not a string of the grammar in the module docstring.
    """
    if not isinstance(path, str):
        raise ConfigError(f"path: expected a string, got {type_name(path)} {short(path)}.")
    text = path.strip()
    if not text:
        raise ConfigError(f"path {path!r}: {_GRAMMAR}.")
    parts: list[Part] = []
    for piece in text.split("."):
        piece = piece.strip()
        if piece.isdigit():
            parts.append(int(piece))
            continue
        m = _NAME.match(piece)
        if m is None:
            raise ConfigError(f"path {path!r}: {_GRAMMAR}; {piece!r} is not a name or an index.")
        parts.append(m.group(1))
        parts += [int(i) for i in re.findall(r"\d+", m.group(2))]
    return tuple(parts)


def dotted(parts: tuple[Part, ...] | list[Part]) -> str:
    """``("x0", 1)`` -> ``"x0.1"``: the spelling of sweeps and result columns."""
    return ".".join(str(p) for p in parts)


def bracketed(parts: tuple[Part, ...] | list[Part]) -> str:
    """``("controller", "rho", 0, 1)`` -> ``"controller.rho[0][1]"``: the tuning spelling."""
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out


def _step(node: Any, part: Part) -> Any:
    if isinstance(node, Mapping) and isinstance(part, str) and part in node:
        return node[part]
    if isinstance(node, list | tuple) and isinstance(part, int) and 0 <= part < len(node):
        return node[part]
    raise KeyError(part)


def get(tree: Mapping[str, Any], path: str | tuple[Part, ...]) -> Any:
    """The value at ``path`` of a nested dict/list.

    Raises
    ------
    KeyError
        If a part of the path does not exist (the argument is the whole path).
    ConfigError
        If the path does not follow the grammar.
    """
    parts = parse(path) if isinstance(path, str) else path
    node: Any = tree
    try:
        for part in parts:
            node = _step(node, part)
    except KeyError:
        raise KeyError(path if isinstance(path, str) else dotted(parts)) from None
    return node


def assign(tree: dict[str, Any], path: str | tuple[Part, ...], value: Any) -> None:
    """Set the value at the existing ``path`` of ``tree`` in place (KeyError if absent)."""
    parts = parse(path) if isinstance(path, str) else path
    name = path if isinstance(path, str) else dotted(parts)
    parent = get(tree, parts[:-1]) if len(parts) > 1 else tree
    last = parts[-1]
    try:
        _step(parent, last)
    except KeyError:
        raise KeyError(name) from None
    parent[last] = value


def leaf_paths(tree: Any, prefix: str = "") -> list[str]:
    """Every dotted path of a scalar leaf (numbers, strings, booleans, None) of ``tree``."""
    out: list[str] = []
    if isinstance(tree, Mapping):
        for k, v in tree.items():
            out += leaf_paths(v, f"{prefix}{k}.")
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            out += leaf_paths(v, f"{prefix}{i}.")
    else:
        out.append(prefix[:-1])
    return out


def unknown_path_error(path: str, tree: Mapping[str, Any], where: str) -> ConfigError:
    """A ConfigError for a path absent from ``tree``, listing the valid numeric paths."""

    def numeric(p: str) -> bool:
        v = get(tree, p)
        return isinstance(v, int | float) and not isinstance(v, bool)

    valid = [p for p in leaf_paths(tree) if numeric(p)]
    close = difflib.get_close_matches(path, valid, n=3, cutoff=0.5)
    hint = f" Did you mean {close}?" if close else ""
    head = path.split(".")[0]
    if isinstance(tree, Mapping) and head in tree and tree[head] is None:
        hint += (
            f" The base scenario has {head} = None (for wind or faults choose a disturbance "
            "that includes them)."
        )
    return ConfigError(
        f"{where}: unknown parameter name {path!r}: it is not a path of the scenario "
        f"dictionary.{hint} Valid numeric paths are: {', '.join(valid)}."
    )


def nest(overrides: Mapping[str, Any], source: str = "overrides") -> dict[str, Any]:
    """``{"controller.use_model": False}`` -> ``{"controller": {"use_model": False}}``."""
    nested: dict[str, Any] = {}
    for path, val in overrides.items():
        cur = nested
        parts = [str(p) for p in parse(path)]
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
            if not isinstance(cur, dict):
                raise ConfigError(f"{source}: override {path!r} conflicts with another override")
        cur[parts[-1]] = val
    return nested


def merge_strict(
    base: Mapping[str, Any],
    new: Mapping[str, Any],
    source: str,
    path: str = "",
    extra_keys: tuple[str, ...] = (),
) -> dict[str, Any]:
    """``base`` updated by the nested mapping ``new``; unknown keys and type changes are errors.

    Parameters
    ----------
    base
        The defaults (e.g. a ``Scenario.to_dict()``); not modified.
    new
        A nested mapping of replacements (a parsed TOML table, or :func:`nest` of overrides).
    source
        The name that starts every error message (a file name, ``"overrides"``, ...).
    path
        The dotted prefix of ``base`` inside the whole tree (for messages).
    extra_keys
        Keys valid at the top level besides ``base``'s (named in the error message only).
    """
    out = dict(base)
    for key, val in new.items():
        where = f"{path}{key}"
        if key not in base:
            level = f" in [{path[:-1]}]" if path else " at the top level"
            valid = sorted(base) + ([] if path else list(extra_keys))
            raise ConfigError(f"{source}: unknown key {where!r}; valid keys{level} are {valid}")
        old = base[key]
        if not compatible(old, val):
            raise ConfigError(
                f"{source}: key {where!r} must be of type {type_name(old)} (like the default "
                f"{short(old)}), got {type_name(val)} {short(val)}"
            )
        if isinstance(old, Mapping) and isinstance(val, Mapping):
            out[key] = merge_strict(dict(old), val, source, f"{where}.", extra_keys)
        elif isinstance(old, float) and isinstance(val, int):
            out[key] = float(val)
        else:
            out[key] = val
    return out
