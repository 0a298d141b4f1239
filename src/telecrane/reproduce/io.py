"""The output folder of ``telecrane reproduce``: checks, resume, outcomes and writers.

* :func:`prepare_output` -- the folder is created, or reused only when it holds the
  :data:`MARKER` of an earlier reproduction (a mistyped path never deletes unrelated files).
* :func:`check_ts` -- ``--ts`` is refused before anything is written unless it is a finite
  period that divides every event time of the plan (horizon, wind pulse, fault onsets and
  ends), so that each event falls on a control sample as in the paper.
* :func:`settings_changes`, :func:`check_resume` and :func:`reusable_runs` -- a re-run into a
  folder of an earlier reproduction resumes: runs whose folder is complete (written
  atomically, so present means whole) and whose saved scenario equals this run's are kept;
  changed settings are refused with the keys that changed.
* :class:`RunOutcome` and the writers of ``summary.csv`` and the tables.

Ctrl-C is handled by the shared executor (:mod:`telecrane.execution`): its workers ignore
SIGINT, the parent cancels the queue and stops them; finished run folders stay, unfinished
ones were never committed.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecrane.errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from telecrane.reproduce.plan import RunSpec
    from telecrane.scenario import Scenario

__all__ = [
    "MARKER",
    "OUTCOME_FILE",
    "RunOutcome",
    "check_output",
    "check_resume",
    "check_ts",
    "json_safe",
    "prepare_output",
    "reusable_runs",
    "settings_changes",
    "write_frame",
    "write_summary_csv",
]

#: File that marks a folder as written by ``telecrane reproduce`` (``--force`` only deletes such).
MARKER = ".telecrane-reproduce"
#: Written into every run folder with the run's outcome (status, message, timings).
OUTCOME_FILE = "outcome.json"
#: Settings of reproduce.json that must agree for a resume (others are bookkeeping).
RESUME_KEYS = ("quick", "Ts", "engine")


def event_times(scenarios: Sequence[Scenario]) -> list[float]:
    """Every finite event time [s] of the scenarios: horizon, wind on/off, fault on/off."""
    times: set[float] = set()
    for scn in scenarios:
        times.add(float(scn.t_end))
        if scn.wind is not None:
            times.update((float(scn.wind.t_on), float(scn.wind.t_off)))
        if scn.faults is not None:
            times.update(float(t) for t in (*scn.faults.t_on, *scn.faults.t_off))
    return sorted(t for t in times if math.isfinite(t) and t > 0)


def check_ts(Ts: object, scenarios: Sequence[Scenario]) -> None:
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


def reusable_runs(runs_dir: Path, jobs: Sequence[tuple[RunSpec, dict]]) -> dict[str, dict]:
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


# --------------------------------------------------------------------------------------------
# The output folder
# --------------------------------------------------------------------------------------------
def prepare_output(out: str | Path, force: bool) -> Path:
    """Create the output folder; never mix with unrelated files.

    An existing non-empty folder without the :data:`MARKER` of an earlier reproduction is
    always refused (so a mistyped path never deletes unrelated files, and ``--force`` is not
    suggested where it would not help). One with the marker is kept for a resume (its
    complete runs are reused, see :func:`telecrane.reproduce.reproduce`) without ``force``,
    and emptied with it
    (all but the lock file of :class:`telecrane.outdir.FolderLock`, which the caller holds).
    """
    from telecrane.outdir import remove_contents

    p = Path(out)
    if check_output(p) and force:
        remove_contents(p)
    p.mkdir(parents=True, exist_ok=True)
    (p / MARKER).write_text(json.dumps({"written_by": "telecrane reproduce"}) + "\n")
    return p


def check_output(p: Path) -> bool:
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


# --------------------------------------------------------------------------------------------
# Outcomes and resume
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

    @classmethod
    def from_record(cls, run_id: str, r: Mapping[str, Any]) -> RunOutcome:
        """From a worker's record or a saved :data:`OUTCOME_FILE` (absent or null: NaN)."""

        def num(key: str) -> float:
            v = r.get(key)
            return float("nan") if v is None else float(v)

        return cls(
            id=run_id,
            status=r["status"],
            message=r.get("message", ""),
            t_fail=num("t_fail"),
            wall_time=num("wall_time"),
            sim_time=num("sim_time"),
        )


def check_resume(out_dir: Path, config: Mapping[str, Any]) -> None:
    """Refuse to resume into ``out_dir`` when its ``reproduce.json`` records other settings.

    Raises
    ------
    ConfigError
        Naming the changed settings (``--ts``, ``--quick``, ``--engine``, another run list).
    """
    path = out_dir / "reproduce.json"
    if not path.exists():
        return
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, OSError):
        old = {}  # written atomically, so only a hand can break it: reuse no settings
    changes = settings_changes(old, json_safe(config)) if isinstance(old, dict) else []
    if changes:
        raise ConfigError(
            f"{out_dir} holds a reproduction with other settings ({'; '.join(changes)}); "
            "re-run with --force to replace it, or choose another --out"
        )


# --------------------------------------------------------------------------------------------
# Writers
# --------------------------------------------------------------------------------------------
def json_safe(v: Any) -> Any:
    """``v`` with non-finite floats as None and tuples as lists (strict JSON)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {str(k): json_safe(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [json_safe(x) for x in v]
    return v


def write_summary_csv(
    path: Path, plan: Sequence[RunSpec], outcomes: Mapping[str, RunOutcome]
) -> None:
    """``summary.csv``: one row per run of the plan that has an outcome."""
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


def write_frame(df: pd.DataFrame, path_stem: Path) -> list[Path]:
    """Write a table as ``<path_stem>.csv`` (10 significant digits); return the file."""
    csv_path = path_stem.with_suffix(".csv")
    df.to_csv(csv_path, index=False, float_format="%.10g")
    return [csv_path]
