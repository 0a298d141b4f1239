"""``telecrane sweep SPEC.toml --out DIR``: a robustness sweep (see :mod:`telecrane.sweep`).

Runs every draw of the specification's uncertain quantities with every controller on a local
process pool (all cores by default, or ``$TELECRANE_WORKERS``) or, with ``--scheduler ADDRESS``,
on a Dask cluster. Every finished run is stored at once; re-running the same command resumes
where it stopped, and a changed specification in an existing ``DIR`` is refused (``--force``
starts over).
"""

from __future__ import annotations

import argparse
import sys

from telecrane.scenarios import shipped


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "sweep",
        help="robustness sweep: many draws of uncertain parameters, every controller on each",
        description=(
            "Run a sweep specification (TOML): controllers x draws of uncertain quantities, "
            "written as one tidy Parquet table with summaries, sensitivity and figures. "
            "Resumable: re-run the same command to continue an interrupted sweep."
        ),
    )
    p.add_argument(
        "spec",
        metavar="SPEC",
        help="sweep specification TOML file, or the name of a shipped example: "
        + ", ".join(shipped("sweeps")),
    )
    p.add_argument("--out", required=True, metavar="DIR", help="result folder")
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on this Dask scheduler (e.g. tcp://127.0.0.1:8786); needs telecrane[dask]",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="local process-pool size (default: $TELECRANE_WORKERS, else all cores)",
    )
    p.add_argument("--serial", action="store_true", help="run in this process, one run at a time")
    p.add_argument(
        "--chunk-size",
        type=int,
        default=None,
        help="runs per submitted task (default: the number of controllers)",
    )
    p.add_argument(
        "--draws",
        type=int,
        default=None,
        help="override the specification's number of draws (a different sweep: new DIR)",
    )
    p.add_argument(
        "--force", action="store_true", help="delete an existing sweep in DIR and start over"
    )
    p.add_argument(
        "--allow-runner",
        action="store_true",
        help="trust a specification that names its own sweep.runner = 'module:function' (code "
        "the file would import and call); without it only registered runners are accepted",
    )
    p.add_argument("--no-reports", action="store_true", help="write the table only")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import dataclasses
    from concurrent.futures.process import BrokenProcessPool

    from telecrane.errors import ConfigError
    from telecrane.sweep import load_spec, run_sweep

    _check_executor_options(args)
    spec = load_spec(args.spec, allow_runner=args.allow_runner)
    if args.draws is not None:
        if args.draws < 1:
            raise ConfigError(f"--draws: expected a positive integer, got {args.draws}.")
        spec = dataclasses.replace(spec, draws=args.draws)
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: expected a positive integer, got {args.workers}.")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise ConfigError(f"--chunk-size: expected a positive integer, got {args.chunk_size}.")
    executor = "serial" if args.serial else ("dask" if args.scheduler else "process")
    try:
        outcome = run_sweep(
            spec,
            args.out,
            executor=executor,
            workers=args.workers,
            chunk_size=args.chunk_size,
            scheduler=args.scheduler,
            force=args.force,
            progress=not args.quiet,
            reports=not args.no_reports,
        )
    except ImportError as exc:
        if "telecrane[dask]" not in str(exc):
            raise
        print(f"telecrane sweep: error: {exc}", file=sys.stderr)
        return 2
    except BrokenProcessPool as exc:
        print(
            f"telecrane sweep: error: a worker process died ({exc}); a run may have crashed the "
            f"interpreter or exhausted memory. Finished runs are stored in {args.out}: re-run to "
            "resume, or add --serial to see which run fails.",
            file=sys.stderr,
        )
        return 2  # an OS-level failure, not "diverged" (1)
    except KeyboardInterrupt:
        print(
            f"telecrane sweep: interrupted; finished runs are stored in {args.out}. "
            "Re-run the same command to resume.",
            file=sys.stderr,
        )
        return 130
    if not args.quiet:
        _print_summary(outcome)
    if outcome.n_total and outcome.n_failed == outcome.n_total:
        first = outcome.table["message"].iloc[0].splitlines()[0] if len(outcome.table) else ""
        print(
            f"telecrane sweep: every one of the {outcome.n_total} runs failed (first: "
            f"{first}); see {outcome.out}/results.csv",
            file=sys.stderr,
        )
        return 1
    return 0


def _check_executor_options(args: argparse.Namespace) -> None:
    """Refuse options that the chosen executor would ignore (before anything is read or run).

    ``--serial`` runs in this process: ``--workers`` (pool size), ``--scheduler`` (Dask) and
    ``--chunk-size`` (runs per submitted task) have no meaning there. ``--scheduler`` runs on
    the Dask cluster, whose size is the cluster's: ``--workers`` (local pool) has none.
    """
    from telecrane.errors import ConfigError

    given = {
        "--workers": args.workers is not None,
        "--scheduler": args.scheduler is not None,
        "--chunk-size": args.chunk_size is not None,
    }
    if args.serial:
        clash = [k for k in ("--workers", "--scheduler", "--chunk-size") if given[k]]
        if clash:
            raise ConfigError(
                f"--serial runs one run at a time in this process, so {' and '.join(clash)} "
                f"would be ignored; drop {' and '.join(clash)} or drop --serial."
            )
    if given["--scheduler"] and given["--workers"]:
        raise ConfigError(
            "--workers sets the size of the local process pool, which --scheduler does not "
            "use (the Dask cluster has its own workers); drop --workers or drop --scheduler."
        )


def _print_summary(outcome) -> None:
    from rich.console import Console
    from rich.table import Table

    from telecrane.sweep import analysis

    console = Console()
    df = outcome.table
    fr = analysis.failure_rates(df).set_index("controller")
    shown = outcome.metrics[:6]
    summ = analysis.summary(df, shown).set_index(["controller", "metric"])
    table = Table(title=f"sweep: {outcome.n_total} runs ({outcome.n_skipped} resumed)")
    table.add_column("controller")
    table.add_column("failed")
    for m in shown:
        table.add_column(f"{m}\nmedian / p95 / max", justify="right")
    for c in fr.index:
        cells = [c, f"{int(fr.loc[c, 'failures'])}/{int(fr.loc[c, 'runs'])}"]
        for m in shown:
            r = summ.loc[(c, m)]
            cells.append(
                "-" if r["n"] == 0 else f"{r['median']:.3g} / {r['p95']:.3g} / {r['max']:.3g}"
            )
        table.add_row(*cells)
    console.print(table)
    rate = outcome.n_run / outcome.wall_time if outcome.wall_time > 0 else float("nan")
    console.print(
        f"{outcome.n_run} runs executed in {outcome.wall_time:.1f} s ({rate:.2f} runs/s); "
        f"results in {outcome.out}/results.parquet"
    )
