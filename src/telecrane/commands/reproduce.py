"""``telecrane reproduce``: the paper's Section 4 (figures, Tables 3-4, report).

See :mod:`telecrane.reproduce` for what is run and written.
"""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` subcommand."""
    p = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's Section 4: figures, Tables 3-4 and a report",
        description=(
            "Run every case of the paper's Section 4 (NFOC at alpha = 1, 0.95, 0.9, SMC, PID "
            "as printed and stabilised; nominal, wind, wind + faults; the sensitivity study; "
            "the literal readings) in parallel, and write figures (PNG + SVG), Tables 3-4 "
            "beside the paper's values (CSV + Markdown), report.md and a self-contained "
            "report.html, and every run's time series and resolved scenario."
        ),
    )
    p.add_argument("--out", default="results", help="output folder (default: results)")
    p.add_argument(
        "--quick",
        action="store_true",
        help="coarser controller period (10 ms) for a first look in about half a minute",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="replace an existing output folder of an earlier reproduction completely "
        "(without it, a re-run into the same folder resumes: complete runs are reused)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="parallel processes (default: $TELECRANE_WORKERS, else all cores)",
    )
    p.add_argument("--ts", type=float, default=None, help="controller period Ts [s] of every run")
    p.add_argument(
        "--engine",
        choices=("compiled", "numpy"),
        default="compiled",
        help="simulation engine (numpy is the slow reference)",
    )
    p.add_argument(
        "--docs-figures",
        default=None,
        metavar="DIR",
        help="also write DIR/luff_orders.png (the Fig. 3 equivalent, for the README)",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bars or summary table (one closing line only)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the reproduction; exit status 0 when every run produced a result, 1 otherwise.

    Ctrl-C: exit status 130 and one line; the runs finished so far stay in ``OUT/runs`` and
    the same command resumes from them.
    """
    import sys

    from telecrane import exit_codes
    from telecrane.reproduce import reproduce

    try:
        summary = reproduce(
            out=args.out,
            quick=args.quick,
            force=args.force,
            workers=args.workers,
            progress=not args.no_progress,
            engine=args.engine,
            docs_figures=args.docs_figures,
            Ts=args.ts,
        )
    except KeyboardInterrupt:
        print(
            f"telecrane reproduce: interrupted; the finished runs are kept in {args.out}/runs. "
            "Re-run the same command to resume (add --force to start over).",
            file=sys.stderr,
        )
        return exit_codes.INTERRUPTED
    if args.no_progress:
        statuses = [o.status for o in summary.outcomes.values()]
        resumed = f", {summary.resumed} resumed" if summary.resumed else ""
        print(
            f"telecrane reproduce: {len(statuses)} runs ({statuses.count('ok')} ok, "
            f"{statuses.count('diverged')} diverged, {summary.n_failed} errors{resumed}) in "
            f"{summary.wall_time:.1f} s; report: {summary.out / 'report.md'}"
        )
    return exit_codes.OK if summary.n_failed == 0 else exit_codes.DIVERGED
