"""The outcome of a tuning run (:class:`TuningResult`) and the files ``telecrane tune`` writes.

:func:`write_files` writes into a folder:

``history.csv``
    every evaluation (baseline first): parameter values, objective, best so far, per-case
    statuses and metrics.
``best.toml``
    the tuned controller configuration as a scenario file (``[controller]`` table; the other
    scenario fields take their defaults, so ``telecrane simulate DIR/best.toml`` runs the tuned
    controller on the paper's scenario).
``tuned_scenario.toml``
    the resolved base scenario with the tuned gains (``telecrane.config.dump_scenario``).
``summary.json``
    settings, baseline vs tuned gains, objective and every metric of every case, improvement.
``convergence.png``
    objective of each evaluation and the best so far against the evaluation number.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from telecrane.scenario import Scenario
    from telecrane.tuning.spec import TuningSpec

__all__ = ["OUTPUT_FILES", "TuningResult", "summary", "write_files"]

#: The files :func:`write_files` writes (``summary.json`` last).
OUTPUT_FILES = (
    "history.csv",
    "best.toml",
    "tuned_scenario.toml",
    "summary.json",
    "convergence.png",
)


@dataclass(frozen=True)
class TuningResult:
    """The outcome of :func:`tune` (every number measured in the same run)."""

    best_params: dict[str, float]
    """Gains of the best evaluation (path -> value)."""
    best_objective: float
    """Objective J of ``best_params`` (lower is better)."""
    baseline_params: dict[str, float]
    """The untuned gains (path -> value)."""
    baseline_objective: float
    """Objective J of the untuned gains, measured in this run (same scales)."""
    improvement: float
    """``1 - best_objective / baseline_objective`` (> 0: tuning helped; NaN if J_base is 0 or
    not finite)."""
    history: pd.DataFrame
    """One row per evaluation: eval, phase ('baseline' | 'search'), cached, the parameter
    values, objective, best_so_far, status, wall_time and per-case columns."""
    scenario: Scenario
    """The base scenario with the best gains (the resolved tuned scenario)."""
    method: str
    """The optimiser used."""
    budget: int
    """The search budget (evaluations requested by the optimiser)."""
    seed: int
    """The seed of the search."""
    scales: dict[str, float] = field(default_factory=dict)
    """Normalisers per ``"<case>.<metric>"`` (empty when none were used)."""
    notes: tuple[str, ...] = ()
    """Remarks on the run (unnormalised terms, baseline outside the box, early stops)."""
    n_simulated: int = 0
    """Evaluations actually computed (the rest were served from the cache)."""

    best_eval: int = -1
    """``eval`` number (history index) of the best search evaluation (the first of ties)."""

    @property
    def best_row(self) -> pd.Series:
        """The history row of the best evaluation."""
        return self.history.loc[self.best_eval]

    @property
    def baseline_row(self) -> pd.Series:
        """The history row of the baseline evaluation."""
        return self.history.loc[0]


def write_files(res: TuningResult, spec: TuningSpec, folder: Path) -> None:
    """Write the :data:`OUTPUT_FILES` of a tuning run into the existing ``folder``."""
    from telecrane.config import dump_scenario

    folder = Path(folder)
    res.history.to_csv(folder / "history.csv", index=False)
    _write_best(res, spec, folder / "best.toml")
    dump_scenario(
        res.scenario,
        folder / "tuned_scenario.toml",
        description=f"tuned by telecrane tune ({spec.name}, {spec.method}, seed {spec.seed})",
    )
    (folder / "summary.json").write_text(
        json.dumps(summary(res, spec), indent=2, default=_json_default, allow_nan=True) + "\n",
        encoding="utf-8",
    )
    _plot(res, folder / "convergence.png")


def _json_default(v: object) -> object:
    import numpy as np

    if isinstance(v, np.generic):
        return v.item()
    return str(v)


def _write_best(res: TuningResult, spec: TuningSpec, path: Path) -> None:
    from telecrane.config import FORMAT_VERSION, dumps_toml

    cfg = res.scenario.controller.to_dict()
    unset = [f"controller.{k}" for k, v in cfg.items() if v is None]
    cfg = {k: v for k, v in cfg.items() if v is not None}
    doc: dict[str, Any] = {
        "format": FORMAT_VERSION,
        "description": (
            f"controller tuned by telecrane tune ({spec.name}): objective "
            f"{res.best_objective:.6g} vs {res.baseline_objective:.6g} untuned"
        ),
    }
    if unset:
        doc["unset"] = unset
    # the preset names the case (the paper's, undisturbed); [controller] overrides its gains
    doc["preset"] = {"controller": cfg["name"]}
    doc["controller"] = cfg
    header = (
        "# Tuned controller configuration (written by `telecrane tune`).\n"
        "# A scenario file: [preset] starts from the paper's scenario (no wind or faults;\n"
        '# add disturbance = "wind+faults" for them) and [controller] sets the tuned gains;\n'
        "# merge the [controller] table into your own scenario file to use them elsewhere.\n"
    )
    path.write_text(header + dumps_toml(doc), encoding="utf-8")


def summary(res: TuningResult, spec: TuningSpec) -> dict[str, Any]:
    """The content of ``summary.json``: settings, gains, objectives, per-case metrics, notes."""
    from telecrane.tuning.problem import Objective

    problem = spec.problem
    obj = problem.objective
    base_row = res.baseline_row
    best_row = res.best_row
    cases = {}
    if isinstance(obj, Objective):
        for c in obj.cases:
            pre = f"{c.name}."
            cases[c.name] = {
                "weight": c.weight,
                "baseline": {
                    "objective": float(base_row[pre + "objective"]),
                    "status": base_row[pre + "status"],
                    "metrics": {m: float(base_row[pre + m]) for m in obj.terms},
                },
                "tuned": {
                    "objective": float(best_row[pre + "objective"]),
                    "status": best_row[pre + "status"],
                    "metrics": {m: float(best_row[pre + m]) for m in obj.terms},
                },
            }
    return {
        "name": spec.name,
        "description": spec.description,
        "method": res.method,
        "budget": res.budget,
        "seed": res.seed,
        "workers": spec.workers,
        "controller": problem.base.controller.name,
        "parameters": {
            p.path: {"low": p.low, "high": p.high, "scale": p.scale} for p in problem.parameters
        },
        "objective": (
            {
                "terms": dict(obj.terms),
                "aggregate": obj.aggregate,
                "normalize": obj.normalize,
                "divergence_penalty": obj.divergence_penalty,
                "quantile": obj.quantile,
            }
            if isinstance(obj, Objective)
            else repr(obj)
        ),
        "baseline": {"params": res.baseline_params, "objective": res.baseline_objective},
        "tuned": {
            "params": res.best_params,
            "objective": res.best_objective,
            "eval": res.best_eval,
        },
        "improvement": res.improvement,
        "cases": cases,
        "scales": res.scales,
        "n_evaluations": int(len(res.history) - 1),
        "n_simulated": res.n_simulated,
        "wall_time_s": float(res.history["wall_time"].sum()),
        "notes": list(res.notes),
        "draws": spec.draws.to_dict() if spec.draws is not None else None,
    }


def _plot(res: TuningResult, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    h = res.history
    ev = h["eval"].to_numpy()
    j = h["objective"].to_numpy(dtype=float)
    fig, ax = plt.subplots(figsize=(7.0, 4.0), constrained_layout=True)
    ax.plot(ev, j, ".", color="0.55", ms=4, label="evaluation")
    ax.plot(
        ev, h["best_so_far"].to_numpy(dtype=float), "-", color="C0", lw=1.8, label="best so far"
    )
    ax.axhline(res.baseline_objective, color="C3", ls="--", lw=1.2, label="baseline (untuned)")
    ax.plot([res.best_eval], [res.best_objective], "*", color="C1", ms=12, label="tuned")
    finite = j[np.isfinite(j)]
    if finite.size and np.all(finite > 0) and finite.max() / finite.min() > 20:
        ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective J")
    ax.set_title(f"{res.method}, budget {res.budget}, seed {res.seed}")
    ax.legend(loc="best", fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)
