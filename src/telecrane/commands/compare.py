"""``telecrane compare SPEC --out DIR``: every controller on the same held-out draws.

See :mod:`telecrane.compare` and docs/compare.md.
"""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "compare",
        help="compare controllers on the same held-out uncertainty draws, with a report",
        description=(
            "Run every controller of a comparison spec on the same held-out draws (the sweep "
            "engine: paired, resumable) and write report.md, report.html, figures and tables: "
            "failure rates with Wilson intervals, metric distributions, paired differences, a "
            "computed ranking and the estimator against the lumped mismatch."
        ),
    )
    p.add_argument(
        "spec", metavar="SPEC", help="comparison TOML, or a shipped name (paper_uncertainty)"
    )
    p.add_argument("--out", required=True, metavar="DIR", help="result folder (resumed if present)")
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="process-pool size (default: $TELECRANE_WORKERS, else all cores)",
    )
    p.add_argument("--serial", action="store_true", help="run in this process, one at a time")
    p.add_argument("--force", action="store_true", help="delete the runs in DIR and start over")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import time

    from telecrane.compare import load_compare_spec, run_compare
    from telecrane.errors import ConfigError

    if args.serial and args.workers is not None:
        raise ConfigError("--serial and --workers: a serial run has no pool; drop one of them.")
    if args.workers is not None and args.workers < 1:
        raise ConfigError(f"--workers: expected an integer >= 1, got {args.workers}.")
    spec = load_compare_spec(args.spec)
    t0 = time.perf_counter()
    res = run_compare(
        spec,
        args.out,
        executor="serial" if args.serial else "process",
        workers=args.workers,
        force=args.force,
        progress=not args.no_progress,
    )
    sw = res.sweep
    print(
        f"telecrane compare: {spec.name}: {sw.n_total} runs ({sw.n_run} run now, "
        f"{sw.n_skipped} resumed), {sw.n_failed} failed; {time.perf_counter() - t0:.1f} s"
    )
    rank = res.out / "ranking.csv"
    if rank.exists():
        import pandas as pd

        for _, r in pd.read_csv(rank).iterrows():
            print(
                f"  {r['place']}. {r['controller']}: mean rank {r['mean_rank']:.3f} "
                f"[{r['low95']:.3f}, {r['high95']:.3f}], {r['failures']} failures"
            )
    print(f"  wrote {res.out / 'report.md'} and {res.out / 'report.html'}")
    return 0
