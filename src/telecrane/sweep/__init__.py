"""Robustness sweeps: many draws of the uncertain quantities, every controller on every draw.

A sweep specification (TOML, :mod:`telecrane.sweep.spec`) names the controllers, the uncertain
quantities (dotted paths into ``Scenario.to_dict()``) with their distributions, the design
(independent random, Latin hypercube or Sobol'), the number of draws, the seed and the metrics.
:func:`run_sweep` builds one configuration per draw and controller, maps the pure function
``run_case(config, seed) -> dict`` (:func:`telecrane.simulation.run_case`) over them on a local
process pool, in this process, or on a Dask cluster, writes every finished run to its own part
file at once (atomically), resumes from the part files when re-run, and consolidates one tidy
table (``results.parquet``) with summaries, a Spearman sensitivity analysis and figures.

Paired design: draw ``i`` gives the same inputs and the same seed (sensor noise) to every
controller, so controllers are compared on identical conditions.

See ``docs/sweeps.md`` for the specification format and an example.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from telecrane.errors import ConfigError
from telecrane.outdir import FolderLock, check_writable
from telecrane.sweep import analysis
from telecrane.sweep.engine import (
    Task,
    base_configs,
    build_tasks,
    check_executor,
    check_runs,
    execute_chunk,
    iter_results,
)
from telecrane.sweep.spec import (
    DESIGNS,
    DISTRIBUTIONS,
    SCALES,
    Distribution,
    ParamSpec,
    SweepSpec,
    load_spec,
    parse_spec,
)
from telecrane.sweep.store import SpecMismatchError, SweepStore

__all__ = [
    "DESIGNS",
    "DISTRIBUTIONS",
    "SCALES",
    "Distribution",
    "ParamSpec",
    "SpecMismatchError",
    "SweepOutcome",
    "SweepSpec",
    "SweepStore",
    "Task",
    "analysis",
    "base_configs",
    "build_tasks",
    "execute_chunk",
    "load_spec",
    "load_table",
    "parse_spec",
    "run_sweep",
    "write_reports",
]

#: Columns that are not inputs or metrics, in table order.
META_COLUMNS = ("run_id", "draw", "controller", "seed")
STATUS_COLUMNS = ("status", "message", "t_fail", "wall_time")


@dataclasses.dataclass(frozen=True)
class SweepOutcome:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    out : Path
        The result folder.
    table : pandas.DataFrame
        The consolidated table (also in ``out/results.parquet``).
    n_total : int
        Runs in the sweep (draws x controllers).
    n_skipped : int
        Runs found complete on disk and not redone (resume).
    n_run : int
        Runs executed by this call.
    n_failed : int
        Runs of the whole table whose status is not ``"ok"``.
    inputs, metrics : list of str
        The input and metric columns of the table.
    wall_time : float
        Seconds spent executing runs in this call (excluding consolidation and figures).
    files : dict
        The files written by the consolidation, by name.
    """

    out: Path
    table: pd.DataFrame
    n_total: int
    n_skipped: int
    n_run: int
    n_failed: int
    inputs: list[str]
    metrics: list[str]
    wall_time: float
    files: dict[str, Path]


def _progress(total: int, done: int, enabled: bool):
    if not enabled:
        return None, None
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    prog = Progress(
        TextColumn("[bold]sweep"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs  failures: [red]{task.fields[failures]}"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
    )
    task = prog.add_task("sweep", total=total, completed=done, failures=0)
    return prog, task


def _check_metrics(spec: SweepSpec, rec: dict[str, Any]) -> None:
    if spec.metrics is None or rec["status"] != "ok":
        return
    missing = [m for m in spec.metrics if m not in rec["outputs"]]
    if missing:
        raise ConfigError(
            f"sweep.metrics: {missing} are not outputs of {spec.runner}; it returns "
            f"{sorted(rec['outputs'])}. Fix the list (then re-run with --force, since the "
            "specification changes)."
        )


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    *,
    executor: str = "process",
    workers: int | None = None,
    chunk_size: int | None = None,
    scheduler: Any = None,
    force: bool = False,
    progress: bool = False,
    reports: bool = True,
    on_record: Callable[[dict[str, Any]], None] | None = None,
    allow_runner: bool = False,
) -> SweepOutcome:
    """Run (or resume) a sweep into the folder ``out`` and consolidate its results.

    Parameters
    ----------
    spec : SweepSpec or path
        The specification, or a TOML file (or a shipped example's name) to load.
    out : path
        Result folder (see :mod:`telecrane.sweep.store`). A folder bound to another
        specification is refused unless ``force``.
    executor : {"process", "serial", "dask"}
        Local process pool (default), this process, or Dask (implied by ``scheduler``).
    workers : int, optional
        Process-pool size; default ``$TELECRANE_WORKERS``, else all cores. Only with
        ``executor="process"``: given with
        ``"serial"`` or a scheduler it is a ConfigError (it would be ignored).
    chunk_size : int, optional
        Runs per submitted task; default the number of controllers (one draw per task).
    scheduler : str or distributed.Client, optional
        Dask scheduler address or client.
    force : bool
        Delete an existing sweep's files in ``out`` first.
    progress : bool
        Show a rich progress bar (runs done, failures, time left).
    reports : bool
        Write the summary CSVs and figures (the table is always written).
    on_record : callable, optional
        Called with each record after it is stored (used by tests and tools).
    allow_runner : bool
        Trust a specification *file* that names an unregistered ``sweep.runner`` (code the
        file would import and call); see :func:`telecrane.sweep.spec.register_runner`.

    Returns
    -------
    SweepOutcome
    """
    check_executor(executor, workers, scheduler)  # before anything is written
    if not isinstance(spec, SweepSpec):
        spec = load_spec(spec, allow_runner=allow_runner)
    bases = base_configs(spec)
    tasks = build_tasks(spec, bases)
    check_runs(spec, tasks)  # before the folder is made or bound to the specification
    check_writable(out, "--out")
    with FolderLock(out, "--out"):
        return _run_locked(
            spec, out, bases, tasks, executor, workers, chunk_size, scheduler, force,
            progress, reports, on_record,
        )  # fmt: skip


def _run_locked(
    spec: SweepSpec,
    out: str | Path,
    bases: dict[str, Any],
    tasks: list[Task],
    executor: str,
    workers: int | None,
    chunk_size: int | None,
    scheduler: Any,
    force: bool,
    progress: bool,
    reports: bool,
    on_record: Callable[[dict[str, Any]], None] | None,
) -> SweepOutcome:
    """:func:`run_sweep` once the folder ``out`` is locked: open, resume, run, consolidate."""
    store = SweepStore(out, spec, force=force, bases=bases)
    _write_draws(store, spec)
    records = store.completed()
    ids = {t.run_id for t in tasks}
    stray = sorted(set(records) - ids)
    if stray:
        raise ConfigError(
            f"{store.out}/parts holds runs that are not in this sweep ({stray[:3]}...); the "
            "folder was modified by hand. Use --force to start over."
        )
    records = store.matching(records, tasks)
    todo = [t for t in tasks if t.run_id not in records]
    n_skipped = len(tasks) - len(todo)
    chunk = chunk_size or max(1, len(spec.controllers))
    prog, ptask = _progress(len(tasks), n_skipped, progress)
    failures = sum(r["status"] != "ok" for r in records.values())
    t0 = time.perf_counter()
    n_run = 0
    with prog or _null():
        for rec in iter_results(
            spec.runner,
            todo,
            executor=executor,
            workers=workers,
            chunk_size=chunk,
            scheduler=scheduler,
        ):
            store.write(rec)
            records[rec["run_id"]] = rec
            n_run += 1
            failures += rec["status"] != "ok"
            if prog is not None:
                prog.update(ptask, advance=1, failures=failures)
            if on_record is not None:
                on_record(rec)
            _check_metrics(spec, rec)
    wall = time.perf_counter() - t0
    table, inputs, metrics = consolidate(spec, tasks, records)
    files = {"results.parquet": _write_table(store, table)}
    if reports:
        files.update(write_reports(store.out, table, inputs, metrics))
    return SweepOutcome(
        out=store.out,
        table=table,
        n_total=len(tasks),
        n_skipped=n_skipped,
        n_run=n_run,
        n_failed=int((table["status"] != "ok").sum()),
        inputs=inputs,
        metrics=metrics,
        wall_time=wall,
        files=files,
    )


class _null:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> None:
        return None


def _write_draws(store: SweepStore, spec: SweepSpec) -> None:
    """Write ``draws.parquet``: ``draw, seed`` and the *drawn number* of each quantity.

    The quantity columns hold :meth:`SweepSpec.samples`, i.e. the numbers before the
    quantity's scale is applied: for ``scale = "relative"`` the relative change (``plant.kp =
    0.25`` is +25 %), for ``"factor"`` the factor. ``results.parquet`` (:func:`consolidate`)
    uses the same column names for the *value the run used* (``nominal * (1 + draw)``,
    ``nominal * draw``, in SI units); docs/sweeps.md says so too.
    """
    # Always (re)written: it is derived from the specification, so a truncated or edited
    # copy left by a crash or by hand is replaced rather than trusted.
    df = pd.DataFrame(spec.samples(), columns=spec.input_names)
    df.insert(0, "seed", spec.draw_seeds())
    df.insert(0, "draw", range(spec.draws))
    store.write_bytes("draws.parquet", _parquet_bytes(_arrow_safe(df)))


def consolidate(
    spec: SweepSpec, tasks: list[Task], records: dict[str, dict[str, Any]]
) -> tuple[pd.DataFrame, list[str], list[str]]:
    """Build the tidy table (task order: by draw, then controller) from the run records.

    Returns ``(table, input columns, metric columns)``. Metrics are the specification's list,
    or every numeric output seen in any record, in order of first appearance. The input
    columns (named by path) hold the value each run used, after scaling (in SI units); the
    same names in ``draws.parquet`` hold the drawn numbers before scaling (:func:`_write_draws`).
    """
    if spec.metrics is not None:
        metrics = list(spec.metrics)
    else:
        metrics = []
        for t in tasks:
            rec = records.get(t.run_id)
            if rec is not None:
                for k in rec["outputs"]:
                    if k not in metrics:
                        metrics.append(k)
    inputs = spec.input_names
    rows = []
    for t in tasks:
        rec = records[t.run_id]
        row: dict[str, Any] = {k: rec[k] for k in META_COLUMNS}
        row.update({i: rec["inputs"][i] for i in inputs})
        row.update({m: rec["outputs"].get(m, math.nan) for m in metrics})
        row.update({k: rec[k] for k in STATUS_COLUMNS})
        rows.append(row)
    table = pd.DataFrame(rows, columns=[*META_COLUMNS, *inputs, *metrics, *STATUS_COLUMNS])
    table["draw"] = table["draw"].astype("int64")
    table["seed"] = table["seed"].astype("int64")
    for m in metrics:
        table[m] = table[m].astype(float)
    return _arrow_safe(table), inputs, metrics


def _arrow_safe(df: pd.DataFrame) -> pd.DataFrame:
    """Object columns of mixed types (a ``choice`` of mixed values) become strings."""
    for c in df.columns:
        if df[c].dtype == object:
            types = {type(v) for v in df[c]}
            if len(types) > 1:
                df[c] = df[c].astype(str)
    return df


def _parquet_bytes(df: pd.DataFrame) -> bytes:
    import io

    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    return buf.getvalue()


def _write_table(store: SweepStore, table: pd.DataFrame) -> Path:
    store.write_bytes("results.csv", table.to_csv(index=False).encode())
    return store.write_bytes("results.parquet", _parquet_bytes(table))


def load_table(out: str | Path) -> pd.DataFrame:
    """Read the consolidated ``results.parquet`` of a sweep folder."""
    path = Path(out) / "results.parquet"
    if not path.exists():
        raise FileNotFoundError(
            f"{path} not found: run (or resume) the sweep first with telecrane sweep SPEC --out "
            f"{out}."
        )
    return pd.read_parquet(path)


def write_reports(
    out: str | Path, table: pd.DataFrame, inputs: list[str], metrics: list[str]
) -> dict[str, Path]:
    """Write the summaries (CSV) and figures (``figures/sweep_*.png``) of a result table."""
    out = Path(out)
    files: dict[str, Path] = {}

    def csv(name: str, df: pd.DataFrame) -> None:
        path = out / name
        df.to_csv(path, index=False)
        files[name] = path

    csv("summary.csv", analysis.summary(table, metrics))
    csv("failure_rate.csv", analysis.failure_rates(table))
    sens = analysis.sensitivity(table, inputs, metrics)
    csv("sensitivity.csv", sens)
    csv("worst_cases.csv", analysis.worst_cases(table, metrics, inputs))
    csv("paired.csv", analysis.paired_comparison(table, metrics))
    fig = out / "figures"
    if metrics:
        files["sweep_distributions.png"] = analysis.plot_distributions(
            table, metrics, fig / "sweep_distributions.png"
        )
        files["sweep_worst_cases.png"] = analysis.plot_worst_cases(
            table, metrics, fig / "sweep_worst_cases.png"
        )
    files["sweep_failure_rate.png"] = analysis.plot_failure_rates(
        table, fig / "sweep_failure_rate.png"
    )
    if len(sens) and sens["rho"].notna().any():
        files["sweep_sensitivity.png"] = analysis.plot_sensitivity(
            sens, fig / "sweep_sensitivity.png"
        )
    return files
