"""``telecrane tune SPEC.toml --out DIR``: tune controller gains (see :mod:`telecrane.tuning`).

Writes into ``DIR``:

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

A non-empty ``DIR`` is refused unless ``--force`` is given (then the files above are
overwritten; other files in ``DIR`` are left alone).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from telecrane.scenarios import shipped

#: The files ``telecrane tune`` writes.
OUTPUT_FILES = (
    "history.csv",
    "best.toml",
    "tuned_scenario.toml",
    "summary.json",
    "convergence.png",
)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "tune",
        help="tune controller gains against weighted metrics over several scenarios",
        description=(
            "Minimise a weighted sum of closed-loop metrics over boxes of controller gains "
            "(differential evolution, Nelder-Mead or random search), over one or more cases "
            "(nominal, wind, faults, parameter changes). Writes the history, the tuned config, "
            "a summary and a convergence plot."
        ),
    )
    p.add_argument(
        "spec",
        metavar="SPEC",
        help="tuning specification TOML, or the name of a shipped example: "
        + ", ".join(shipped("tuning")),
    )
    p.add_argument("--out", required=True, metavar="DIR", help="result folder")
    p.add_argument("--budget", type=int, default=None, help="override [tune].budget")
    p.add_argument(
        "--method",
        default=None,
        choices=("differential_evolution", "nelder-mead", "random"),
        help="override [tune].method",
    )
    p.add_argument("--seed", type=int, default=None, help="override [tune].seed")
    p.add_argument("--workers", type=int, default=None, help="override [tune].workers")
    p.add_argument("--force", action="store_true", help="write into a non-empty DIR")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import dataclasses
    import math

    from telecrane.errors import ConfigError
    from telecrane.outdir import FolderLock, check_writable, is_empty
    from telecrane.tuning import load_tuning_spec

    out = Path(args.out)
    check_writable(out, "--out")
    if not is_empty(out) and not args.force:
        raise FileExistsError(
            f"--out {str(out)!r} is not empty; choose a new folder or pass --force to overwrite "
            f"the tuning files ({', '.join(OUTPUT_FILES)})."
        )
    spec = load_tuning_spec(args.spec)
    over = {}
    for key in ("budget", "method", "seed", "workers"):
        v = getattr(args, key)
        if v is not None:
            over[key] = v
    for key in ("budget", "workers"):
        if key in over and over[key] < 1:
            raise ConfigError(f"--{key}: expected an integer >= 1, got {over[key]}.")
    if "seed" in over and over["seed"] < 0:
        raise ConfigError(f"--seed: expected an integer >= 0, got {over['seed']}.")
    spec = dataclasses.replace(spec, **over)
    _check_method_options(spec, over)
    with FolderLock(out, "--out"):
        res = _tune_and_write(spec, out)
    if not args.quiet:
        print(f"telecrane tune: {spec.name}: {spec.method}, budget {spec.budget}, seed {spec.seed}")
        w = max(len(p) for p in res.best_params)
        for p, v in res.best_params.items():
            print(f"  {p:<{w}}  {res.baseline_params[p]:>12.6g} -> {v:.6g}")
        imp = res.improvement
        imp_s = f"{100 * imp:.2f} %" if math.isfinite(imp) else "n/a"
        print(
            f"  objective {res.baseline_objective:.6g} (baseline) -> {res.best_objective:.6g} "
            f"(tuned), improvement {imp_s}; {res.n_simulated} evaluations simulated"
        )
        for note in res.notes:
            print(f"  note: {note}")
        print(f"  wrote {', '.join(OUTPUT_FILES)} to {out}")
    return 0


def _tune_and_write(spec, out: Path):
    """Tune, then write every output file into a staged folder moved into ``out`` at once.

    Called with ``out`` locked (:class:`telecrane.outdir.FolderLock`): a second ``tune`` into
    the same folder is refused, and Ctrl-C during the search leaves ``out`` as it was.
    """
    import json

    from telecrane.config import dump_scenario
    from telecrane.outdir import staged_folder
    from telecrane.tuning import tune

    res = tune(
        spec.problem,
        method=spec.method,
        budget=spec.budget,
        seed=spec.seed,
        workers=spec.workers,
        popsize=spec.popsize,
    )
    with staged_folder(out, last=("summary.json",)) as tmp:
        res.history.to_csv(tmp / "history.csv", index=False)
        _write_best(res, spec, tmp / "best.toml")
        dump_scenario(
            res.scenario,
            tmp / "tuned_scenario.toml",
            description=f"tuned by telecrane tune ({spec.name}, {spec.method}, seed {spec.seed})",
        )
        summary = _summary(res, spec)
        (tmp / "summary.json").write_text(
            json.dumps(summary, indent=2, default=_json_default, allow_nan=True) + "\n",
            encoding="utf-8",
        )
        _plot(res, tmp / "convergence.png")
    return res


def _check_method_options(spec, over: dict) -> None:
    """Refuse a method-specific option (from the file or the command line) the method ignores.

    The spec file was checked on its own (:func:`telecrane.tuning.parse_tuning_spec`); this
    catches the combinations a ``--method``, ``--seed`` or ``--workers`` override creates, and
    says where each side came from.
    """
    from telecrane.errors import ConfigError

    def origin(key: str) -> str:
        return f"--{key} {over[key]}" if key in over else f"[tune].{key} = {getattr(spec, key)!r}"

    clash = []
    if spec.popsize is not None and spec.method != "differential_evolution":
        clash.append(("popsize", "'differential_evolution'"))
    if spec.method == "nelder-mead" and spec.seed != 0:
        clash.append(("seed", "'differential_evolution', 'random'"))
    if spec.method == "nelder-mead" and spec.workers != 1:
        clash.append(("workers", "'differential_evolution', 'random'"))
    if clash:
        key, methods = clash[0]
        raise ConfigError(
            f"{origin(key)} applies to method(s) {methods} only, but the method is "
            f"{origin('method')}, which would ignore it. Remove the option (from the spec file "
            "or the command line) or choose a method that uses it."
        )


def _json_default(v):
    import numpy as np

    if isinstance(v, np.generic):
        return v.item()
    return str(v)


def _write_best(res, spec, path) -> None:
    from telecrane.config import FORMAT_VERSION, dumps_toml

    cfg = res.scenario.controller.to_dict()
    unset = [f"controller.{k}" for k, v in cfg.items() if v is None]
    cfg = {k: v for k, v in cfg.items() if v is not None}
    doc = {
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


def _summary(res, spec) -> dict:
    from telecrane.tuning import Objective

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


def _plot(res, path) -> None:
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
