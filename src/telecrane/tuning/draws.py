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

The objective combines the draw scores with ``aggregate``
(:func:`telecrane.tuning.scoring.aggregate_scores`, re-exported here): ``"max"``
(the worst draw) or ``"quantile"`` with ``quantile = q`` (the empirical q-quantile of the draw
scores). A diverged or failed draw scores the tuning's divergence penalty (between P and 2 P),
so it dominates any finite metric sum when P is chosen large.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from telecrane.config.paths import dotted, get, parse
from telecrane.errors import ConfigError
from telecrane.tuning.problem import Case
from telecrane.tuning.scoring import aggregate_scores, check_quantile
from telecrane.validation import check_keys

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.scenario import Scenario
    from telecrane.sweep.spec import SweepSpec

__all__ = ["DRAW_KEYS", "DrawCases", "aggregate_scores", "check_quantile", "parse_draws"]

#: Keys of a tuning spec's ``[draws]`` table.
DRAW_KEYS = ("draws", "seed", "design", "weight", "params")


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
    parts = parse(path)
    for i in range(1, len(parts)):
        parent = get(cfg, parts[:i])
        if isinstance(parent, list):
            return dotted(parts[:i]), list(parent)
    return path, get(cfg, parts)


def parse_draws(table: object, base: Scenario, where: str = "[draws]") -> DrawCases:
    """Build the draw cases of a ``[draws]`` table for the base scenario ``base``.

    Raises
    ------
    ConfigError
        An unknown key, a bad number of draws, seed or design, or any error of the sweep grammar
        (unknown distribution or path, impossible parameters), named with ``where``.
    """
    from telecrane.sweep.engine import build_tasks
    from telecrane.sweep.spec import parse_spec

    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: expected a table with draws, seed, design and params.")
    check_keys(table, DRAW_KEYS, where)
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
