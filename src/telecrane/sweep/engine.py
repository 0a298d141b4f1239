"""Building the runs of a sweep and mapping one pure function over them.

Every run is ``runner(config, seed) -> dict`` with ``runner`` the specification's pure function
(by default :func:`telecrane.simulation.run_case`). The three executors map the *same* function
(:func:`execute_chunk`) over chunks of runs:

``serial``
    In this process, in order (the one-run-at-a-time baseline; also used by tests).
``process``
    The local process executor of :mod:`telecrane.execution` (``spawn`` start method, all cores
    by default, shared with tuning and reproduce). Workers are long-lived: module import and
    numba's cached compilation are paid once per worker, not once per run.
``dask``
    A ``dask.distributed`` cluster (``--scheduler ADDRESS`` or a ``Client``); an optional extra,
    imported lazily.

A run that raises is recorded with ``status = "error"`` and the exception's message; a run whose
function reports divergence keeps that status. Nothing is dropped.
"""

from __future__ import annotations

import copy
import dataclasses
import importlib
import math
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from telecrane.config.paths import assign as apply_path
from telecrane.config.paths import get as get_path
from telecrane.config.paths import unknown_path_error
from telecrane.errors import ConfigError
from telecrane.sweep.spec import RESERVED_COLUMNS, SweepSpec

__all__ = [
    "Task",
    "base_configs",
    "build_tasks",
    "check_executor",
    "check_runs",
    "execute_chunk",
    "iter_results",
    "resolve_runner",
]

_INSTALL_HINT = (
    "Dask execution needs the optional extra: pip install 'telecrane[dask]' "
    "(or pip install 'dask[distributed]')."
)


@dataclasses.dataclass(frozen=True)
class Task:
    """One run: a draw under one controller.

    Attributes
    ----------
    run_id : str
        ``d<draw>__<controller label>``; the part file's name.
    draw : int
        Index of the draw (0-based).
    controller : str
        Label of the controller entry.
    seed : int
        Seed passed to the runner (the same for every controller of a draw).
    config : dict
        The complete configuration given to the runner.
    inputs : dict
        The value written at each uncertain path (after scaling), by path.
    """

    run_id: str
    draw: int
    controller: str
    seed: int
    config: dict[str, Any]
    inputs: dict[str, Any]


def resolve_runner(name: str) -> Callable[[dict[str, Any], int], dict[str, Any]]:
    """Import ``"module:function"`` and return the function."""
    mod_name, _, fn_name = name.partition(":")
    try:
        mod = importlib.import_module(mod_name)
    except ImportError as exc:
        raise ConfigError(
            f"sweep.runner: cannot import module {mod_name!r} ({exc}). Expected "
            "'module:function' of an importable module, e.g. 'telecrane.simulation:run_case'."
        ) from None
    fn = getattr(mod, fn_name, None)
    if not callable(fn):
        raise ConfigError(f"sweep.runner: {mod_name!r} has no function {fn_name!r}.")
    return fn


def _paper_base(spec: SweepSpec, entry: Any) -> dict[str, Any]:
    from telecrane.scenario import paper_scenario

    kw: dict[str, Any] = {"controller": entry.controller, "disturbance": spec.disturbance}
    if entry.alpha is not None:
        kw["alpha"] = entry.alpha
    return paper_scenario(**kw).to_dict()


def base_configs(spec: SweepSpec) -> dict[str, dict[str, Any]]:
    """The configuration of each controller before any draw, with the fixed overrides applied.

    In ``paper`` mode it is ``paper_scenario(controller, alpha, disturbance).to_dict()``; in
    ``inline`` mode the literal ``[base.config]``. ``base.set`` and then the controller's ``set``
    overrides are applied. Every uncertain path is validated against every base: it must exist
    and hold a number, and a ``relative`` or ``factor`` quantity a non-zero nominal value.

    Raises
    ------
    ConfigError
        Unknown path (the message lists the valid numeric paths), non-numeric target, or a
        zero nominal value under a relative scale.
    """
    out: dict[str, dict[str, Any]] = {}
    for entry in spec.controllers:
        cfg = (
            _paper_base(spec, entry)
            if spec.scenario == "paper"
            else copy.deepcopy(spec.base_config or {})
        )
        for where, pairs in (
            ("base.set", spec.base_set),
            (f"controllers.{entry.label}.set", entry.set),
        ):
            for path, value in pairs:
                try:
                    apply_path(cfg, path, value)
                except KeyError:
                    raise unknown_path_error(path, cfg, where) from None
        for p in spec.params:
            where = f'params."{p.path}"'
            try:
                nominal = get_path(cfg, p.path)
            except KeyError:
                raise unknown_path_error(p.path, cfg, where) from None
            is_num = isinstance(nominal, int | float) and not isinstance(nominal, bool)
            if p.dist.numeric and not is_num:
                raise ConfigError(
                    f"{where}: the scenario holds {nominal!r} there (controller "
                    f"{entry.label!r}); expected a number to replace. Point the path at a "
                    "numeric field."
                )
            if p.scale != "absolute" and (not is_num or nominal == 0):
                raise ConfigError(
                    f"{where}: scale {p.scale!r} needs a non-zero nominal value, the scenario "
                    f"holds {nominal!r} (controller {entry.label!r}). Use scale = 'absolute'."
                )
        out[entry.label] = cfg
    return out


def check_runs(spec: SweepSpec, tasks: Sequence[Task]) -> None:
    """Resolve and validate, before any run, the scenario of each controller's first run.

    For the default runner (:func:`telecrane.simulation.run_case`) the configuration of the
    first draw of every controller is built with :meth:`Scenario.from_dict` (strict: types,
    ranges, unknown keys) and its size is checked (:func:`telecrane.budget.check_run`), so a
    base that can never run (``t_end = nan``, ``t_end = 1e9``, a string where a number
    belongs) is one clear error instead of a table of failed rows. Other runners take any
    configuration; they are not checked.

    Raises
    ------
    ConfigError
        Naming the controller entry and what is wrong with its scenario.
    """
    from telecrane.sweep.spec import _DEFAULT_RUNNER

    if spec.runner != _DEFAULT_RUNNER:
        return
    from telecrane.budget import check_run
    from telecrane.scenario import Scenario

    seen: set[str] = set()
    for t in tasks:
        if t.controller in seen:
            continue
        seen.add(t.controller)
        where = f"controllers.{t.controller} (draw {t.draw})"
        try:
            check_run(Scenario.from_dict(copy.deepcopy(t.config)))
        except ConfigError as exc:
            raise ConfigError(
                f"{where}: this sweep's scenario cannot run: {exc} Fix [base], the set tables "
                "or [params] before running."
            ) from None
        except (TypeError, ValueError) as exc:
            raise ConfigError(
                f"{where}: this sweep's scenario cannot run: {type(exc).__name__}: {exc}"
            ) from None


def build_tasks(spec: SweepSpec, bases: dict[str, dict[str, Any]] | None = None) -> list[Task]:
    """Every run of the sweep, ordered by draw and then controller (the paired design)."""
    bases = base_configs(spec) if bases is None else bases
    samples = spec.samples()
    seeds = spec.draw_seeds()
    tasks = []
    for i, (draw, seed) in enumerate(zip(samples, seeds, strict=True)):
        for entry in spec.controllers:
            base = bases[entry.label]
            cfg = copy.deepcopy(base)
            inputs = {}
            for p in spec.params:
                value = p.value(draw[p.path], get_path(base, p.path))
                apply_path(cfg, p.path, value)
                inputs[p.path] = value
            tasks.append(
                Task(
                    run_id=f"d{i:06d}__{entry.label}",
                    draw=i,
                    controller=entry.label,
                    seed=seed,
                    config=cfg,
                    inputs=inputs,
                )
            )
    return tasks


_RUNNERS: dict[str, Callable[..., dict[str, Any]]] = {}


def _runner(name: str) -> Callable[..., dict[str, Any]]:
    if name not in _RUNNERS:
        _RUNNERS[name] = resolve_runner(name)
    return _RUNNERS[name]


def _clean(v: Any) -> Any:
    if hasattr(v, "item") and not isinstance(v, str | bytes):
        try:
            return v.item()
        except (ValueError, AttributeError):
            return v
    return v


def execute_chunk(runner: str, tasks: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Run a chunk of tasks with the named pure function; one record per task, never raises.

    Each task is ``{"run_id", "draw", "controller", "seed", "config", "inputs"}``. The record
    holds those (without ``config``), the function's numeric outputs under ``"outputs"``,
    ``status`` (the function's, or ``"error"`` if it raised or returned no dict), ``message``,
    ``t_fail`` and ``wall_time`` (s, measured here around the call).
    """
    fn = _runner(runner)
    records = []
    for t in tasks:
        t0 = time.perf_counter()
        rec: dict[str, Any] = {k: t[k] for k in ("run_id", "draw", "controller", "seed", "inputs")}
        try:
            res = fn(copy.deepcopy(t["config"]), t["seed"])
            if not isinstance(res, dict):
                raise TypeError(f"runner returned {type(res).__name__}, expected dict")
            outputs = {}
            for k, v in res.items():
                v = _clean(v)
                if k in RESERVED_COLUMNS:
                    continue
                if isinstance(v, int | float) and not isinstance(v, bool):
                    outputs[k] = float(v)
            rec["outputs"] = outputs
            rec["status"] = str(res.get("status", "ok"))
            rec["message"] = str(res.get("message", "") or "")
            t_fail = _clean(res.get("t_fail"))
            rec["t_fail"] = (
                float(t_fail)
                if isinstance(t_fail, int | float) and t_fail is not None
                else math.nan
            )
        except Exception as exc:
            tb = traceback.format_exc(limit=3)
            rec["outputs"] = {}
            rec["status"] = "error"
            rec["message"] = f"{type(exc).__name__}: {exc}\n{tb}"
            rec["t_fail"] = math.nan
        rec["wall_time"] = time.perf_counter() - t0
        records.append(rec)
    return records


def _as_payload(task: Task) -> dict[str, Any]:
    return {
        "run_id": task.run_id,
        "draw": task.draw,
        "controller": task.controller,
        "seed": task.seed,
        "config": task.config,
        "inputs": task.inputs,
    }


def _chunks(tasks: Sequence[Task], size: int) -> list[list[dict[str, Any]]]:
    return [[_as_payload(t) for t in tasks[i : i + size]] for i in range(0, len(tasks), size)]


def _warm(runner: str) -> None:
    """Process-pool initializer: import the runner once per worker (numba compiles once).

    :mod:`telecrane.execution` makes the workers ignore Ctrl-C first, so an interrupted sweep
    stops in one place (the parent, which stores what has finished and terminates the workers)
    instead of printing one traceback per worker.
    """
    _runner(runner)


def _reraise(exc: BaseException) -> list[dict[str, Any]]:
    """A worker that died (killed by the OS) stops the sweep: what finished is stored."""
    raise exc


def check_executor(executor: str, workers: int | None = None, scheduler: Any = None) -> str:
    """Validate the executor options and return the executor (``scheduler`` implies dask).

    Raises
    ------
    ConfigError
        An unknown executor, ``scheduler`` with ``executor="serial"``, or ``workers`` with any
        executor but ``"process"`` (the pool size would be ignored).
    """
    if executor not in ("serial", "process", "dask"):
        raise ConfigError(f"executor: expected 'serial', 'process' or 'dask', got {executor!r}.")
    if scheduler is not None:
        if executor == "serial":
            raise ConfigError(
                "scheduler: a Dask scheduler was given with executor='serial'; drop one of them."
            )
        executor = "dask"
    if workers is not None and executor != "process":
        raise ConfigError(
            f"workers: the process-pool size is only used by executor='process', got "
            f"workers={workers} with executor={executor!r} (it would be ignored). Drop workers "
            "or use executor='process'."
        )
    return executor


def iter_results(
    runner: str,
    tasks: Sequence[Task],
    *,
    executor: str = "process",
    workers: int | None = None,
    chunk_size: int = 1,
    scheduler: Any = None,
) -> Iterator[dict[str, Any]]:
    """Yield one record per task as runs finish (completion order, not task order).

    Parameters
    ----------
    runner : str
        ``"module:function"`` of the pure run function.
    tasks : sequence of Task
        The runs to do (already filtered of completed ones).
    executor : {"serial", "process", "dask"}
        Where the runs execute; ``scheduler`` given implies ``"dask"``.
    workers : int, optional
        Process-pool size (default: :func:`telecrane.execution.default_workers`); only with
        ``executor="process"`` (an error
        otherwise, rather than ignored).
    chunk_size : int
        Runs per submitted task (amortises scheduling; a killed chunk loses at most this many).
    scheduler : str or distributed.Client, optional
        Address of a Dask scheduler (``tcp://host:8786``) or a connected client.
    """
    if chunk_size < 1:
        raise ConfigError(f"chunk_size: expected a positive integer, got {chunk_size}.")
    executor = check_executor(executor, workers, scheduler)
    if not tasks:
        return
    chunks = _chunks(tasks, chunk_size)
    if executor == "serial":
        for ch in chunks:
            yield from execute_chunk(runner, ch)
        return
    if executor == "process":
        yield from _iter_process(runner, chunks, workers)
        return
    yield from _iter_dask(runner, chunks, scheduler)


def _iter_process(
    runner: str, chunks: list[list[dict[str, Any]]], workers: int | None
) -> Iterator[dict[str, Any]]:
    """The chunks on the local process executor (:func:`telecrane.execution.run_calls`).

    At most ``2 * workers`` chunks are in flight (an interruption cancels the queue and loses
    at most those); results are yielded as chunks finish. On Ctrl-C, or when the consumer
    stops, the workers are terminated; their unfinished runs are not stored and are redone on
    resume.
    """
    from telecrane.execution import check_workers, default_workers, run_calls

    n = check_workers(workers or default_workers())
    events = run_calls(
        execute_chunk,
        [(runner, ch) for ch in chunks],
        n,
        in_flight=2 * n,
        initializer=_warm,
        initargs=(runner,),
        on_error=_reraise,
    )
    try:
        for kind, _, records in events:
            if kind == "done":
                yield from records
    finally:
        events.close()  # the consumer stopped early: terminate the workers now, not at gc


def _iter_dask(
    runner: str, chunks: list[list[dict[str, Any]]], scheduler: Any
) -> Iterator[dict[str, Any]]:
    try:
        from distributed import Client, as_completed
    except ImportError:  # pragma: no cover - the extra is installed in the test environment
        raise ImportError(_INSTALL_HINT) from None
    own = not isinstance(scheduler, Client)
    if own:
        try:
            # timeout: dask's distributed.comm.timeouts.connect (30 s unless configured)
            client = Client(scheduler)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(
                f"--scheduler {scheduler!r}: cannot connect to a Dask scheduler there ({exc}). "
                "Expected an address like tcp://127.0.0.1:8786 of a running scheduler "
                "(start one with `dask scheduler` and workers with `dask worker ADDRESS`; the "
                "workers need telecrane installed)."
            ) from None
    else:
        client = scheduler
    try:
        futures = client.map(execute_chunk, [runner] * len(chunks), chunks, pure=False)
        try:
            for fut in as_completed(futures):
                yield from fut.result()
        finally:
            client.cancel(futures)
    finally:
        if own:
            client.close()
