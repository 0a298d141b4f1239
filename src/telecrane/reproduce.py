"""``telecrane reproduce``: the paper's Section 4, end to end.

What it runs (:func:`build_plan`), each case on the Section 4.1 scenario:

* ``main``: NFOC at alpha = 1, 0.95, 0.9; the extended SMC (60); the PID (59) as printed and
  our stabilised PID; each nominal (``none``), with the wind pulse (``wind``, 20-25 s) and with
  wind and faults (``wf``, onsets 25, 30, 32 s). The triples give the paired runs of Aw and Af.
* ``sensitivity``: Section 4.3 at alpha = 0.95 with wind and faults, case 1 (mp +100 %,
  bp -20 %, bl +10 %, be -10 %) and case 2 (mp -50 %, bp +20 %, bl -20 %, be +5 %): the paper's
  pairs ``mp = [100 -50] %, bp = [-20 20] %, ...`` read column-wise.
* ``estimator``: the NFOC with wind and faults without its estimator (Lhat = 0), to measure
  what the network contributes (spec section 5).
* ``literal``: the paper's literal readings, one at a time, against our resolution: printed b2,
  phi_d = 2a/Rh, the 80 % luff fault, literal (43) without the model term, the printed SMC sign
  (+K sgn s), the printed spring references, and a Caputo outer operator.

What it writes (to ``out``): ``runs/<id>/`` (time series CSV + Parquet, ``scenario.json``,
``scenario.toml``, ``metrics.json``), ``figures/`` (PNG + SVG), ``tables/`` (CSV + Markdown),
``report.md`` and ``report.html`` (figures embedded), ``summary.csv`` (one row per run) and
``reproduce.json`` (the resolved configuration of the reproduction itself).

Every number of the tables is computed here from the *saved* time series with
:mod:`telecrane.metrics`; every sentence of the report that states a number takes it from these
computations. Nothing is tuned to the paper's values.

Mp, ts and ess are measured on the undisturbed runs (``none``); Aw and Af on the pairs
(``wind`` - ``none``, t >= 20 s) and (``wf`` - ``wind``, t >= 25 s).
"""

from __future__ import annotations

import csv
import json
import math
import os
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from telecrane._reproduce_io import (
    OUTCOME_FILE,
    check_ts,
    reusable_runs,
    run_pool,
    settings_changes,
)
from telecrane.errors import ConfigError
from telecrane.outdir import FolderLock, atomic_write_text

__all__ = [
    "MARKER",
    "RunOutcome",
    "RunSpec",
    "build_plan",
    "closed_form_channel",
    "prepare_output",
    "reproduce",
    "resolve_scenario",
]

#: File that marks a folder as written by ``telecrane reproduce`` (``--force`` only deletes such).
MARKER = ".telecrane-reproduce"
#: Controller period of ``--quick`` (the full run uses the scenario's 1 ms).
QUICK_TS = 1e-2

OUTPUTS = ("psi", "q", "s", "theta")
_IDX = {"phi": 0, "psi": 1, "q": 2, "s": 3, "theta": 4}
_DEG = 180.0 / math.pi

#: Section 4.3's two cases (relative changes of the true plant).
SENSITIVITY_CASES: dict[str, dict[str, float]] = {
    "case1": {"mp": 1.0, "bp": -0.2, "bl": 0.1, "be": -0.1},
    "case2": {"mp": -0.5, "bp": 0.2, "bl": -0.2, "be": 0.05},
}
_DIST_TAG = {"none": "none", "wind": "wind", "wind+faults": "wf"}


@dataclass(frozen=True)
class RunSpec:
    """One run of the reproduction.

    Attributes
    ----------
    id : str
        Folder name under ``runs/`` and key of every table.
    group : str
        ``"main"``, ``"sensitivity"``, ``"estimator"`` or ``"literal"``.
    title : str
        Human-readable label for figures and tables.
    controller, alpha, disturbance, uncertainty
        Arguments of :func:`telecrane.scenario.paper_scenario`.
    overrides : tuple of (dotted key, value)
        Changes to the resolved ``Scenario.to_dict()`` (validated strictly).
    reference : str or None
        Id of the run this one is compared with (literal readings, sensitivity, ablation).
    """

    id: str
    group: str
    title: str
    controller: str
    alpha: float | None
    disturbance: str
    uncertainty: tuple[tuple[str, float], ...] = ()
    overrides: tuple[tuple[str, Any], ...] = ()
    reference: str | None = None


def _main_id(ctrl: str, alpha: float | None, dist: str) -> str:
    a = "" if alpha is None else f"-a{alpha:g}"
    return f"{ctrl}{a}-{_DIST_TAG[dist]}"


def build_plan() -> list[RunSpec]:
    """The list of runs of the reproduction (see the module docstring)."""
    plan: list[RunSpec] = []
    dists = ("none", "wind", "wind+faults")
    for alpha in (1.0, 0.95, 0.9):
        for d in dists:
            plan.append(
                RunSpec(
                    _main_id("nfoc", alpha, d),
                    "main",
                    f"NFOC alpha = {alpha:g}, {d}",
                    "nfoc",
                    alpha,
                    d,
                )
            )
    for ctrl, title in (
        ("smc", "SMC (60)"),
        ("pid", "PID (59) as printed"),
        ("pid-stabilised", "stabilised PID (ours)"),
    ):
        for d in dists:
            plan.append(RunSpec(_main_id(ctrl, None, d), "main", f"{title}, {d}", ctrl, None, d))
    ref095 = _main_id("nfoc", 0.95, "wind+faults")
    for case, unc in SENSITIVITY_CASES.items():
        desc = ", ".join(f"{k} {100 * v:+g} %" for k, v in unc.items())
        plan.append(
            RunSpec(
                f"sens-{case}",
                "sensitivity",
                f"NFOC alpha = 0.95, wf, {case}: {desc}",
                "nfoc",
                0.95,
                "wind+faults",
                tuple(unc.items()),
                reference=ref095,
            )
        )
    for alpha in (1.0, 0.95):
        plan.append(
            RunSpec(
                f"noest-a{alpha:g}-wf",
                "estimator",
                f"NFOC alpha = {alpha:g}, wf, without estimator (Lhat = 0)",
                "nfoc",
                alpha,
                "wind+faults",
                overrides=(("controller.use_estimator", False),),
                reference=_main_id("nfoc", alpha, "wind+faults"),
            )
        )
    n1 = _main_id("nfoc", 1.0, "none")
    lit = [
        (
            "lit-b2-printed",
            "printed b2 (2 mt + mp) q [item 1]",
            "nfoc",
            1.0,
            "none",
            (("model_options.b2_corrected", False),),
            n1,
        ),
        (
            "lit-phid-paper-nfoc",
            "phi_d = 2a/Rh, NFOC [item 5]",
            "nfoc",
            1.0,
            "none",
            (("phi_d_mode", "paper"),),
            n1,
        ),
        (
            "lit-phid-paper-smc",
            "phi_d = 2a/Rh, SMC [item 5]",
            "smc",
            None,
            "none",
            (("phi_d_mode", "paper"),),
            _main_id("smc", None, "none"),
        ),
        (
            "lit-eff80-nfoc",
            "80 % luff-efficiency fault, NFOC [item 8]",
            "nfoc",
            1.0,
            "wind+faults",
            (("faults.luff_fault_mode", "efficiency80"),),
            _main_id("nfoc", 1.0, "wind+faults"),
        ),
        (
            "lit-eff80-smc",
            "80 % luff-efficiency fault, SMC [item 8]",
            "smc",
            None,
            "wind+faults",
            (("faults.luff_fault_mode", "efficiency80"),),
            _main_id("smc", None, "wind+faults"),
        ),
        (
            "lit-eq43",
            "literal (43), no model term [item 18]",
            "nfoc",
            1.0,
            "none",
            (("controller.use_model", False),),
            n1,
        ),
        (
            "lit-smc-plus",
            "SMC with +K sgn s as printed [item 22]",
            "smc",
            None,
            "none",
            (("controller.sign", "+"),),
            _main_id("smc", None, "none"),
        ),
        (
            "lit-springref",
            "printed spring references [items 3-4]",
            "nfoc",
            1.0,
            "none",
            (("model_options.spring_ref", "nominal"),),
            n1,
        ),
        (
            "lit-caputo-outer",
            "Caputo outer D^{2(1-alpha)}, alpha = 0.9 [item 17]",
            "nfoc",
            0.9,
            "none",
            (("controller.outer", "caputo"),),
            _main_id("nfoc", 0.9, "none"),
        ),
    ]
    for rid, title, ctrl, alpha, d, ov, ref in lit:
        plan.append(RunSpec(rid, "literal", title, ctrl, alpha, d, overrides=ov, reference=ref))
    return plan


def resolve_scenario(spec: RunSpec, Ts: float | None = None):
    """The resolved :class:`~telecrane.scenario.Scenario` of one run (strictly validated)."""
    from telecrane.config import merge_overrides
    from telecrane.scenario import Scenario, paper_scenario

    kw: dict[str, Any] = {}
    if spec.alpha is not None:
        kw["alpha"] = spec.alpha
    scn = paper_scenario(
        controller=spec.controller,
        disturbance=spec.disturbance,
        uncertainty=dict(spec.uncertainty) or None,
        name=spec.id,
        **kw,
    )
    d = scn.to_dict()
    ov = dict(spec.overrides)
    if Ts is not None:
        ov["Ts"] = float(Ts)
    if ov:
        d = merge_overrides(d, ov, source=f"run {spec.id}")
    return Scenario.from_dict(d)


# --------------------------------------------------------------------------------------------
# Output folder
# --------------------------------------------------------------------------------------------
def prepare_output(out: str | Path, force: bool) -> Path:
    """Create the output folder; never mix with unrelated files.

    An existing non-empty folder without the :data:`MARKER` of an earlier reproduction is
    always refused (so a mistyped path never deletes unrelated files, and ``--force`` is not
    suggested where it would not help). One with the marker is kept for a resume (its
    complete runs are reused, see :func:`reproduce`) without ``force``, and emptied with it
    (all but the lock file of :class:`telecrane.outdir.FolderLock`, which the caller holds).
    """
    from telecrane.outdir import remove_contents

    p = Path(out)
    if _check_output(p) and force:
        remove_contents(p)
    p.mkdir(parents=True, exist_ok=True)
    (p / MARKER).write_text(json.dumps({"written_by": "telecrane reproduce"}) + "\n")
    return p


def _check_output(p: Path) -> bool:
    """Refuse a file or a foreign non-empty folder; True if ``p`` holds a reproduction."""
    from telecrane.outdir import check_writable, is_empty

    if p.exists() and not p.is_dir():
        raise FileExistsError(f"{p} exists and is not a folder; choose another --out")
    check_writable(p, "--out")
    if is_empty(p):
        return False
    # The marker is checked first: --force is only suggested where it would work.
    if not (p / MARKER).exists():
        raise FileExistsError(
            f"{p} is not empty and was not written by telecrane reproduce (no {MARKER} "
            "file): it holds other files, which are never replaced (not even with --force). "
            "Choose another --out (a new or empty folder)"
        )
    return True


def _resolvable(plan: Sequence[RunSpec]) -> list:
    """The scenarios of the plan at their own period (those that resolve; see reproduce)."""
    out = []
    for spec in plan:
        try:
            out.append(resolve_scenario(spec))
        except (ConfigError, ValueError, TypeError, ImportError):
            continue
    return out


# --------------------------------------------------------------------------------------------
# Execution
# --------------------------------------------------------------------------------------------
@dataclass
class RunOutcome:
    """What happened to one run (``status``: ``ok``, ``diverged`` or ``error``)."""

    id: str
    status: str
    message: str
    t_fail: float = float("nan")
    wall_time: float = float("nan")
    sim_time: float = float("nan")


def _run_worker(run_id: str, scn_dict: dict, run_dir: str, engine: str) -> dict:
    """Simulate one run in a worker process and save it; never raises."""
    t0 = time.perf_counter()
    try:
        from telecrane.config import dump_scenario
        from telecrane.metrics import summary
        from telecrane.scenario import Scenario
        from telecrane.simulate import simulate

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
                OUTCOME_FILE: json.dumps(_json_safe(outcome), indent=1) + "\n",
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
    console: Any,
) -> dict[str, RunOutcome]:
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
    )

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

    def record(spec: RunSpec, r: dict) -> None:
        oc = RunOutcome(
            id=spec.id,
            status=r["status"],
            message=r.get("message", ""),
            t_fail=float(r.get("t_fail", float("nan"))),
            wall_time=float(r.get("wall_time", float("nan"))),
            sim_time=float(r.get("sim_time", float("nan"))),
        )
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
        bars: dict[int, Any] = {}
        # Workers ignore SIGINT: Ctrl-C stops the pool here, once (no worker tracebacks).
        for event, i, r in run_pool(_run_worker, calls, workers):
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


# --------------------------------------------------------------------------------------------
# Closed-form prediction (spec section 4)
# --------------------------------------------------------------------------------------------
def _ml(z: np.ndarray, a: float) -> np.ndarray:
    """Mittag-Leffler E_a(z) (telecrane.fractional when available, else pymittagleffler)."""
    fn = None
    try:
        from telecrane import fractional

        fn = getattr(fractional, "mittag_leffler", None)
        if fn is not None and not callable(fn):  # the submodule, not the function
            fn = getattr(fn, "mittag_leffler", None)
    except ImportError:  # pragma: no cover - part of the package
        fn = None
    if fn is None or not callable(fn):
        from pymittagleffler import mittag_leffler as fn
    return np.real(np.asarray(fn(np.asarray(z, dtype=float), a, 1.0), dtype=complex))


def _gl_linear(alpha: float, lam: float, y0: float, f: np.ndarray, h: float) -> np.ndarray:
    """Solve Caputo D^alpha y + lam y = f(t), y(0) = y0, by implicit Grünwald-Letnikov.

    First order in h; alpha = 1 is backward Euler. ``f`` is sampled at ``t_k = k h``. The
    O(n^2) history sum runs in a compiled kernel (:func:`_gl_linear_nb`); this function is
    the readable entry point.
    """
    n = f.size
    w = np.empty(n)
    w[0] = 1.0
    for j in range(1, n):
        w[j] = w[j - 1] * (1.0 - (alpha + 1.0) / j)
    z = np.zeros(n)
    _gl_linear_nb(
        w,
        np.ascontiguousarray(f, dtype=np.float64),
        float(lam),
        float(y0),
        float(h) ** -float(alpha),
        z,
    )
    return z + y0


def _gl_linear_nb(w, f, lam, y0, ha, z):  # replaced by the compiled kernel below
    n = f.size
    for k in range(1, n):
        hist = 0.0
        for j in range(1, k + 1):
            hist += w[j] * z[k - j]
        z[k] = (f[k] - lam * y0 - ha * hist) / (ha + lam)


_gl_linear_py = _gl_linear_nb
try:
    import numba as _numba

    _gl_linear_nb = _numba.njit(cache=True)(_gl_linear_py)
except ImportError:  # pragma: no cover - numba is a dependency
    pass


def closed_form_channel(
    alpha: float, lam: float, eta: float, ea0: float, e0: float, t_end: float, h: float = 5e-3
) -> dict[str, np.ndarray]:
    """Closed-form prediction of one actuated channel under exact model cancellation.

    The sliding variable obeys ``D^alpha e + lam e = -eta sgn(e)`` (spec section 4); while
    ``e`` keeps its sign ``e(t) = e0 E_a(-lam t^a) + (eta/lam)(E_a(-lam t^a) - 1) sgn(e0)``,
    and it is taken as 0 (the sliding regime) from its first zero on. The tracking error then
    follows ``D^alpha ea + lam ea = e(t) - rho eu`` with ``rho eu`` neglected (exactly zero for
    the extension channel, which has no rho coupling); it is solved by implicit
    Grünwald-Letnikov at steps ``h`` and ``h/2`` and Richardson-extrapolated (first-order
    scheme), the two estimates' difference is returned as the error estimate.

    Returns
    -------
    dict with ``t``, ``e`` and ``ea`` (arrays on the grid of step ``h/2``), ``ea_err`` (the
    Richardson error estimate at the last sample) and ``t_reach`` (first zero of ``e``, s).
    """
    out = {}
    sols = []
    for hh in (h, h / 2):
        t = np.arange(0.0, t_end + 0.5 * hh, hh)
        E = _ml(-lam * t**alpha, alpha)
        sg = math.copysign(1.0, e0) if e0 != 0 else 0.0
        e = e0 * E + (eta / lam) * (E - 1.0) * sg
        crossed = np.flatnonzero(np.sign(e) != sg)
        t_reach = float(t[crossed[0]]) if crossed.size else math.inf
        if crossed.size:
            e[crossed[0] :] = 0.0
        sols.append((t, e, _gl_linear(alpha, lam, ea0, e, hh), t_reach))
    (t1, _, ea1, _), (t2, e2, ea2, t_reach) = sols
    ea_coarse_on_fine = np.interp(t2, t1, ea1)
    ea = 2.0 * ea2 - ea_coarse_on_fine
    out.update(t=t2, e=e2, ea=ea, ea_err=abs(ea2[-1] - ea1[-1]), t_reach=t_reach)
    return out


# --------------------------------------------------------------------------------------------
# The reproduction
# --------------------------------------------------------------------------------------------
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
    console: Any = None,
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
    if workers is None:
        workers = max(1, os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"reproduce: workers must be an integer >= 1, got {workers!r}")
    plan = build_plan()
    valid_groups = sorted({s.group for s in plan})
    if groups is not None:
        bad = [g for g in groups if g not in valid_groups]
        if bad:
            raise ConfigError(f"reproduce: unknown group(s) {bad}; valid: {valid_groups}")
        plan = [s for s in plan if s.group == "main" or s.group in groups]
    check_ts(Ts, _resolvable(plan))  # before anything is written
    _check_output(Path(out))  # before the lock file is made in it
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
    console: Any,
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
    atomic_write_text(out_dir / "reproduce.json", json.dumps(_json_safe(config), indent=1) + "\n")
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
    atomic_write_text(out_dir / "reproduce.json", json.dumps(_json_safe(config), indent=1) + "\n")
    _write_summary_csv(out_dir / "summary.csv", plan, outcomes)
    if progress:
        _print_summary(console, plan, outcomes, summary)
    return summary


def _resume(
    out_dir: Path, runs_dir: Path, config: dict, jobs: Sequence[tuple[RunSpec, dict]]
) -> dict[str, RunOutcome]:
    """The outcomes of the runs an earlier reproduction in ``out_dir`` completed (resume).

    Refused, naming the changed settings, when ``reproduce.json`` records other settings
    (``--ts``, ``--quick``, ``--engine``, another run list); runs whose saved scenario differs
    from this one's are redone (:func:`telecrane._reproduce_io.reusable_runs`).
    """
    path = out_dir / "reproduce.json"
    if path.exists():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (ValueError, OSError):
            old = {}  # written atomically, so only a hand can break it: reuse no settings
        changes = settings_changes(old, _json_safe(config)) if isinstance(old, dict) else []
        if changes:
            raise ConfigError(
                f"{out_dir} holds a reproduction with other settings ({'; '.join(changes)}); "
                "re-run with --force to replace it, or choose another --out"
            )
    found = reusable_runs(runs_dir, jobs)
    return {
        rid: RunOutcome(
            id=rid,
            status=r["status"],
            message=r.get("message", ""),
            t_fail=float("nan") if r.get("t_fail") is None else float(r["t_fail"]),
            wall_time=float(r.get("wall_time") or float("nan")),
            sim_time=float(r.get("sim_time") or float("nan")),
        )
        for rid, r in found.items()
    }


def _json_safe(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {str(k): _json_safe(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_json_safe(x) for x in v]
    return v


def _write_summary_csv(path: Path, plan: Sequence[RunSpec], outcomes: Mapping[str, RunOutcome]):
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["id", "group", "title", "status", "t_fail", "wall_time_s", "sim_time_s", "message"]
        )
        for s in plan:
            o = outcomes.get(s.id)
            if o is None:
                continue
            w.writerow(
                [
                    s.id,
                    s.group,
                    s.title,
                    o.status,
                    o.t_fail,
                    f"{o.wall_time:.3f}",
                    f"{o.sim_time:.3f}",
                    o.message.splitlines()[0] if o.message else "",
                ]
            )


def _print_summary(console: Any, plan, outcomes, summary: ReproduceSummary) -> None:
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


#: Type of a callable that maps a run id to its loaded result (or None).
Loader = Callable[[str], Any]


# --------------------------------------------------------------------------------------------
# Analysis: every number of the tables and the report, from the saved time series
# --------------------------------------------------------------------------------------------
def metric_unit(metric: str, output: str) -> str:
    """Unit of a Table 3/4 cell (spec section 6)."""
    if metric == "Mp":
        return "deg" if output == "theta" else "%"
    if metric == "ts":
        return "s"
    return "deg" if output in ("psi", "theta") else "m"


def _scn(res: Any) -> dict:
    return res.scenario if isinstance(getattr(res, "scenario", None), dict) else {}


def _wind_on(res: Any) -> float:
    w = _scn(res).get("wind")
    return float(w["t_on"]) if isinstance(w, dict) and "t_on" in w else 20.0


def _fault_on(res: Any) -> float:
    f = _scn(res).get("faults")
    if isinstance(f, dict) and isinstance(f.get("t_on"), list):
        vals = [float(v) for v in f["t_on"] if v is not None]
        if vals:
            return min(vals)
    return 25.0


def _usable(res: Any) -> bool:
    return res is not None and res.status == "ok" and res.n >= 2


def _why(res: Any, run_id: str) -> str:
    if res is None:
        return f"run {run_id} missing (failed)"
    if res.status != "ok":
        return f"run {run_id} diverged at t = {res.t_fail:.2f} s"
    return ""


def block_metrics(results: Mapping[str, Any], ctrl: str, alpha: float | None) -> dict:
    """Mp, ts, ess (undisturbed run) and Aw, Af (paired runs) of one controller.

    Returns ``{(metric, output): (value, note)}``; the value is NaN (with a note saying why)
    when a run it needs diverged or is missing.
    """
    from telecrane.metrics import disturbance_deviation, output_metrics

    ids = {d: _main_id(ctrl, alpha, d) for d in ("none", "wind", "wind+faults")}
    r0, rw, rf = (results.get(ids[d]) for d in ("none", "wind", "wind+faults"))
    out: dict[tuple[str, str], tuple[float, str]] = {}
    if _usable(r0):
        om = output_metrics(r0)
        for o in OUTPUTS:
            for m in ("Mp", "ts", "ess"):
                out[(m, o)] = (float(om.loc[m, o]), "")
    else:
        for o in OUTPUTS:
            for m in ("Mp", "ts", "ess"):
                out[(m, o)] = (math.nan, _why(r0, ids["none"]))
    for label, a, b, t_from in (
        ("Aw", rw, r0, _wind_on(rw) if rw is not None else 20.0),
        ("Af", rf, rw, _fault_on(rf) if rf is not None else 25.0),
    ):
        if _usable(a) and _usable(b):
            dev = disturbance_deviation(a, b, t_from, label)
            for o in OUTPUTS:
                out[(label, o)] = (float(dev[o]), "")
        else:
            note = "; ".join(
                n
                for n in (
                    _why(a, ids["wind" if label == "Aw" else "wind+faults"]),
                    _why(b, ids["none" if label == "Aw" else "wind"]),
                )
                if n
            )
            for o in OUTPUTS:
                out[(label, o)] = (math.nan, note)
    return out


#: The blocks of Tables 3 and 4: (table, block label, controller, alpha, paper block).
TABLE_BLOCKS: tuple[tuple[int, str, str, float | None, tuple[str, float | None]], ...] = (
    (3, "FO = 1", "nfoc", 1.0, ("nfoc", 1.0)),
    (3, "FO = 0.95", "nfoc", 0.95, ("nfoc", 0.95)),
    (3, "FO = 0.9", "nfoc", 0.9, ("nfoc", 0.9)),
    (4, "Extended SMC", "smc", None, ("smc", None)),
    (4, "PID (59) as printed", "pid", None, ("pid", None)),
    (4, "stabilised PID (ours; paper column: its PID)", "pid-stabilised", None, ("pid", None)),
)


def comparison_table(results: Mapping[str, Any], table: int):
    """Table 3 or 4 recomputed, in long form, beside the paper's values.

    Columns: ``table, block, controller, alpha, metric, output, unit, ours, paper, diff``
    (``ours - paper``), ``paper_source`` and ``note``.
    """
    import pandas as pd

    from telecrane.paper import METRICS, paper_value

    rows = []
    for tab, block, ctrl, alpha, (pctrl, palpha) in TABLE_BLOCKS:
        if tab != table:
            continue
        bm = block_metrics(results, ctrl, alpha)
        for m in METRICS:
            for o in OUTPUTS:
                val, note = bm[(m, o)]
                pv = paper_value(pctrl, m, o, palpha)
                paper = math.nan if pv.value is None else pv.value
                rows.append(
                    {
                        "table": tab,
                        "block": block,
                        "controller": ctrl,
                        "alpha": math.nan if alpha is None else alpha,
                        "metric": m,
                        "output": o,
                        "unit": metric_unit(m, o),
                        "ours": val,
                        "paper": paper,
                        "paper_printed": pv.printed,
                        "diff": val - paper,
                        "paper_source": pv.source,
                        "note": note,
                    }
                )
    return pd.DataFrame(rows)


def analyse_closed_form(results: Mapping[str, Any]) -> list[dict]:
    """Measured vs closed-form (Mittag-Leffler) behaviour of the luff and extension channels.

    From the undisturbed NFOC runs: the sliding variable's largest departure from the closed
    form (relative to ``|e(0)|``), the predicted and measured ``ess`` and ``ts``.
    """
    rows = []
    for alpha in (1.0, 0.95, 0.9):
        rid = _main_id("nfoc", alpha, "none")
        res = results.get(rid)
        if not _usable(res):
            continue
        c = _scn(res).get("controller", {})
        lam = np.asarray(c.get("lam", (0.9, 0.35, 0.6)), dtype=float)
        eta = np.asarray(c.get("eta", (12e-3, 15e-3, 14e-3)), dtype=float)
        rho = np.asarray(c.get("rho", ((1, 0), (0, 1.1), (0, 0))), dtype=float)
        x0 = res.x[0]
        ref = res.ref
        eu0 = np.array([x0[3] - ref[3], x0[4] - ref[4]])
        t_end = float(res.t[-1])
        for ch, name in ((1, "psi"), (2, "q")):
            idx = _IDX[name]
            ea0 = float(x0[idx] - ref[idx])
            e0 = float(lam[ch] * ea0 + rho[ch] @ eu0)
            pred = closed_form_channel(alpha, float(lam[ch]), float(eta[ch]), ea0, e0, t_end)
            e_meas = res.e[:, ch]
            e_pred = np.interp(res.t, pred["t"], pred["e"])
            fin = np.isfinite(e_meas)
            dev = float(np.max(np.abs(e_meas[fin] - e_pred[fin]))) if fin.any() else math.nan
            k = _DEG if name in ("psi", "theta") else 1.0
            y = res.x[:, idx]
            band = 0.02 * abs(ea0)
            outside_pred = np.flatnonzero(np.abs(pred["ea"]) > band)
            ts_pred = float(pred["t"][outside_pred[-1]]) if outside_pred.size else 0.0
            outside = np.flatnonzero(np.abs(y - ref[idx]) > band)
            ts_meas = float(res.t[outside[-1]]) if outside.size else 0.0
            if outside.size and outside[-1] == y.size - 1:
                ts_meas = math.inf
            rows.append(
                {
                    "alpha": alpha,
                    "output": name,
                    "unit": "deg" if k != 1.0 else "m",
                    "lam": float(lam[ch]),
                    "eta": float(eta[ch]),
                    "e0": e0,
                    "e_dev_rel": dev / abs(e0) if e0 else math.nan,
                    "t_reach_pred": pred["t_reach"],
                    "ess_pred": abs(float(pred["ea"][-1])) * k,
                    "ess_pred_err": float(pred["ea_err"]) * k,
                    "ess_meas": abs(float(y[-1] - ref[idx])) * k,
                    "ts_pred": ts_pred,
                    "ts_meas": ts_meas,
                    "t_end": t_end,
                    "run": rid,
                    "_pred": pred,
                }
            )
    return rows


def _max_dev(a: Any, b: Any, name: str) -> float:
    n = min(a.n, b.n)
    k = _DEG if name in ("psi", "theta") else 1.0
    return float(np.max(np.abs(a.x[:n, _IDX[name]] - b.x[:n, _IDX[name]]))) * k


def analyse_pairs(results: Mapping[str, Any], plan: Sequence[RunSpec], group: str) -> list[dict]:
    """Each run of ``group`` against its reference: status, ess, Mp, max deviation."""
    rows = []
    for spec in plan:
        if spec.group != group:
            continue
        res, ref = results.get(spec.id), results.get(spec.reference or "")
        row: dict[str, Any] = {
            "id": spec.id,
            "title": spec.title,
            "reference": spec.reference,
            "status": "missing" if res is None else res.status,
            "t_fail": math.nan if res is None else float(res.t_fail),
            "ref_status": "missing" if ref is None else ref.status,
        }
        for o in OUTPUTS:
            k = _DEG if o in ("psi", "theta") else 1.0
            for tag, r in (("", res), ("ref_", ref)):
                ok = r is not None and r.n >= 1 and np.all(np.isfinite(r.x[-1]))
                row[f"{tag}ess_{o}"] = (
                    abs(float(r.x[-1, _IDX[o]] - r.ref[_IDX[o]])) * k
                    if ok and r.status == "ok"
                    else math.nan
                )
            row[f"maxdev_{o}"] = (
                _max_dev(res, ref, o) if res is not None and ref is not None else math.nan
            )
        if res is not None:
            row["Lhat_max"] = float(np.nanmax(np.abs(res.Lhat))) if res.n else math.nan
            fin = np.all(np.isfinite(res.x), axis=1)
            row["max_move"] = float(np.max(np.abs(res.x[fin, :5] - res.x[0, :5])))
            i10 = int(np.searchsorted(res.t, 10.0))
            row["psi_at_10s_deg"] = float(res.x[i10, 1]) * _DEG if i10 < res.n else math.nan
            row["q_end"] = float(res.x[-1, 2])
        if ref is not None:
            row["ref_Lhat_max"] = float(np.nanmax(np.abs(ref.Lhat))) if ref.n else math.nan
        rows.append(row)
    return rows


def static_offset_prediction(res: Any, ref: Any = None) -> dict[str, float]:
    """Predicted final tracking error of a run whose true plant differs from the nominal model.

    At rest, the law (43) with the nominal term L_nom balances the true plant only up to the
    mismatch ``dL = L_true - L_nom`` (both evaluated at the run's final state with zero rates).
    The switching term ``Meq eta sgn(e)`` absorbs up to ``Meq_i eta_i`` of it (sliding holds);
    the excess ``x_i = dL_i - clip(dL_i, -Meq_i eta_i, Meq_i eta_i)`` must be carried by the
    linear terms, ``Meq_i lam_i^2 ea_i = -x_i``, at alpha = 1. At alpha < 1 the outer
    Riemann-Liouville derivative of order ``nu = 2(1 - alpha)`` does not pass a constant
    (``D^nu c = c t^-nu / Gamma(1 - nu)``), so the same balance needs
    ``ea_i(T) = -x_i Gamma(1 - nu) T^nu / (Meq_i lam_i^2)``: the offset grows like ``T^nu``.
    (``rho eu`` is neglected; it is zero for the extension channel.)

    Returns, for psi (deg) and q (m): the predicted change of the final error, the measured
    change against ``ref`` (the same run with the nominal plant, if given), ``dL`` and the
    switching capacity ``Meq eta``; an empty dict if the models cannot be built.
    """
    try:
        from telecrane.crane import CraneModel, CraneParams, ModelOptions
    except ImportError:  # pragma: no cover
        return {}
    scn = _scn(res)
    try:
        opts = ModelOptions(**scn.get("model_options", {}))
        true_m = CraneModel(params=CraneParams(**scn["plant"]), options=opts)
        nom_m = CraneModel(params=CraneParams(**scn["nominal"]), options=opts)
    except (KeyError, TypeError, ValueError):
        return {}
    q_end = res.x[-1, :5]
    dq = np.zeros(5)
    rt, rn = true_m.reduced(q_end, dq), nom_m.reduced(q_end, dq)
    dL = np.asarray(rt.L_nom) - np.asarray(rn.L_nom)
    c = scn.get("controller", {})
    lam = np.asarray(c.get("lam", (0.9, 0.35, 0.6)), dtype=float)
    eta = np.asarray(c.get("eta", (12e-3, 15e-3, 14e-3)), dtype=float)
    alpha = float(c.get("alpha", 1.0) or 1.0)
    Meq = np.diag(np.asarray(rn.Meq))
    cap = Meq * eta
    excess = dL - np.clip(dL, -cap, cap)
    nu = 2.0 * (1.0 - alpha)
    T = float(res.t[-1])
    gain = math.gamma(1.0 - nu) * T**nu if nu > 0 else 1.0
    ea = -excess * gain / (Meq * lam**2)
    out = {"memory_gain": gain}
    for i, name, k in ((1, "psi", _DEG), (2, "q", 1.0)):
        meas = float(res.x[-1, i] - res.ref[i])
        if ref is not None and ref.n:
            meas -= float(ref.x[-1, i] - ref.ref[i])
        out[f"pred_change_{name}"] = float(ea[i]) * k
        out[f"meas_change_{name}"] = meas * k
        out[f"dL_{name}"] = float(dL[i])
        out[f"switch_capacity_{name}"] = float(cap[i])
    return out


def wind_prediction(res: Any, aw_theta_deg: float = math.nan) -> dict[str, float]:
    """Quasi-static estimate of the wind deviation of the actuated outputs (Aw).

    The wind enters the reduced dynamics as ``Weq(q, w)`` (eq. 14), unknown to the
    controller. Evaluated at the target with the pulse's amplitudes: the switching term
    absorbs up to ``Meq_i eta_i`` (NFOC) or ``K_i Jua_i`` (SMC); the excess, if the pulse
    lasted long enough, would displace channel i by ``excess_i / (Meq_i lam_i^2)``
    (alpha = 1). The luff channel also answers to the swing through rho: in sliding,
    ``lam ea_psi + rho_22 e_theta ~ 0`` quasi-statically, so a swing deviation ``Aw_theta``
    shifts the luff by about ``rho_22 / lam_2 Aw_theta``.
    Returns ``Weq``, the capacities and both estimates; empty if the model cannot be built.
    """
    try:
        from telecrane.crane import CraneModel, CraneParams, ModelOptions
        from telecrane.disturbances import WindPulse
    except ImportError:  # pragma: no cover
        return {}
    scn = _scn(res)
    w = scn.get("wind")
    if not isinstance(w, dict):
        return {}
    try:
        opts = ModelOptions(**scn.get("model_options", {}))
        nom = CraneModel(params=CraneParams(**scn["nominal"]), options=opts)
        pulse = WindPulse(**{k: tuple(v) if isinstance(v, list) else v for k, v in w.items()})
    except (KeyError, TypeError, ValueError):
        return {}
    q_t = np.asarray(res.ref, dtype=float)
    weq = np.asarray(nom.weq(q_t, pulse.forces(0.5 * (pulse.t_on + pulse.t_off))))
    Meq = np.diag(np.asarray(nom.reduced(q_t, np.zeros(5)).Meq))
    c = scn.get("controller", {})
    lam = np.asarray(c["lam"], dtype=float)
    rho = np.asarray(c["rho"], dtype=float)
    if "K" in c:  # SMC: K sgn(s) acts on Ua directly; Jua = diag(1, cos psi, 1) maps it to Q
        cap = np.asarray(c["K"], dtype=float) * np.array([1.0, math.cos(q_t[1]), 1.0])
    elif "eta" in c:  # NFOC: Meq eta sgn(e) inside the bracket of (43)
        cap = Meq * np.asarray(c["eta"], dtype=float)
    else:
        return {}
    excess = np.maximum(np.abs(weq) - cap, 0.0)
    static = excess / (Meq * lam**2)
    amps = np.asarray(pulse.forces(0.5 * (pulse.t_on + pulse.t_off)), dtype=float)
    L_hold = np.asarray(nom.reduced(q_t, np.zeros(5)).L_nom)
    return {
        "wB": float(amps[0]),
        "wC": float(amps[1]),
        "wp": float(amps[2]),
        "hold_psi": float(L_hold[1]),
        "hold_q": float(L_hold[2]),
        "Weq_psi": float(weq[1]),
        "Weq_q": float(weq[2]),
        "cap_psi": float(cap[1]),
        "cap_q": float(cap[2]),
        "static_psi_deg": float(static[1]) * _DEG,
        "static_q_m": float(static[2]),
        "coupling_psi_deg": float(rho[1, 1] / lam[1]) * aw_theta_deg,
    }


def analyse_wind(results: Mapping[str, Any]) -> list[dict]:
    """Measured Aw of psi and q beside :func:`wind_prediction`, for the NFOC orders and SMC."""
    from telecrane.metrics import disturbance_deviation

    rows = []
    for ctrl, alpha in (("nfoc", 1.0), ("nfoc", 0.95), ("nfoc", 0.9), ("smc", None)):
        rw = results.get(_main_id(ctrl, alpha, "wind"))
        r0 = results.get(_main_id(ctrl, alpha, "none"))
        if not (_usable(rw) and _usable(r0)):
            continue
        aw = disturbance_deviation(rw, r0, _wind_on(rw), "Aw")
        pred = wind_prediction(rw, float(aw["theta"]))
        rows.append(
            {
                "controller": ctrl,
                "alpha": alpha,
                "run": rw.scenario.get("name", ""),
                **{f"Aw_{o}": float(aw[o]) for o in OUTPUTS},
                **pred,
            }
        )
    return rows


def analyse_faults(results: Mapping[str, Any]) -> list[dict]:
    """Af of the literal and the 80 % readings of the luff fault, per controller."""
    from telecrane.metrics import disturbance_deviation

    rows = []
    for ctrl, alpha, lit_id in (("nfoc", 1.0, "lit-eff80-nfoc"), ("smc", None, "lit-eff80-smc")):
        wind = results.get(_main_id(ctrl, alpha, "wind"))
        for reading, rid in (
            ("literal Delta", _main_id(ctrl, alpha, "wind+faults")),
            ("80 % efficiency", lit_id),
        ):
            res = results.get(rid)
            row = {
                "controller": ctrl,
                "reading": reading,
                "run": rid,
                "status": "missing" if res is None else res.status,
                "t_fail": math.nan if res is None else float(res.t_fail),
            }
            if res is not None and _usable(wind) and res.n >= 2:
                dev = disturbance_deviation(res, wind, _fault_on(res), "Af")
                for o in OUTPUTS:
                    row[f"Af_{o}"] = float(dev[o])
            else:
                for o in OUTPUTS:
                    row[f"Af_{o}"] = math.nan
            rows.append(row)
    return rows


def analyse_swing(results: Mapping[str, Any]) -> list[dict]:
    """Swing range (min, max theta in deg) of the main runs, beside the text's ranges."""
    from telecrane.paper import TEXT_SWING_RANGES

    rows = []
    for ctrl, alpha in (
        ("nfoc", 1.0),
        ("nfoc", 0.95),
        ("nfoc", 0.9),
        ("smc", None),
        ("pid", None),
        ("pid-stabilised", None),
    ):
        for d in ("none", "wind+faults"):
            rid = _main_id(ctrl, alpha, d)
            res = results.get(rid)
            if res is None or res.n == 0:
                continue
            th = res.x[:, 4][np.isfinite(res.x[:, 4])] * _DEG
            tr = TEXT_SWING_RANGES.get("pid" if ctrl.startswith("pid") else ctrl)
            rows.append(
                {
                    "run": rid,
                    "status": res.status,
                    "theta_min": float(th.min()),
                    "theta_max": float(th.max()),
                    "paper_theta_min": tr.theta_min if tr else math.nan,
                    "paper_theta_max": tr.theta_max if tr else math.nan,
                }
            )
    return rows


@dataclass
class Analysis:
    """Everything the report states, computed from the saved runs."""

    out: Path
    quick: bool
    Ts: float
    plan: list[RunSpec]
    outcomes: dict[str, RunOutcome]
    results: dict[str, Any]
    table3: Any
    table4: Any
    closed_form: list[dict]
    literal: list[dict]
    sensitivity: list[dict]
    estimator: list[dict]
    faults: list[dict]
    swing: list[dict]
    wind: list[dict] = field(default_factory=list)
    figures: list[tuple[str, str, Path, Path | None]] = field(default_factory=list)  # svg or None
    missing_figures: list[str] = field(default_factory=list)


def load_results(runs_dir: Path, ids: Sequence[str]) -> dict[str, Any]:
    """Load every saved run (``SimulationResult.load``); missing folders are skipped."""
    from telecrane.results import SimulationResult

    out = {}
    for rid in ids:
        d = runs_dir / rid
        if (d / "result.json").exists():
            out[rid] = SimulationResult.load(d)
    return out


def analyse(
    out_dir: Path,
    plan: Sequence[RunSpec],
    outcomes: Mapping[str, RunOutcome],
    quick: bool = False,
    Ts: float | None = None,
) -> Analysis:
    """Load the saved runs of ``out_dir/runs`` and compute every table of the report."""
    results = load_results(out_dir / "runs", [s.id for s in plan])
    ts_used = Ts
    if ts_used is None:
        any_res = next(iter(results.values()), None)
        ts_used = float(_scn(any_res).get("Ts", 1e-3)) if any_res is not None else 1e-3
    return Analysis(
        out=out_dir,
        quick=quick,
        Ts=float(ts_used),
        plan=list(plan),
        outcomes=dict(outcomes),
        results=results,
        table3=comparison_table(results, 3),
        table4=comparison_table(results, 4),
        closed_form=analyse_closed_form(results),
        literal=analyse_pairs(results, plan, "literal"),
        sensitivity=[
            {**row, **static_offset_prediction(results[row["id"]], results.get(row["reference"]))}
            if row["id"] in results
            else row
            for row in analyse_pairs(results, plan, "sensitivity")
        ],
        estimator=analyse_pairs(results, plan, "estimator"),
        faults=analyse_faults(results),
        swing=analyse_swing(results),
        wind=analyse_wind(results),
    )


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FigureSpec:
    """One figure: what to draw (``kind``) from which runs (label -> run id)."""

    stem: str
    caption: str
    kind: str
    runs: tuple[tuple[str, str], ...]
    baselines: tuple[tuple[str, str], ...] = ()
    reference: str | None = None
    names: tuple[str, ...] = ()
    signal: str = ""
    title: str = ""


def figure_specs(available: set[str]) -> tuple[list[FigureSpec], list[str]]:
    """The figures of the report (Figs. 2-13 equivalents and ours), given the runs present.

    Returns the specs that can be drawn and a note for each one that cannot.
    """
    alphas = (1.0, 0.95, 0.9)
    wf = tuple((f"alpha = {a:g}", _main_id("nfoc", a, "wind+faults")) for a in alphas)
    none = tuple((f"alpha = {a:g}", _main_id("nfoc", a, "none")) for a in alphas)
    specs: list[FigureSpec] = []
    caps = {
        "phi": ("fig02_drum_rotation", "Fig. 2 equivalent: rotation of the hoisting drum"),
        "psi": ("fig03_boom_luff", "Fig. 3 equivalent: luffing angle of the boom"),
        "q": ("fig04_boom_extension", "Fig. 4 equivalent: extension of the telescopic boom"),
        "s": ("fig05_rope_length", "Fig. 5 equivalent: lifting the payload (rope length)"),
        "theta": ("fig06_payload_swing", "Fig. 6 equivalent: payload swing"),
    }
    for name, (stem, cap) in caps.items():
        specs.append(
            FigureSpec(
                stem,
                f"{cap}. NFOC at three orders with wind (shaded) and faults (dotted onsets); "
                "lower panel: deviation from the undisturbed run.",
                "output_cases",
                wf,
                baselines=none,
                signal=name,
            )
        )
    for name, stem, cap in (
        ("Mh", "fig07_drum_torque", "Fig. 7 equivalent: drum torque"),
        ("Fl", "fig08_luff_force", "Fig. 8 equivalent: luff-cylinder force"),
        ("Fe", "fig09_telescopic_force", "Fig. 9 equivalent: telescopic-cylinder force"),
    ):
        specs.append(
            FigureSpec(
                stem,
                f"{cap} (NFOC, wind and faults); right: the start-up.",
                "inputs",
                wf,
                signal=name,
            )
        )
    specs.append(
        FigureSpec(
            "fig10_estimator",
            "Fig. 10 equivalent: estimator output Lhat (NFOC, wind and faults).",
            "lhat",
            wf,
        )
    )
    sens = (
        ("nominal parameters", _main_id("nfoc", 0.95, "wind+faults")),
        ("case 1 (mp +100 %, bp -20 %, bl +10 %, be -10 %)", "sens-case1"),
        ("case 2 (mp -50 %, bp +20 %, bl -20 %, be +5 %)", "sens-case2"),
    )
    four = ("psi", "q", "s", "theta")
    specs.append(
        FigureSpec(
            "fig11_robustness",
            "Fig. 11 equivalent: robustness of the outputs "
            "to parameter changes (NFOC alpha = 0.95, wind and faults).",
            "grid",
            sens,
            names=four,
            title="Robustness of outputs (Section 4.3)",
        )
    )
    specs.append(
        FigureSpec(
            "fig11b_robustness_deviation",
            "Fig. 11 complement: difference of each varied plant from the nominal one.",
            "deviation",
            sens[1:],
            reference=sens[0][1],
            names=four,
            title="Output change under parameter variation (alpha = 0.95)",
        )
    )
    specs.append(
        FigureSpec(
            "fig12_pid",
            "Fig. 12 equivalent: crane responses under the PID (59) as printed and our "
            "stabilised PID (a diverged run is drawn up to its divergence).",
            "grid",
            (
                ("PID (59) as printed", "pid-none"),
                ("stabilised PID (ours)", "pid-stabilised-none"),
                ("stabilised PID, wind + faults", "pid-stabilised-wf"),
            ),
            names=("phi", "psi", "q", "s", "theta"),
            title="Crane responses using the extended PID",
        )
    )
    specs.append(
        FigureSpec(
            "fig13_smc",
            "Fig. 13 equivalent: crane responses under the extended SMC (60).",
            "grid",
            (
                ("SMC, no disturbance", "smc-none"),
                ("SMC, wind", "smc-wind"),
                ("SMC, wind + faults", "smc-wf"),
            ),
            names=("phi", "psi", "q", "s", "theta"),
            title="Crane responses using the extended SMC",
        )
    )
    specs.append(
        FigureSpec(
            "fig14_literal_readings",
            "Ours: the paper's literal readings (NFOC alpha = 1, no "
            "disturbance) against our resolution.",
            "grid",
            (
                ("our resolution", _main_id("nfoc", 1.0, "none")),
                ("printed b2", "lit-b2-printed"),
                ("phi_d = 2a/Rh", "lit-phid-paper-nfoc"),
                ("literal (43)", "lit-eq43"),
                ("printed spring references", "lit-springref"),
            ),
            names=("phi", "psi", "q", "s", "theta"),
            title="Literal readings vs resolution",
        )
    )
    specs.append(
        FigureSpec(
            "fig15_fault_readings",
            "Ours: the two readings of the luff fault (8) under wind and faults.",
            "grid",
            (
                ("NFOC, literal Delta", _main_id("nfoc", 1.0, "wind+faults")),
                ("NFOC, 80 % luff fault", "lit-eff80-nfoc"),
                ("SMC, literal Delta", "smc-wf"),
                ("SMC, 80 % luff fault", "lit-eff80-smc"),
            ),
            names=four,
            title="Luff fault: literal Delta vs 80 % efficiency loss",
        )
    )
    specs.append(
        FigureSpec(
            "fig16_closed_form",
            "Ours: measured sliding variables and tracking errors against the "
            "closed-form Mittag-Leffler prediction (undisturbed runs).",
            "closed_form",
            none,
        )
    )
    ok, missing = [], []
    for sp in specs:
        present = tuple((lab, rid) for lab, rid in sp.runs if rid in available)
        if not present or (sp.reference is not None and sp.reference not in available):
            missing.append(f"{sp.stem}: its runs are missing")
            continue
        absent = [rid for _, rid in sp.runs if rid not in available]
        if absent:
            missing.append(f"{sp.stem}: drawn without {absent}")
        ok.append(
            FigureSpec(
                sp.stem,
                sp.caption,
                sp.kind,
                present,
                tuple(b for b in sp.baselines if b[1] in available),
                sp.reference,
                sp.names,
                sp.signal,
                sp.title,
            )
        )
    return ok, missing


def draw_figure(
    spec: FigureSpec,
    runs_dir: str | Path,
    fig_dir: str | Path,
    results: Mapping[str, Any] | None = None,
    closed_form: Sequence[dict] | None = None,
) -> tuple[str, str, Path, Path]:
    """Draw one figure from the saved runs (loaded unless ``results`` holds them).

    ``closed_form`` passes rows of :func:`analyse_closed_form` already computed.
    """
    from telecrane import plotting as P

    runs_dir = Path(runs_dir)
    ids = {rid for _, rid in spec.runs} | {rid for _, rid in spec.baselines}
    if spec.reference:
        ids.add(spec.reference)
    R = dict(results) if results is not None else load_results(runs_dir, sorted(ids))
    runs = {lab: R[rid] for lab, rid in spec.runs if rid in R}
    base = {lab: R[rid] for lab, rid in spec.baselines if rid in R}
    if spec.kind == "output_cases":
        fig = P.figure_output_cases(runs, spec.signal, baselines=base or None)
    elif spec.kind == "inputs":
        fig = P.figure_inputs(runs, spec.signal)
    elif spec.kind == "lhat":
        fig = P.figure_lhat(runs)
    elif spec.kind == "grid":
        fig = P.figure_outputs_grid(runs, spec.names, spec.title)
    elif spec.kind == "deviation":
        fig = P.figure_deviation_overlay(runs, R[spec.reference], spec.names, spec.title)
    elif spec.kind == "closed_form":
        rows = closed_form if closed_form is not None else analyse_closed_form(R)
        fig = _figure_closed_form(rows, R)
    else:
        raise ConfigError(f"draw_figure: unknown kind {spec.kind!r}")
    png, svg = P.save_figure(fig, fig_dir, spec.stem)
    return spec.stem, spec.caption, png, svg


def _draw_worker(spec: FigureSpec, runs_dir: str, fig_dir: str, cf: Any = None) -> tuple:
    try:
        return draw_figure(spec, runs_dir, fig_dir, closed_form=cf)
    except Exception as exc:  # a failed figure is reported, the others go on
        return (spec.stem, f"{type(exc).__name__}: {exc}", None, None)


def make_figures(an: Analysis, fig_dir: Path, workers: int = 1) -> None:
    """Draw every figure of :func:`figure_specs` into ``fig_dir`` (in parallel if asked)."""
    specs, missing = figure_specs(set(an.results))
    an.missing_figures.extend(missing)
    runs_dir = an.out / "runs"
    if workers <= 1 or len(specs) < 2:
        done = [
            _draw_worker_local(sp, runs_dir, fig_dir, an.results, an.closed_form) for sp in specs
        ]
    else:
        cf = [an.closed_form if sp.kind == "closed_form" else None for sp in specs]
        with ProcessPoolExecutor(max_workers=workers) as ex:
            done = list(
                ex.map(
                    _draw_worker,
                    specs,
                    [str(runs_dir)] * len(specs),
                    [str(fig_dir)] * len(specs),
                    cf,
                )
            )
    for stem, caption, png, svg in done:
        if png is None:
            an.missing_figures.append(f"{stem}: failed ({caption})")
        else:
            an.figures.append((stem, caption, Path(png), Path(svg)))


def _draw_worker_local(spec, runs_dir, fig_dir, results, cf) -> tuple:
    try:
        return draw_figure(spec, runs_dir, fig_dir, results, closed_form=cf)
    except Exception as exc:
        return (spec.stem, f"{type(exc).__name__}: {exc}", None, None)


def _figure_closed_form(rows: Sequence[dict], results: Mapping[str, Any]):
    from matplotlib.figure import Figure

    from telecrane import plotting as P

    fig = Figure(figsize=(10.0, 6.4), layout="constrained")
    axes = fig.subplots(2, 2, squeeze=False)
    colours = {1.0: "#1f77b4", 0.95: "#d62728", 0.9: "#2ca02c"}
    dec = P.decimate
    for row in rows:
        res = results[row["run"]]
        pred = row["_pred"]
        j = 0 if row["output"] == "psi" else 1
        ch = 1 if row["output"] == "psi" else 2
        col = colours.get(row["alpha"], "k")
        lab = f"alpha = {row['alpha']:g}"
        axes[0, j].plot(*dec(res.t, res.e[:, ch]), color=col, lw=1.4, label=f"{lab}, measured")
        axes[0, j].plot(
            *dec(pred["t"], pred["e"]), color=col, lw=0.9, ls="--", label=f"{lab}, closed form"
        )
        k = _DEG if row["output"] == "psi" else 1.0
        idx = _IDX[row["output"]]
        axes[1, j].semilogy(
            *dec(res.t, np.abs(res.x[:, idx] - res.ref[idx]) * k + 1e-12),
            color=col,
            lw=1.4,
            label=f"{lab}, measured",
        )
        axes[1, j].semilogy(
            *dec(pred["t"], np.abs(pred["ea"]) * k + 1e-12),
            color=col,
            lw=0.9,
            ls="--",
            label=f"{lab}, predicted",
        )
    for j, (name, unit) in enumerate((("luff", "deg"), ("extension", "m"))):
        axes[0, j].set_title(f"sliding variable e, {name} channel")
        axes[0, j].set_ylabel(f"e [{'rad' if unit == 'deg' else 'm'}/s^alpha]")
        axes[1, j].set_title(f"|tracking error|, {name}")
        axes[1, j].set_ylabel(f"|e_a| [{unit}]")
        axes[1, j].set_ylim(bottom=1e-6)
        for i in range(2):
            axes[i, j].set_xlabel("time t [s]")
            axes[i, j].grid(alpha=0.3)
            axes[i, j].legend(fontsize=7)
    return fig


def write_docs_figure(an: Analysis, directory: str | Path) -> Path | None:
    """Write ``luff_orders.png`` (the Fig. 3 equivalent) for the README; None if impossible."""
    from telecrane import plotting as P

    wf = {
        f"alpha = {a:g}": an.results[_main_id("nfoc", a, "wind+faults")]
        for a in (1.0, 0.95, 0.9)
        if _main_id("nfoc", a, "wind+faults") in an.results
    }
    none = {
        f"alpha = {a:g}": an.results[_main_id("nfoc", a, "none")]
        for a in (1.0, 0.95, 0.9)
        if _main_id("nfoc", a, "none") in an.results
    }
    if not wf:
        return None
    fig = P.figure_output_cases(
        wf, "psi", baselines=none, title="Boom luff under the neural fractional-order controller"
    )
    return P.save_figure(fig, directory, "luff_orders", formats=("png",))[0]


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------
def _write_frame(df: Any, path_stem: Path) -> list[Path]:
    csv_path = path_stem.with_suffix(".csv")
    df.to_csv(csv_path, index=False, float_format="%.10g")
    return [csv_path]


def analyse_and_write(
    out_dir: Path,
    plan: Sequence[RunSpec],
    outcomes: Mapping[str, RunOutcome],
    quick: bool = False,
    Ts: float | None = None,
    docs_figures: str | Path | None = None,
    console: Any = None,
    workers: int = 1,
    timings: dict[str, float] | None = None,
) -> list[Path]:
    """Analyse the saved runs and write tables, figures and the report; return the files.

    ``timings`` (if given) receives the wall time of the phases ``analysis``, ``figures``
    and ``report`` in s.
    """
    timings = {} if timings is None else timings
    import pandas as pd

    from telecrane import report as rep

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
    from telecrane.animation import report_animation

    report_animation(an, fdir)  # a small GIF of the NFOC alpha = 0.9 wind + faults run
    timings["figures"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    files: list[Path] = []
    files += _write_frame(an.table3, tdir / "table3")
    files += _write_frame(an.table4, tdir / "table4")
    for name, rows in (
        ("closed_form", [{k: v for k, v in r.items() if k != "_pred"} for r in an.closed_form]),
        ("literal_readings", an.literal),
        ("sensitivity", an.sensitivity),
        ("estimator", an.estimator),
        ("fault_readings", an.faults),
        ("wind", an.wind),
        ("swing", an.swing),
    ):
        files += _write_frame(pd.DataFrame(rows), tdir / name)
    # Every run's metrics as the metrics module computes them from the saved series.
    from telecrane.metrics import summary as metric_summary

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
    files += _write_frame(pd.DataFrame(run_rows), tdir / "run_metrics")

    blocks = rep.paper_report(an)
    for tab in (3, 4):
        md = rep.render_markdown(rep.comparison_blocks(an, tab), tdir)
        p = tdir / f"table{tab}.md"
        p.write_text(md, encoding="utf-8")
        files.append(p)
    md_path = out_dir / "report.md"
    atomic_write_text(md_path, rep.render_markdown(blocks, out_dir))
    html_path = out_dir / "report.html"
    atomic_write_text(
        html_path,
        rep.render_html(blocks, "telecrane: reproduction of Tuan & Duong (2022), Section 4"),
    )
    files += [md_path, html_path]
    for _, _, png, svg in an.figures:
        files += [p for p in (png, svg) if p is not None]  # the animation has no SVG
    timings["report"] = time.perf_counter() - t0
    if docs_figures is not None:
        p = write_docs_figure(an, docs_figures)
        if p is not None:
            files.append(p)
    return files
