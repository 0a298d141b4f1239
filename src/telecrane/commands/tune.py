"""``telecrane tune SPEC.toml --out DIR``: tune controller gains (see :mod:`telecrane.tuning`).

Writes into ``DIR`` the files of :func:`telecrane.tuning.result.write_files` (``history.csv``,
``best.toml``, ``tuned_scenario.toml``, ``summary.json``, ``convergence.png``).

A non-empty ``DIR`` is refused unless ``--force`` is given (then the files above are
overwritten; other files in ``DIR`` are left alone).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from telecrane.scenarios import shipped

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.tuning import TuningResult, TuningSpec

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``tune`` subcommand to the CLI's subparsers."""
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
    """Run ``telecrane tune``: load the spec, apply the overrides, tune, write; exit status 0."""
    import dataclasses
    import math

    from telecrane.errors import ConfigError
    from telecrane.outdir import FolderLock, check_writable, is_empty
    from telecrane.tuning import load_tuning_spec
    from telecrane.tuning.result import OUTPUT_FILES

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


def _tune_and_write(spec: TuningSpec, out: Path) -> TuningResult:
    """Tune, then write every output file into a staged folder moved into ``out`` at once.

    Called with ``out`` locked (:class:`telecrane.outdir.FolderLock`): a second ``tune`` into
    the same folder is refused, and Ctrl-C during the search leaves ``out`` as it was.
    """
    from telecrane.outdir import staged_folder
    from telecrane.tuning import tune
    from telecrane.tuning.result import write_files

    res = tune(
        spec.problem,
        method=spec.method,
        budget=spec.budget,
        seed=spec.seed,
        workers=spec.workers,
        popsize=spec.popsize,
    )
    with staged_folder(out, last=("summary.json",)) as tmp:
        write_files(res, spec, tmp)
    return res


def _check_method_options(spec: TuningSpec, over: dict[str, object]) -> None:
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
