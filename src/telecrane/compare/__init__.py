"""``telecrane compare``: every controller on the same held-out uncertainty draws.

The fair comparison of issue 9: a specification (:mod:`telecrane.compare.spec`, the sweep's
grammar plus gains per controller) is run by the sweep engine (paired, resumable; locally on the
one process executor of :mod:`telecrane.execution`, or on Dask)
with the run functions of :mod:`telecrane.compare.runner` (metrics, Aw/Af, estimator tracking),
and :mod:`telecrane.compare.report` writes the tables, figures and report.md / report.html from
the numbers (:mod:`telecrane.compare.stats`: Wilson intervals, paired differences, ranking).

Result folder ``DIR``::

    DIR/runs/            the sweep folder (sweep.json, draws.parquet, parts/, results.parquet)
    DIR/report.md  DIR/report.html  DIR/figures/compare_*.png
    DIR/ranking.csv  failure_rates.csv  metric_summary.csv  paired.csv  estimator.csv
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from telecrane.compare.spec import CompareSpec, load_compare_spec, parse_compare_spec

__all__ = [
    "CompareOutcome",
    "CompareSpec",
    "load_compare_spec",
    "parse_compare_spec",
    "run_compare",
]


@dataclass(frozen=True)
class CompareOutcome:
    """What :func:`run_compare` did.

    Attributes
    ----------
    out : Path
        The result folder.
    sweep : SweepOutcome
        The sweep engine's outcome (table, runs done and skipped, wall time).
    files : dict
        The report files written, by name.
    """

    out: Path
    sweep: Any
    files: dict[str, Path]


def run_compare(
    spec: CompareSpec | str | Path,
    out: str | Path,
    *,
    executor: str = "process",
    workers: int | None = None,
    force: bool = False,
    progress: bool = False,
    report: bool = True,
    on_record: Any = None,
) -> CompareOutcome:
    """Run (or resume) a comparison into ``out`` and write its report.

    Parameters
    ----------
    spec : CompareSpec or path
        The specification, a TOML file or a shipped name (``"paper_uncertainty"``).
    out : path
        Result folder; the runs go to ``out/runs`` (resumed when it holds the same spec).
    executor : {"process", "serial", "dask"}
        The sweep executor; ``workers`` only with ``"process"``.
    force : bool
        Start the runs over (the sweep's own files in ``out/runs`` are deleted).
    progress : bool
        Show the sweep's progress bar.
    report : bool
        Write the report (the runs are always consolidated).
    on_record : callable, optional
        Called with each run's record after it is stored (the sweep's hook; tests use it).
    """
    from telecrane.compare.report import write_report
    from telecrane.sweep import run_sweep

    if not isinstance(spec, CompareSpec):
        spec = load_compare_spec(spec)
    out = Path(out)
    outcome = run_sweep(
        spec.sweep,
        out / "runs",
        executor=executor,
        workers=workers,
        force=force,
        progress=progress,
        reports=False,
        on_record=on_record,
    )
    files = write_report(spec, outcome.table, out) if report else {}
    return CompareOutcome(out=out, sweep=outcome, files=files)
