"""The output side of ``telecrane reproduce``: up-front checks, resume and Ctrl-C.

Kept apart from :mod:`telecrane.reproduce` (what is run and analysed) so that module stays
about the paper. Three things live here:

* :func:`check_ts` -- ``--ts`` is refused before anything is written unless it is a finite
  period that divides every event time of the plan (horizon, wind pulse, fault onsets and
  ends), so that each event falls on a control sample as in the paper.
* :func:`settings_changes` and :func:`reusable_runs` -- a re-run into a folder of an earlier
  reproduction resumes: runs whose folder is complete (written atomically, so present means
  whole) and whose saved scenario equals this run's are kept; changed settings are refused
  with the keys that changed.
* :func:`run_pool` -- the process pool whose workers ignore SIGINT, so Ctrl-C stops the
  reproduction in one place (the parent cancels the queue and stops the workers; finished run
  folders stay, unfinished ones were never committed).
"""

from __future__ import annotations

import json
import math
import shutil
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from telecrane.errors import ConfigError
from telecrane.exit_codes import ignore_sigint

__all__ = ["OUTCOME_FILE", "check_ts", "reusable_runs", "run_pool", "settings_changes"]

#: Written into every run folder with the run's outcome (status, message, timings).
OUTCOME_FILE = "outcome.json"
#: Settings of reproduce.json that must agree for a resume (others are bookkeeping).
RESUME_KEYS = ("quick", "Ts", "engine")


def event_times(scenarios: Sequence[Any]) -> list[float]:
    """Every finite event time [s] of the scenarios: horizon, wind on/off, fault on/off."""
    times: set[float] = set()
    for scn in scenarios:
        times.add(float(scn.t_end))
        if scn.wind is not None:
            times.update((float(scn.wind.t_on), float(scn.wind.t_off)))
        if scn.faults is not None:
            times.update(float(t) for t in (*scn.faults.t_on, *scn.faults.t_off))
    return sorted(t for t in times if math.isfinite(t) and t > 0)


def check_ts(Ts: Any, scenarios: Sequence[Any]) -> None:
    """Refuse a controller period that is not finite, not > 0 or does not divide the events.

    Parameters
    ----------
    Ts : float or None
        The requested period [s]; None (the scenarios' own) is accepted.
    scenarios : sequence of Scenario
        The plan's scenarios at their default period (their events are checked).

    Raises
    ------
    ConfigError
        One line with the event times and periods that divide them all.
    """
    if Ts is None:
        return
    if isinstance(Ts, bool) or not isinstance(Ts, int | float) or not math.isfinite(Ts):
        raise ConfigError(
            f"--ts: expected a finite controller period in s (e.g. 1e-3, the paper's), got {Ts!r}"
        )
    if not Ts > 0:
        raise ConfigError(f"--ts: expected a controller period > 0 s (e.g. 1e-3), got {Ts!r}")
    times = event_times(scenarios)
    bad = [t for t in times if abs(round(t / Ts) * Ts - t) > 1e-9 * max(t, 1.0)]
    if bad:
        ok = [
            c for c in (1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 0.05, 0.1) if _divides(c, times)
        ]
        raise ConfigError(
            f"--ts {Ts!r}: the events of the paper's runs (t = {', '.join(f'{t:g}' for t in times)}"
            f" s: wind pulse, fault onsets and ends, horizon) must fall on control samples, but "
            f"{', '.join(f'{t:g}' for t in bad)} s are not multiples of it; choose a period that "
            f"divides them all, e.g. {', '.join(f'{c:g}' for c in ok)}"
        )


def _divides(ts: float, times: Sequence[float]) -> bool:
    return all(abs(round(t / ts) * ts - t) <= 1e-9 * max(t, 1.0) for t in times)


def _plain(v: Any) -> Any:
    return json.loads(json.dumps(v, default=str))


def settings_changes(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """What differs between a stored ``reproduce.json`` and this reproduction's settings.

    Compares :data:`RESUME_KEYS` and the run list (ids; each run's scenario is compared run by
    run in :func:`reusable_runs`, so a changed default only redoes the runs it touches).
    Returns readable items such as ``"Ts: 0.01 -> 0.001"`` (empty: a resume is safe).
    """
    out = []
    for key in RESUME_KEYS:
        a, b = _plain(old.get(key)), _plain(new.get(key))
        if a != b:
            out.append(f"{key}: {a!r} -> {b!r}")
    old_ids = {r.get("id") for r in old.get("runs", []) if isinstance(r, Mapping)}
    new_ids = {r.get("id") for r in new.get("runs", []) if isinstance(r, Mapping)}
    if old_ids and old_ids != new_ids:
        gone, added = sorted(old_ids - new_ids), sorted(new_ids - old_ids)
        out.append(f"runs: {len(gone)} removed {gone[:3]}, {len(added)} added {added[:3]}")
    return out


def reusable_runs(runs_dir: Path, jobs: Sequence[tuple[Any, dict]]) -> dict[str, dict]:
    """The outcomes of runs already complete in ``runs_dir`` with this run's scenario.

    A run folder counts when it holds :data:`OUTCOME_FILE` and a ``scenario.json`` equal to the
    job's scenario dictionary. A folder that does not (another scenario, left by an older
    version, or damaged) is deleted so the run is redone; hidden staging folders of an
    interrupted write are deleted too.
    """
    if not runs_dir.is_dir():
        return {}
    for c in runs_dir.iterdir():
        if c.name.startswith("."):
            shutil.rmtree(c, ignore_errors=True) if c.is_dir() else c.unlink(missing_ok=True)
    done: dict[str, dict] = {}
    for spec, scn in jobs:
        d = runs_dir / spec.id
        if not d.exists():
            continue
        try:
            outcome = json.loads((d / OUTCOME_FILE).read_text(encoding="utf-8"))
            saved = json.loads((d / "scenario.json").read_text(encoding="utf-8"))
            same = saved == _plain(scn) and outcome.get("status") in ("ok", "diverged")
        except (OSError, ValueError):
            same = False
        if same:
            done[spec.id] = outcome
        else:
            shutil.rmtree(d, ignore_errors=True)
    return done


def run_pool(
    fn: Callable[..., dict], calls: Sequence[tuple], workers: int, poll: float = 0.25
) -> Iterator[tuple[int, Any, dict | None]]:
    """Run ``fn(*call)`` for every call on ``workers`` processes; yield as they start and end.

    Yields ``("start", index, None)`` when a call is submitted and ``("done", index,
    result)`` when it ends (``result`` is an error record if the worker died). Workers ignore
    SIGINT; on Ctrl-C (or any exception in the consumer) the queue is cancelled, the workers
    are terminated and the exception propagates.
    """
    from collections import deque
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    pending = deque(range(len(calls)))
    running: dict[Any, int] = {}
    pool = ProcessPoolExecutor(max_workers=workers, initializer=ignore_sigint)
    try:
        while pending or running:
            while pending and len(running) < workers:
                i = pending.popleft()
                running[pool.submit(fn, *calls[i])] = i
                yield ("start", i, None)
            done, _ = wait(list(running), timeout=poll, return_when=FIRST_COMPLETED)
            for fut in done:
                i = running.pop(fut)
                try:
                    r = fut.result()
                except Exception as exc:  # e.g. a worker killed by the OS
                    r = {
                        "status": "error",
                        "message": f"worker failed: {type(exc).__name__}: {exc}",
                    }
                yield ("done", i, r)
    except BaseException:
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        raise
    else:
        pool.shutdown(wait=True)
