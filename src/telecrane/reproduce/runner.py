"""The driver of the reproduction: :func:`reproduce` runs the plan and writes its outputs.

Order of work: check the options and the output folder (nothing is written before), lock the
folder, resolve every scenario, resume the runs an earlier reproduction completed, run the
others on :mod:`telecrane.execution`'s worker processes (each saves its run folder atomically),
then analyse the saved runs (:mod:`telecrane.reproduce.analysis`), draw the figures
(:mod:`telecrane.reproduce.figures`) and write the tables and the report
(:mod:`telecrane.reproduce.narrative`).
"""

from __future__ import annotations

import json
import math
import time
import traceback
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecrane.errors import ConfigError
from telecrane.outdir import FolderLock, atomic_write_text
from telecrane.reproduce.analysis import Analysis, analyse
from telecrane.reproduce.figures import make_figures, write_docs_figure
from telecrane.reproduce.io import (
    OUTCOME_FILE,
    RunOutcome,
    check_output,
    check_resume,
    check_ts,
    json_safe,
    prepare_output,
    reusable_runs,
    write_frame,
    write_summary_csv,
)
from telecrane.reproduce.plan import QUICK_TS, RunSpec, build_plan, resolve_scenario

if TYPE_CHECKING:  # pragma: no cover
    from rich.console import Console

    from telecrane.scenario import Scenario

__all__ = ["ReproduceSummary", "analyse_and_write", "reproduce"]


def _resolvable(plan: Sequence[RunSpec]) -> list[Scenario]:
    """The scenarios of the plan at their own period (those that resolve; see reproduce)."""
    out = []
    for spec in plan:
        try:
            out.append(resolve_scenario(spec))
        except (ConfigError, ValueError, TypeError, ImportError):
            continue
    return out


def _run_worker(run_id: str, scn_dict: dict, run_dir: str, engine: str) -> dict:
    """Simulate one run in a worker process and save it; never raises."""
    t0 = time.perf_counter()
    try:
        from telecrane.config import dump_scenario
        from telecrane.metrics import summary
        from telecrane.scenario import Scenario
        from telecrane.simulation import simulate

        scn = Scenario.from_dict(scn_dict)
        res = simulate(scn, engine=engine)
        m = {k: (None if not math.isfinite(v) else v) for k, v in summary(res).items()}
        outcome = {
            "id": run_id,
            "status": res.status,
            "message": res.message,
            "t_fail": float(res.t_fail),
            "sim_time": float(res.wall_time),
            "wall_time": time.perf_counter() - t0,
        }
        # One atomic commit (SimulationResult.save): after Ctrl-C or a crash the run folder
        # is whole or absent, and a resume reuses it only when whole.
        res.save(
            Path(run_dir),
            extra_files={
                "scenario.toml": lambda path: dump_scenario(
                    scn, path, description=f"telecrane reproduce run {run_id}"
                ),
                "metrics.json": json.dumps(m, indent=2) + "\n",
                OUTCOME_FILE: json.dumps(json_safe(outcome), indent=1) + "\n",
            },
        )
        return outcome
    except Exception as exc:  # a failed run is reported and does not stop the others
        tb = traceback.format_exc(limit=6)
        return {
            "id": run_id,
            "status": "error",
            "message": f"{type(exc).__name__}: {exc}\n{tb}",
            "wall_time": time.perf_counter() - t0,
        }


def _execute(
    jobs: Sequence[tuple[RunSpec, dict]],
    runs_dir: Path,
    workers: int,
    engine: str,
    progress: bool,
    console: Console | None,
) -> dict[str, RunOutcome]:
    """Run ``jobs`` (spec, scenario dictionary) into ``runs_dir``; the outcome of each.

    ``workers`` processes of :func:`telecrane.execution.run_calls` (1: in this process). A run
    that fails is an ``error`` outcome; the others go on.
    """
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TaskID,
        TextColumn,
        TimeElapsedColumn,
    )

    from telecrane.execution import run_calls

    outcomes: dict[str, RunOutcome] = {}
    prog = Progress(
        SpinnerColumn(),
        TextColumn("{task.description}", justify="left"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
        disable=not progress,
        transient=False,
    )

    def record(spec: RunSpec, r: Mapping[str, Any]) -> None:
        oc = RunOutcome.from_record(spec.id, r)
        outcomes[spec.id] = oc
        mark = {"ok": "[green]ok[/]", "diverged": "[yellow]diverged[/]"}.get(
            oc.status, "[red]error[/]"
        )
        extra = ""
        if oc.status == "diverged":
            extra = f" at t = {oc.t_fail:.2f} s"
        elif oc.status == "error":
            extra = ": " + oc.message.splitlines()[0]
        if progress:
            prog.console.print(f"  {spec.id:<24} {mark}{extra}  ({oc.wall_time:.1f} s)")

    with prog:
        overall = prog.add_task("[bold]all runs", total=len(jobs))
        if workers <= 1:
            for spec, d in jobs:
                task = prog.add_task(spec.id, total=1)
                r = _run_worker(spec.id, d, str(runs_dir / spec.id), engine)
                prog.update(task, completed=1, visible=False)
                record(spec, r)
                prog.advance(overall)
            return outcomes
        calls = [(spec.id, d, str(runs_dir / spec.id), engine) for spec, d in jobs]
        bars: dict[int, TaskID] = {}
        # Workers ignore SIGINT: Ctrl-C stops the pool here, once (no worker tracebacks).
        for event, i, r in run_calls(_run_worker, calls, workers):
            spec = jobs[i][0]
            if event == "start":
                # The compiled simulation is one call without intermediate reports, so a
                # run's bar pulses while it runs and fills when it ends.
                bars[i] = prog.add_task(spec.id, total=None)
                continue
            prog.update(bars[i], total=1, completed=1, visible=False)
            record(spec, {"id": spec.id, **(r or {})})
            prog.advance(overall)
    return outcomes


@dataclass
class ReproduceSummary:
    """What :func:`reproduce` did: the outcomes, the files and the wall time."""

    out: Path
    outcomes: dict[str, RunOutcome]
    files: list[Path] = field(default_factory=list)
    wall_time: float = float("nan")
    quick: bool = False
    timings: dict[str, float] = field(default_factory=dict)
    resumed: int = 0
    """Runs found complete in the folder and reused (not run again)."""

    @property
    def n_failed(self) -> int:
        """Runs that raised an error (diverged runs are results, not failures)."""
        return sum(o.status == "error" for o in self.outcomes.values())


def reproduce(
    out: str | Path = "results",
    quick: bool = False,
    force: bool = False,
    workers: int | None = None,
    progress: bool = True,
    engine: str = "compiled",
    docs_figures: str | Path | None = None,
    Ts: float | None = None,
    console: Console | None = None,
    groups: Sequence[str] | None = None,
) -> ReproduceSummary:
    """Run the reproduction and write figures, tables and the report to ``out``.

    Parameters
    ----------
    out : path
        Output folder (created; an existing non-empty one needs ``force``, see
        :func:`prepare_output`).
    quick : bool
        Coarser controller period (:data:`QUICK_TS`) for a first look; same runs and files.
    workers : int, optional
        Parallel processes (default: the number of cores); 1 runs in this process.
    progress : bool
        Show rich progress bars and the summary table.
    engine : {"compiled", "numpy"}
        Simulation engine (``numpy`` is the slow reference).
    docs_figures : path, optional
        Also write ``luff_orders.png`` (Fig. 3 equivalent) there, for the README.
    Ts : float, optional
        Controller period for every run (overrides ``quick``'s).
    groups : sequence of str, optional
        Only these groups of :func:`build_plan` (``main`` is always included; the tables
        need it).
    """
    from rich.console import Console

    t_start = time.perf_counter()
    console = console or Console(stderr=True)
    if engine not in ("compiled", "numpy"):
        raise ConfigError(f"reproduce: engine must be 'compiled' or 'numpy', got {engine!r}")
    if Ts is None and quick:
        Ts = QUICK_TS
    from telecrane.execution import check_workers, default_workers

    workers = default_workers() if workers is None else check_workers(workers)
    plan = build_plan()
    valid_groups = sorted({s.group for s in plan})
    if groups is not None:
        bad = [g for g in groups if g not in valid_groups]
        if bad:
            raise ConfigError(f"reproduce: unknown group(s) {bad}; valid: {valid_groups}")
        plan = [s for s in plan if s.group == "main" or s.group in groups]
    check_ts(Ts, _resolvable(plan))  # before anything is written
    check_output(Path(out))  # before the lock file is made in it
    with FolderLock(out, "--out"):
        return _reproduce_locked(
            out, plan, quick, force, workers, progress, engine, docs_figures, Ts, console,
            t_start,
        )  # fmt: skip


def _reproduce_locked(
    out: str | Path,
    plan: list[RunSpec],
    quick: bool,
    force: bool,
    workers: int,
    progress: bool,
    engine: str,
    docs_figures: str | Path | None,
    Ts: float | None,
    console: Console,
    t_start: float,
) -> ReproduceSummary:
    """:func:`reproduce` once ``out`` is locked: prepare, resume, run, analyse, write."""
    from telecrane.provenance import provenance

    out_dir = prepare_output(out, force)
    runs_dir = out_dir / "runs"
    runs_dir.mkdir(exist_ok=True)

    # Resolve every scenario first: a bad run specification is reported, not fatal.
    jobs, outcomes = [], {}
    for spec in plan:
        try:
            jobs.append((spec, resolve_scenario(spec, Ts).to_dict()))
        except (ConfigError, ValueError, TypeError, ImportError) as exc:
            outcomes[spec.id] = RunOutcome(spec.id, "error", f"{type(exc).__name__}: {exc}")
    config = {
        "quick": quick,
        "Ts": Ts,
        "engine": engine,
        "workers": workers,
        "runs": [{**asdict(s), "scenario": d} for s, d in jobs],
        "unresolved": {k: v.message for k, v in outcomes.items()},
        "provenance": provenance(),
    }
    done = _resume(out_dir, runs_dir, config, jobs)
    outcomes.update(done)
    todo = [(s, d) for s, d in jobs if s.id not in done]
    atomic_write_text(out_dir / "reproduce.json", json.dumps(json_safe(config), indent=1) + "\n")
    if progress:
        console.print(
            f"[bold]telecrane reproduce[/]: {len(todo)} runs on {workers} process(es), "
            f"Ts = {Ts if Ts is not None else 'scenario default (1 ms)'}"
            f"{' (quick)' if quick else ''} -> {out_dir}"
            + (f" ({len(done)} complete runs resumed)" if done else "")
        )
    timings: dict[str, float] = {"resolve": time.perf_counter() - t_start}
    t0 = time.perf_counter()
    outcomes.update(_execute(todo, runs_dir, workers, engine, progress, console))
    timings["runs"] = time.perf_counter() - t0

    files = analyse_and_write(
        out_dir,
        plan,
        outcomes,
        quick=quick,
        Ts=Ts,
        docs_figures=docs_figures,
        console=console if progress else None,
        workers=workers,
        timings=timings,
    )
    summary = ReproduceSummary(out_dir, outcomes, files, time.perf_counter() - t_start, quick)
    summary.timings = dict(timings, total=summary.wall_time)
    config["timings_s"] = summary.timings
    summary.resumed = len(done)
    atomic_write_text(out_dir / "reproduce.json", json.dumps(json_safe(config), indent=1) + "\n")
    write_summary_csv(out_dir / "summary.csv", plan, outcomes)
    if progress:
        _print_summary(console, plan, outcomes, summary)
    return summary


def _resume(
    out_dir: Path, runs_dir: Path, config: dict, jobs: Sequence[tuple[RunSpec, dict]]
) -> dict[str, RunOutcome]:
    """The outcomes of the runs an earlier reproduction in ``out_dir`` completed (resume).

    Refused, naming the changed settings, when ``reproduce.json`` records other settings
    (:func:`telecrane.reproduce.io.check_resume`); runs whose saved scenario differs from this
    one's are redone (:func:`telecrane.reproduce.io.reusable_runs`).
    """
    check_resume(out_dir, config)
    found = reusable_runs(runs_dir, jobs)
    return {rid: RunOutcome.from_record(rid, r) for rid, r in found.items()}


def _print_summary(
    console: Console,
    plan: Sequence[RunSpec],
    outcomes: Mapping[str, RunOutcome],
    summary: ReproduceSummary,
) -> None:
    from rich.table import Table

    t = Table(title="telecrane reproduce: runs", show_lines=False)
    for col in ("run", "group", "status", "wall [s]", "note"):
        t.add_column(col)
    for s in plan:
        o = outcomes.get(s.id)
        if o is None:
            continue
        colour = {"ok": "green", "diverged": "yellow"}.get(o.status, "red")
        note = ""
        if o.status == "diverged":
            note = f"t_fail = {o.t_fail:.2f} s"
        elif o.status == "error":
            note = o.message.splitlines()[0][:70]
        t.add_row(s.id, s.group, f"[{colour}]{o.status}[/]", f"{o.wall_time:.1f}", note)
    console.print(t)
    console.print(
        f"{len(outcomes)} runs, {summary.n_failed} errors, "
        f"{sum(o.status == 'diverged' for o in outcomes.values())} diverged; "
        f"{summary.wall_time:.1f} s in all ("
        + ", ".join(f"{k} {v:.1f} s" for k, v in summary.timings.items() if k != "total")
        + f"). Report: {summary.out / 'report.md'}"
    )


def analyse_and_write(
    out_dir: Path,
    plan: Sequence[RunSpec],
    outcomes: Mapping[str, RunOutcome],
    quick: bool = False,
    Ts: float | None = None,
    docs_figures: str | Path | None = None,
    console: Console | None = None,
    workers: int = 1,
    timings: dict[str, float] | None = None,
) -> list[Path]:
    """Analyse the saved runs and write tables, figures and the report; return the files.

    ``timings`` (if given) receives the wall time of the phases ``analysis``, ``figures``
    and ``report`` in s.
    """
    from telecrane.animation import report_animation

    timings = {} if timings is None else timings
    if console is not None:
        console.print("analysing the saved runs, drawing figures, writing the report ...")
    t0 = time.perf_counter()
    an = analyse(out_dir, plan, outcomes, quick=quick, Ts=Ts)
    timings["analysis"] = time.perf_counter() - t0
    tdir = out_dir / "tables"
    tdir.mkdir(exist_ok=True)
    fdir = out_dir / "figures"
    t0 = time.perf_counter()
    make_figures(an, fdir, workers=workers)
    report_animation(an, fdir)  # a small GIF of the NFOC alpha = 0.9 wind + faults run
    timings["figures"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files = _write_tables(an, tdir, plan, outcomes) + _write_report(an, out_dir, tdir)
    for _, _, png, svg in an.figures:
        files += [p for p in (png, svg) if p is not None]  # the animation has no SVG
    timings["report"] = time.perf_counter() - t0
    if docs_figures is not None:
        p = write_docs_figure(an, docs_figures)
        if p is not None:
            files.append(p)
    return files


def _write_tables(
    an: Analysis, tdir: Path, plan: Sequence[RunSpec], outcomes: Mapping[str, RunOutcome]
) -> list[Path]:
    """``tables/*.csv``: Tables 3-4 in long form, the numbers of the explanations, every metric."""
    import pandas as pd

    from telecrane.metrics import summary as metric_summary

    files: list[Path] = []
    files += write_frame(an.table3, tdir / "table3")
    files += write_frame(an.table4, tdir / "table4")
    for name, rows in (
        ("closed_form", [{k: v for k, v in r.items() if k != "_pred"} for r in an.closed_form]),
        ("literal_readings", an.literal),
        ("sensitivity", an.sensitivity),
        ("estimator", an.estimator),
        ("fault_readings", an.faults),
        ("wind", an.wind),
        ("swing", an.swing),
    ):
        files += write_frame(pd.DataFrame(rows), tdir / name)
    # Every run's metrics as the metrics module computes them from the saved series.
    run_rows = []
    for spec in plan:
        res = an.results.get(spec.id)
        row = {
            "id": spec.id,
            "group": spec.group,
            "status": outcomes[spec.id].status if spec.id in outcomes else "missing",
        }
        if res is not None:
            row.update(metric_summary(res))
        run_rows.append(row)
    files += write_frame(pd.DataFrame(run_rows), tdir / "run_metrics")
    return files


def _write_report(an: Analysis, out_dir: Path, tdir: Path) -> list[Path]:
    """``tables/table{3,4}.md``, ``report.md`` and the self-contained ``report.html``."""
    from telecrane.report import render_html, render_markdown
    from telecrane.reproduce.narrative import comparison_blocks, paper_report

    files: list[Path] = []
    blocks = paper_report(an)
    for tab in (3, 4):
        md = render_markdown(comparison_blocks(an, tab), tdir)
        p = tdir / f"table{tab}.md"
        p.write_text(md, encoding="utf-8")
        files.append(p)
    md_path = out_dir / "report.md"
    atomic_write_text(md_path, render_markdown(blocks, out_dir))
    html_path = out_dir / "report.html"
    atomic_write_text(
        html_path,
        render_html(blocks, "telecrane: reproduction of Tuan & Duong (2022), Section 4"),
    )
    return [*files, md_path, html_path]
