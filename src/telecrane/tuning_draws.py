"""Robust tuning: a sweep's uncertainty draws as the cases of a tuning objective.

A tuning specification may hold a ``[draws]`` table instead of ``[cases]``::

    [draws]
    draws = 8                      # N draws of the uncertain quantities
    seed = 5101                    # the design's seed (the same seed gives the same draws)
    design = "lhs"                 # "random" | "lhs" | "sobol" (telecrane.sweep.spec.DESIGNS)
    # weight = 1.0                 # the weight of every draw case

    [draws.params."plant.mp"]      # the sweep's grammar (docs/sweeps.md), unchanged
    dist = "uniform"
    low = -0.5
    high = 1.0
    scale = "relative"

The draws are made by the sweep's own generator: the table is turned into a
:class:`telecrane.sweep.spec.SweepSpec` (inline base = the tuning's base scenario) and its runs
are built by :func:`telecrane.sweep.engine.build_tasks`, so the grammar, the design, the scales
and the per-draw sensor-noise seeds (``SeedSequence(seed, spawn_key=(i,))``) are those of
``telecrane sweep``. The draws depend on ``seed``, ``design``, ``draws`` and the quantities
only, never on the controller: specs for different controllers with the same ``[draws]`` table
tune on the *same* draws (paired). Each draw becomes one :class:`telecrane.tuning.Case`
(``d000``, ``d001``, ...) whose overrides set the drawn values and the draw's seed.

The objective combines the draw scores with ``aggregate`` (:func:`aggregate_scores`): ``"max"``
(the worst draw) or ``"quantile"`` with ``quantile = q`` (the empirical q-quantile of the draw
scores). A diverged or failed draw scores the tuning's divergence penalty (between P and 2 P),
so it dominates any finite metric sum when P is chosen large.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from telecrane.errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.scenario import Scenario
    from telecrane.sweep.spec import SweepSpec
    from telecrane.tuning import Case

__all__ = ["DRAW_KEYS", "DrawCases", "aggregate_scores", "check_quantile", "parse_draws"]

#: Keys of a tuning spec's ``[draws]`` table.
DRAW_KEYS = ("draws", "seed", "design", "weight", "params")


def check_quantile(aggregate: str, quantile: Any) -> float | None:
    """Validate the ``quantile`` of an objective against its ``aggregate``.

    Returns the quantile as a float (``aggregate = "quantile"``) or None.

    Raises
    ------
    ConfigError
        ``aggregate = "quantile"`` without ``0 < quantile <= 1``, or a quantile given with
        another aggregate (it would be ignored).
    """
    if aggregate != "quantile":
        if quantile is not None:
            raise ConfigError(
                f"objective.quantile: only used with aggregate = 'quantile', got quantile = "
                f"{quantile!r} with aggregate = {aggregate!r} (it would be ignored). Remove it or "
                "set aggregate = 'quantile'."
            )
        return None
    if isinstance(quantile, bool) or not isinstance(quantile, int | float):
        raise ConfigError(
            f"objective.quantile: aggregate = 'quantile' needs a number 0 < quantile <= 1, got "
            f"{quantile!r}. Add e.g. quantile = 0.9."
        )
    q = float(quantile)
    if not 0.0 < q <= 1.0:
        raise ConfigError(
            f"objective.quantile: expected 0 < quantile <= 1, got {q!r}. Use e.g. 0.9 (1 is the "
            "worst case, the same as aggregate = 'max')."
        )
    return q


def aggregate_scores(
    scores: Sequence[float], aggregate: str, quantile: float | None = None
) -> float:
    """Combine the weighted case scores ``w_c J_c`` into the objective.

    ``"sum"``: their sum; ``"max"``: the largest (worst case); ``"quantile"``: the empirical
    ``q``-quantile, the smallest score ``s`` with at least a fraction ``q`` of the scores
    ``<= s``: the ``ceil(q n)``-th smallest (no interpolation, so the value is one case's score,
    the same as ``numpy.quantile(..., method="inverted_cdf")``). With ``q = 0.9`` and 16
    draws it is the 15th smallest: one draw may be worse.
    """
    s = [float(x) for x in scores]
    if not s:
        raise ValueError("aggregate_scores: no scores to combine")
    if aggregate == "sum":
        return float(math.fsum(s))
    if aggregate == "max":
        return max(s)
    if aggregate == "quantile":
        q = check_quantile(aggregate, quantile)
        k = max(1, math.ceil(q * len(s) - 1e-12))
        return sorted(s)[k - 1]
    raise ConfigError(
        f"objective.aggregate: expected 'sum', 'max' or 'quantile', got {aggregate!r}."
    )


@dataclass(frozen=True)
class DrawCases:
    """The draws of a robust tuning and the cases built from them.

    Attributes
    ----------
    spec : SweepSpec
        The sweep specification that generated the draws (inline base: the tuning's base).
    cases : tuple of Case
        One case per draw, ``d000`` ... (overrides: the drawn values and the draw's seed).
    samples : tuple of dict
        The drawn numbers before scaling, ``{path: draw}``, one per draw.
    values : tuple of dict
        The values the runs use (after scaling, SI units), ``{path: value}``, one per draw.
    seeds : tuple of int
        The per-draw seeds (sensor noise), shared by every controller.
    """

    spec: SweepSpec
    cases: tuple[Case, ...]
    samples: tuple[dict[str, Any], ...]
    values: tuple[dict[str, Any], ...]
    seeds: tuple[int, ...]

    @property
    def seed(self) -> int:
        """The design's seed (what a held-out comparison must not reuse)."""
        return int(self.spec.seed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able description (for ``summary.json``)."""
        return {
            "draws": self.spec.draws,
            "seed": self.spec.seed,
            "design": self.spec.design,
            "params": [
                {"path": p.path, "dist": p.dist.kind, **dict(p.dist.params), "scale": p.scale}
                for p in self.spec.params
            ],
            "values": list(self.values),
            "seeds": list(self.seeds),
        }


def _overrides(path: str, cfg: Mapping[str, Any]) -> tuple[str, Any]:
    """The override that sets ``path`` in a scenario dict: a list element sets its whole list
    (``faults.delta.1`` -> ``("faults.delta", [...])``), since scenario overrides are by key."""
    from telecrane.config.paths import get as get_path

    parts = path.split(".")
    for i in range(1, len(parts)):
        parent = get_path(cfg, ".".join(parts[:i]))
        if isinstance(parent, list):
            return ".".join(parts[:i]), list(parent)
    return path, get_path(cfg, path)


def parse_draws(table: Any, base: Scenario, where: str = "[draws]") -> DrawCases:
    """Build the draw cases of a ``[draws]`` table for the base scenario ``base``.

    Raises
    ------
    ConfigError
        An unknown key, a bad number of draws, seed or design, or any error of the sweep grammar
        (unknown distribution or path, impossible parameters), named with ``where``.
    """
    from telecrane.sweep.engine import build_tasks
    from telecrane.sweep.spec import parse_spec
    from telecrane.tuning import Case

    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: expected a table with draws, seed, design and params.")
    unknown = [k for k in table if k not in DRAW_KEYS]
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {unknown}; valid keys are {list(DRAW_KEYS)}. Remove or "
            "rename them."
        )
    n = table.get("draws")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(
            f"{where}.draws: expected a positive integer (the number of draws), got {n!r}."
        )
    params = table.get("params")
    if not isinstance(params, Mapping) or not params:
        raise ConfigError(
            f'{where}.params: expected at least one quantity, e.g. [draws.params."plant.mp"] '
            'dist = "uniform", low = -0.5, high = 1.0, scale = "relative" (docs/sweeps.md).'
        )
    weight = table.get("weight", 1.0)
    sweep = {k: table[k] for k in ("seed", "design") if k in table}
    doc = {
        "sweep": {"name": "tuning-draws", "draws": n, **sweep},
        "base": {"scenario": "inline", "config": base.to_dict()},
        "controllers": {"tuned": {}},
        "params": params,
    }
    try:
        spec = parse_spec(doc)
        tasks = build_tasks(spec)
    except ConfigError as exc:
        msg = str(exc).replace("sweep.", "draws.")
        raise ConfigError(f"{where}: {msg}") from None
    cases = []
    for t in tasks:
        sets = dict(_overrides(p, t.config) for p in spec.input_names)
        sets["seed"] = int(t.seed)
        try:
            cases.append(Case(name=f"d{t.draw:03d}", weight=weight, set=tuple(sets.items())))
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return DrawCases(
        spec=spec,
        cases=tuple(cases),
        samples=tuple(spec.samples()),
        values=tuple(dict(t.inputs) for t in tasks),
        seeds=tuple(int(t.seed) for t in tasks),
    )
