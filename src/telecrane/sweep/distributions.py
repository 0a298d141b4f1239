"""The distributions of a sweep's uncertain quantities: ``[params."path"]`` tables.

Each uncertain quantity is a :class:`ParamSpec`: a dotted path into ``Scenario.to_dict()``
(:mod:`telecrane.config.paths`), a one-dimensional :class:`Distribution` sampled by its inverse
CDF from one column of the sampling design, and a scale (:data:`SCALES`) turning the draw into
the value written at the path::

    [params."plant.mp"]
    dist = "uniform"                   # uniform | normal | loguniform | choice
    low = -0.5
    high = 1.0
    scale = "relative"                 # value = nominal * (1 + draw)

:func:`parse_params` checks a whole ``[params]`` table (``[params."plant.mp"]`` and
``[params.plant.mp]`` name the same path).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from telecrane.config.paths import parse
from telecrane.errors import ConfigError
from telecrane.validation import check_keys, plain, real, short

__all__ = ["DISTRIBUTIONS", "SCALES", "Distribution", "ParamSpec", "parse_param", "parse_params"]

#: Distributions and their parameters (each is sampled by its inverse CDF from one design column).
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),  # optional truncation: "low" and/or "high"
    "loguniform": ("low", "high"),
    "choice": ("values",),
}
_OPTIONAL_DIST_KEYS = {"normal": ("low", "high")}

#: How a drawn number becomes the value at its path. ``absolute``: value = draw;
#: ``relative``: value = nominal * (1 + draw) (a relative change, as in the paper's Section 4.3,
#: "+100 %" = 1.0); ``factor``: value = nominal * draw.
SCALES = ("absolute", "relative", "factor")


@dataclasses.dataclass(frozen=True)
class Distribution:
    """A one-dimensional distribution, sampled by its inverse CDF (``ppf``).

    Attributes
    ----------
    kind : str
        One of :data:`DISTRIBUTIONS`.
    params : tuple of (str, value) pairs
        The distribution's parameters, e.g. ``(("low", -0.5), ("high", 1.0))``; for ``choice``
        ``(("values", (v0, v1, ...)),)``. Units are those of the drawn number (see the scale
        of the owning :class:`ParamSpec`).
    """

    kind: str
    params: tuple[tuple[str, Any], ...]

    def __post_init__(self) -> None:
        if self.kind not in DISTRIBUTIONS:
            raise ConfigError(
                f"Distribution: unknown distribution {self.kind!r}; valid ones are "
                f"{sorted(DISTRIBUTIONS)}."
            )
        p = dict(self.params)
        if self.kind in ("uniform", "loguniform"):
            if not p["low"] < p["high"]:
                raise ConfigError(
                    f"Distribution {self.kind}: expected low < high, got low={p['low']}, "
                    f"high={p['high']}. Swap or widen the bounds."
                )
            if self.kind == "loguniform" and p["low"] <= 0:
                raise ConfigError(
                    f"Distribution loguniform: expected 0 < low, got low={p['low']}. "
                    "A log-uniform distribution needs positive bounds; use 'uniform' otherwise."
                )
        elif self.kind == "normal":
            if not p["std"] > 0:
                raise ConfigError(
                    f"Distribution normal: expected std > 0, got std={p['std']}. "
                    "Use a positive standard deviation."
                )
            lo, hi = p.get("low", -math.inf), p.get("high", math.inf)
            if not lo < hi:
                raise ConfigError(
                    f"Distribution normal: expected low < high for the truncation, got "
                    f"low={lo}, high={hi}."
                )
        elif self.kind == "choice" and len(p["values"]) == 0:
            raise ConfigError("Distribution choice: expected a non-empty list 'values', got [].")

    @property
    def numeric(self) -> bool:
        """True when every possible draw is a number (all but ``choice`` of non-numbers)."""
        if self.kind != "choice":
            return True
        return all(
            isinstance(v, int | float) and not isinstance(v, bool)
            for v in dict(self.params)["values"]
        )

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Map uniforms ``u`` in [0, 1) to draws (inverse CDF); returns an object array for choice.

        Parameters
        ----------
        u : ndarray, shape (n,)
            Points of one design column, 0 <= u < 1.
        """
        from scipy import stats

        u = np.asarray(u, dtype=float)
        p = dict(self.params)
        if self.kind == "uniform":
            return p["low"] + (p["high"] - p["low"]) * u
        if self.kind == "loguniform":
            lo, hi = math.log(p["low"]), math.log(p["high"])
            return np.exp(lo + (hi - lo) * u)
        if self.kind == "normal":
            lo, hi = p.get("low", -math.inf), p.get("high", math.inf)
            if math.isinf(lo) and math.isinf(hi):
                return stats.norm.ppf(u, loc=p["mean"], scale=p["std"])
            a, b = (lo - p["mean"]) / p["std"], (hi - p["mean"]) / p["std"]
            return stats.truncnorm.ppf(u, a, b, loc=p["mean"], scale=p["std"])
        values = p["values"]
        idx = np.minimum((u * len(values)).astype(int), len(values) - 1)
        out = np.empty(len(u), dtype=object)
        for i, j in enumerate(idx):
            out[i] = values[j]
        return out


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One uncertain quantity.

    Attributes
    ----------
    path : str
        Dotted path into ``Scenario.to_dict()``, e.g. ``"plant.mp"`` (a list element by its
        index: ``"x0.1"``).
    dist : Distribution
        How the number is drawn.
    scale : str
        One of :data:`SCALES`: ``absolute`` (value = draw, in the quantity's SI unit),
        ``relative`` (value = nominal * (1 + draw), draw dimensionless) or ``factor``
        (value = nominal * draw).
    """

    path: str
    dist: Distribution
    scale: str = "absolute"

    def __post_init__(self) -> None:
        if self.scale not in SCALES:
            raise ConfigError(
                f"params.{self.path}.scale: expected one of {list(SCALES)}, got {self.scale!r}."
            )
        if self.scale != "absolute" and not self.dist.numeric:
            raise ConfigError(
                f"params.{self.path}: scale {self.scale!r} needs numeric values; got a "
                "choice of non-numbers. Use scale = 'absolute'."
            )

    def value(self, draw: Any, nominal: Any) -> Any:
        """The value written at :attr:`path` for a drawn number and the base (nominal) value."""
        if self.scale == "absolute":
            return plain(draw)
        if self.scale == "relative":
            return float(nominal) * (1.0 + float(draw))
        return float(nominal) * float(draw)


def parse_param(path: str, table: Any) -> ParamSpec:
    """The :class:`ParamSpec` of one ``[params."path"]`` table (path and table checked)."""
    where = f'params."{path}"'
    if not isinstance(table, Mapping):
        raise ConfigError(
            f"{where}: expected a table with 'dist' and its parameters, got {short(table)}. "
            "See docs/sweeps.md."
        )
    kind = table.get("dist")
    if kind not in DISTRIBUTIONS:
        raise ConfigError(
            f"{where}.dist: unknown distribution {kind!r}; valid distributions are "
            f"{sorted(DISTRIBUTIONS)} (with parameters "
            + ", ".join(f"{k}: {list(v)}" for k, v in DISTRIBUTIONS.items())
            + ")."
        )
    required = DISTRIBUTIONS[kind]
    optional = _OPTIONAL_DIST_KEYS.get(kind, ())
    check_keys(table, ("dist", "scale", *required, *optional), where)
    missing = [k for k in required if k not in table]
    if missing:
        raise ConfigError(
            f"{where}: distribution {kind!r} needs {list(required)}; missing {missing}."
        )
    params: list[tuple[str, Any]] = []
    for k in (*required, *optional):
        if k not in table:
            continue
        if k == "values":
            vals = table[k]
            if not isinstance(vals, list):
                raise ConfigError(
                    f"{where}.values: expected a list, got {short(vals)}. "
                    "Write values = [v0, v1, ...]."
                )
            params.append((k, tuple(vals)))
        else:
            params.append((k, real(table[k], f"{where}.{k}")))
    try:
        dist = Distribution(kind, tuple(params))
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    scale = table.get("scale", "absolute")
    if scale not in SCALES:
        raise ConfigError(f"{where}.scale: expected one of {list(SCALES)}, got {scale!r}.")
    return ParamSpec(path=path, dist=dist, scale=scale)


def _flatten_params(params: Mapping[str, Any]) -> list[tuple[str, Any]]:
    """``[params."plant.mp"]`` and ``[params.plant.mp]`` both name the path ``plant.mp``."""
    out: list[tuple[str, Any]] = []

    def walk(node: Mapping[str, Any], prefix: str) -> None:
        for k, v in node.items():
            if isinstance(v, Mapping) and "dist" not in v:
                walk(v, f"{prefix}{k}.")
            else:
                out.append((f"{prefix}{k}", v))

    walk(params, "")
    return out


def parse_params(params: Any) -> tuple[ParamSpec, ...]:
    """Every uncertain quantity of a ``[params]`` table, in table order."""
    if not isinstance(params, Mapping):
        raise ConfigError(
            f"[params]: expected a table of quantities, got {short(params)}. "
            'Write [params."plant.mp"].'
        )
    out = []
    for path, tab in _flatten_params(params):
        parse(path)
        out.append(parse_param(path, tab))
    return tuple(out)
