"""Tuning's parameter paths: one gain of a frozen controller config, read and written.

A tuned quantity is named by a path of :mod:`telecrane.config.paths` (the one grammar of the
configuration layer) under ``controller``: ``"controller.lam[1]"`` (an entry of a vector gain),
``"controller.rho[0][1]"`` = ``"controller.rho[0, 1]"`` = ``"controller.rho.0.1"`` (an entry of
a matrix gain), ``"controller.alpha"`` (a scalar field) or ``"controller.K"`` (a *tied* vector:
every entry set to the same value). Paths are written back in the bracketed spelling
(:func:`telecrane.config.paths.bracketed`). :func:`set_param` uses ``dataclasses.replace`` on the
frozen config, so its ``__post_init__`` validates every candidate.
"""

from __future__ import annotations

import dataclasses
from typing import TypeVar

import numpy as np

from telecrane.config.paths import bracketed, parse
from telecrane.errors import ConfigError
from telecrane.validation import is_number, real

__all__ = ["get_param", "set_param", "tunable_fields"]

#: A numeric field's value: a scalar, a vector (tuple) or a matrix (tuple of tuples).
Gain = float | tuple[float, ...] | tuple[tuple[float, ...], ...]
#: A frozen controller config dataclass (``SMCConfig``, ``NFOCConfig``, ...).
Config = TypeVar("Config")


def parse_path(path: object) -> tuple[str, tuple[int, ...]]:
    """``"controller.rho[0][1]"`` / ``"controller.rho[0, 1]"`` -> ``("rho", (0, 1))``.

    Raises
    ------
    ConfigError
        If ``path`` is not a string, not a path of :func:`telecrane.config.paths.parse`, or not
        ``controller.<field>`` followed by indices only.
    """
    if not isinstance(path, str):
        raise ConfigError(
            f"parameter path: expected a string such as 'controller.lam[1]', got {path!r}."
        )
    try:
        parts = parse(path)
    except ConfigError:
        parts = ()
    indices = parts[2:]
    if (
        len(parts) < 2
        or parts[0] != "controller"
        or not isinstance(parts[1], str)
        or not all(isinstance(i, int) for i in indices)
    ):
        raise ConfigError(
            f"parameter path {path!r}: expected 'controller.<field>' with optional indices, "
            "e.g. 'controller.lam[1]', 'controller.rho[0][1]', 'controller.K' (all entries tied) "
            "or 'controller.alpha'; only controller gains are tunable."
        )
    return str(parts[1]), tuple(int(i) for i in indices)


def canonical(fname: str, idx: tuple[int, ...]) -> str:
    """The bracketed spelling of a path: ``("rho", (0, 1))`` -> ``"controller.rho[0][1]"``."""
    return bracketed(("controller", fname, *idx))


def _shape(v: object) -> tuple[int, ...] | None:
    """Shape of a real scalar / tuple / tuple-of-tuples value, or None if not numeric."""
    if is_number(v):
        return ()
    if isinstance(v, tuple | list) and v:
        if all(is_number(x) for x in v):
            return (len(v),)
        if all(isinstance(r, tuple | list) and r and all(is_number(x) for x in r) for r in v):
            n = len(v[0])
            if all(len(r) == n for r in v):
                return (len(v), n)
    return None


def tunable_fields(cfg: object) -> dict[str, tuple[int, ...]]:
    """The numeric fields of a controller config and their shapes, e.g. ``{"lam": (3,), ...}``.

    Scalars have shape ``()``; vectors ``(n,)``; matrices ``(n, m)``. String, boolean and
    ``None`` fields are not tunable.
    """
    out = {}
    for f in dataclasses.fields(cfg):  # type: ignore[arg-type]
        s = _shape(getattr(cfg, f.name))
        if s is not None:
            out[f.name] = s
    return out


def fields_text(cfg: object) -> str:
    """``"lam (3,), rho (3, 2), K (3,)"``: the tunable fields for an error message."""
    tf = tunable_fields(cfg)
    return ", ".join(f"{k} {'scalar' if not s else s}" for k, s in tf.items())


def resolve(cfg: object, path: str) -> tuple[str, tuple[int, ...]]:
    """Check ``path`` against ``cfg``; return (field, indices) or raise ConfigError."""
    fname, idx = parse_path(path)
    tf = tunable_fields(cfg)
    name = getattr(cfg, "name", type(cfg).__name__)
    if fname not in tf:
        raise ConfigError(
            f"parameter path {path!r}: the {name!r} controller has no tunable field {fname!r}; "
            f"tunable fields (shape): {fields_text(cfg)}. Index entries as "
            "'controller.lam[1]' / 'controller.rho[0][1]'."
        )
    shape = tf[fname]
    if idx and len(idx) != len(shape):
        raise ConfigError(
            f"parameter path {path!r}: {fname!r} of {name!r} has shape {shape or 'scalar'}, so it "
            f"takes {len(shape)} index(es), got {len(idx)}; e.g. "
            f"{canonical(fname, tuple(0 for _ in shape))!r}, or {canonical(fname, ())!r} to "
            "tie all entries."
        )
    for i, (k, n) in enumerate(zip(idx, shape)):
        if not 0 <= k < n:
            raise ConfigError(
                f"parameter path {path!r}: index {k} (axis {i}) is out of range for {fname!r} "
                f"of shape {shape}; valid 0..{n - 1}."
            )
    return fname, idx


def get_param(cfg: object, path: str) -> float:
    """The value at ``path`` of a controller config (``"controller.lam[1]"``).

    A path without indices into a vector/matrix field (a *tied* parameter) reads the first
    entry and requires all entries to be equal (else ``ConfigError``: the tie is ambiguous).
    """
    fname, idx = resolve(cfg, path)
    v = getattr(cfg, fname)
    if idx:
        for k in idx:
            v = v[k]
        return float(v)
    flat = np.asarray(v, dtype=float).ravel()
    if not np.all(flat == flat[0]):
        raise ConfigError(
            f"parameter path {path!r}: {fname!r} = {list(v)} has unequal entries, so a tied value "
            f"is undefined; tune the entries one by one ({canonical(fname, (0,) * np.ndim(v))!r}, "
            "...)."
        )
    return float(flat[0])


def set_param(cfg: Config, path: str, value: float) -> Config:
    """A copy of the frozen controller config with ``path`` set to ``value``.

    Uses :func:`dataclasses.replace`, so the config's ``__post_init__`` validates the result
    (a value out of the field's range raises its ``ConfigError``). A path without indices into
    a vector/matrix field sets every entry.
    """
    fname, idx = resolve(cfg, path)
    value = real(value, f"set_param {path!r}")
    old = getattr(cfg, fname)
    new: Gain | list
    if not idx:
        shape = np.shape(old)
        new = value if shape == () else np.full(shape, value).tolist()
    else:
        arr = np.array(old, dtype=float)
        arr[idx] = value
        new = arr.tolist()
    if isinstance(new, list):
        new = tuple(tuple(r) if isinstance(r, list) else r for r in new)
    return dataclasses.replace(cfg, **{fname: new})  # type: ignore[type-var]
