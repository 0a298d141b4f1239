"""What the explorer computes for one side: the run, its plotted series, metrics and poses.

Everything here is plain Python and NumPy (no Bokeh), so it is tested without a browser and
runs in worker threads: :func:`run_side` builds the scenario of a side, calls the compiled
:func:`telecrane.simulation.simulate` (the fused numba loops release the GIL, so sides A and B
run in parallel, :func:`run_pair`) and turns the result into a :class:`SideView`.

Plots get a min/max decimation of the 45 001 samples (:func:`decimate_minmax`): each bucket of
samples contributes its smallest and its largest value in the order they occur, so peaks and
chattering bands stay visible while the page receives about 2 x ``MAX_BUCKETS`` points per line.
The metrics are computed on the full result (:mod:`telecrane.metrics`).
"""

from __future__ import annotations

import logging
import math
import tempfile
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from telecrane.errors import ConfigError

__all__ = [
    "CRANE_SHAPES",
    "FRAME_DT",
    "MAX_BUCKETS",
    "OUTPUTS",
    "PLOTTED",
    "RANGE_PADDING",
    "LatestRunner",
    "SideView",
    "crane_frames",
    "decimate_minmax",
    "metric_rows",
    "page_columns",
    "plot_ranges",
    "run_pair",
    "run_side",
    "scenario_toml",
    "target_columns",
]

_LOG = logging.getLogger("telecrane.explore")

#: Number of buckets of the min/max decimation (each gives two points).
MAX_BUCKETS = 400
#: Time between two frames of the crane drawing [s].
FRAME_DT = 0.1
#: The drawn polylines of :meth:`telecrane.crane.geometry.CraneGeometry.polylines`, in order.
CRANE_SHAPES: tuple[str, ...] = ("frame", "base", "top", "cylinder", "rope", "drum_spoke")
#: The five outputs drawn with their targets: (column, state index, display unit, factor).
OUTPUTS: tuple[tuple[str, int, str, float], ...] = (
    ("phi", 0, "rad", 1.0),
    ("psi", 1, "deg", 180.0 / math.pi),
    ("q", 2, "m", 1.0),
    ("s", 3, "m", 1.0),
    ("theta", 4, "deg", 180.0 / math.pi),
)
#: Every plotted column with its unit (outputs in display units, forces and Lhat in SI).
PLOTTED: dict[str, str] = {
    **{name: unit for name, _, unit, _ in OUTPUTS},
    "Mh": "N m",
    "Fl": "N",
    "Fe": "N",
    "Lhat_phi": "N m",
    "Lhat_psi": "N m",
    "Lhat_q": "N",
}


@dataclass
class SideView:
    """The outcome of one side, ready for the page.

    ``status`` is ``"ok"``, ``"diverged"`` (the run stopped; ``message`` is the simulator's) or
    ``"invalid"`` (the setting was refused before running; ``message`` says why).
    """

    side: str
    status: str
    message: str
    scenario: Any = None
    result: Any = None
    series: dict[str, np.ndarray] = field(default_factory=dict)
    targets: dict[str, float] = field(default_factory=dict)
    seconds: float = float("nan")
    toml: str = ""
    """The scenario as a resolved TOML file (empty when the setting was refused)."""
    frames: list = field(default_factory=list)
    """``[output_metrics, input_metrics]`` of a finished run (empty otherwise)."""
    controller: str = ""
    """The controller's registry name (known even when the setting was refused)."""
    crane_xy: np.ndarray | None = None
    """(n_frames, n_points, 2): the crane's polylines every FRAME_DT s (:func:`crane_frames`)."""

    @property
    def label(self) -> str:
        """``"A (nfoc, alpha 0.9)"``: the side and its controller."""
        if self.scenario is None:
            return (
                f"{self.side.upper()} ({self.controller})" if self.controller else self.side.upper()
            )
        cfg = self.scenario.controller
        a = getattr(cfg, "alpha", None)
        return f"{self.side.upper()} ({cfg.name}" + (f", alpha {a:g})" if a is not None else ")")


def decimate_minmax(t: np.ndarray, y: np.ndarray, buckets: int = MAX_BUCKETS) -> tuple:
    """Min/max decimation of ``y`` (n, m) on ``t`` (n,) into at most ``2 buckets`` rows.

    With ``n <= 2 buckets`` the data come back unchanged. Otherwise the samples are cut into
    ``buckets`` nearly equal runs; each run gives two rows, at the times of its first and its
    last sample, holding per column the min and the max of the run in the order they occur
    (so the line keeps every extreme of the original).

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times [s].
    y : array_like, shape (n, m)
        The columns to decimate (any units).
    buckets : int
        Number of runs.

    Returns
    -------
    t_d : ndarray, shape (2 buckets,)
    y_d : ndarray, shape (2 buckets, m)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.shape[0]
    if y.ndim != 2 or y.shape[0] != n:
        raise ValueError(f"decimate_minmax: expected y of shape ({n}, m), got {y.shape}")
    if n <= 2 * buckets:
        return t.copy(), y.copy()
    edges = np.linspace(0, n, buckets + 1).astype(np.int64)
    starts, ends = edges[:-1], edges[1:]
    with np.errstate(invalid="ignore"):
        lo = np.minimum.reduceat(y, starts, axis=0)
        hi = np.maximum.reduceat(y, starts, axis=0)
        # which extreme comes first in each run, per column
        idx = np.arange(n)[:, None] * np.ones((1, y.shape[1]), dtype=np.int64)
        is_lo = y == np.repeat(lo, ends - starts, axis=0)
        is_hi = y == np.repeat(hi, ends - starts, axis=0)
        big = np.iinfo(np.int64).max
        first_lo = np.minimum.reduceat(np.where(is_lo, idx, big), starts, axis=0)
        first_hi = np.minimum.reduceat(np.where(is_hi, idx, big), starts, axis=0)
    lo_first = first_lo <= first_hi
    y_d = np.empty((2 * buckets, y.shape[1]))
    y_d[0::2] = np.where(lo_first, lo, hi)
    y_d[1::2] = np.where(lo_first, hi, lo)
    t_d = np.empty(2 * buckets)
    t_d[0::2] = t[starts]
    t_d[1::2] = t[ends - 1]
    return t_d, y_d


def _series(res: Any) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    cols = [res.x[:, i] * f for _, i, _, f in OUTPUTS]
    cols += [res.u[:, j] for j in range(3)] + [res.Lhat[:, j] for j in range(3)]
    t_d, y_d = decimate_minmax(res.t, np.column_stack(cols))
    out = {"t": t_d}
    for j, name in enumerate(PLOTTED):
        out[name] = y_d[:, j]
    targets = {name: float(res.ref[i] * f) for name, i, _, f in OUTPUTS}
    return out, targets


def run_side(setting: Mapping[str, Any], side: str) -> SideView:
    """Build the scenario of ``side``, simulate it and return its :class:`SideView`.

    Never raises for a bad setting: a refused setting gives ``status="invalid"`` with the
    validator's message; a diverged run keeps its samples and the simulator's message; an
    unexpected error is logged with its traceback (server side) and reported in one line.

    Parameters
    ----------
    setting : mapping
        A setting of :mod:`telecrane.explore.settings`.
    side : {"a", "b"}
        Which controller.

    Returns
    -------
    SideView
        Status, message, scenario, full result, decimated series and targets (display units:
        :data:`OUTPUTS`), metrics frames, crane frames and the scenario's TOML text.
    """
    from telecrane.explore.settings import scenario_for
    from telecrane.simulation import simulate

    t0 = time.perf_counter()
    ctrl = str(setting.get(f"{side}.controller", ""))
    try:
        scn = scenario_for(setting, side)
    except (ConfigError, ValueError, TypeError) as exc:
        return SideView(side, "invalid", str(exc), controller=ctrl)
    try:
        # mismatch=False: the page never shows result.H (the lumped mismatch), so its extra
        # compiled pass over the samples is skipped; every other number is the same
        res = simulate(scn, mismatch=False)
    except (ConfigError, ValueError) as exc:
        return SideView(side, "invalid", str(exc), scenario=scn)
    except Exception as exc:  # a page never shows a traceback
        _LOG.exception("explore: the simulation of side %s failed", side)
        return SideView(side, "invalid", f"internal error ({type(exc).__name__}): {exc}", scn)
    from telecrane import metrics

    series, targets = _series(res) if res.n >= 1 else ({}, {})
    frames = [metrics.output_metrics(res), metrics.input_metrics(res)] if res.ok else []
    crane_xy = crane_frames(scn.plant, res.t, res.x) if res.n >= 1 else None
    seconds = time.perf_counter() - t0
    toml = scenario_toml(scn)
    return SideView(side, res.status, res.message, scn, res, series, targets, seconds, toml,
                    frames, ctrl, crane_xy)  # fmt: skip


def crane_frames(params: Any, t: np.ndarray, x: np.ndarray, dt: float = FRAME_DT) -> np.ndarray:
    """The crane's polylines at ``t = 0, dt, 2 dt, ...`` up to the last sample.

    Each frame is the pose of the sample nearest its time, drawn by
    :func:`telecrane.crane.geometry.crane_geometry`; the shapes of :data:`CRANE_SHAPES` are
    stacked in order. Returns an array (n_frames, n_points, 2) [m].
    """
    from telecrane.crane.geometry import crane_geometry

    n_frames = math.floor(float(t[-1]) / dt + 1e-9) + 1
    half = 0.5 * (t[1] - t[0]) if t.size > 1 else 0.0
    idx = np.clip(np.searchsorted(t, np.arange(n_frames) * dt - half), 0, t.size - 1)
    out = []
    for k in idx:
        lines = crane_geometry(params, x[k, :5]).polylines()
        out.append(np.vstack([lines[name] for name in CRANE_SHAPES]))
    return np.array(out)


def scenario_toml(scn: Any) -> str:
    """The text of :func:`telecrane.config.dump_scenario` for ``scn`` (a resolved TOML file)."""
    from telecrane.config import dump_scenario

    with tempfile.TemporaryDirectory(prefix="telecrane-explore-") as tmp:
        path = Path(tmp) / "scenario.toml"
        dump_scenario(scn, path, description=f"telecrane explore: {scn.name}")
        return path.read_text(encoding="utf-8")


def run_pair(setting: Mapping[str, Any]) -> dict[str, SideView]:
    """Both sides, A in the calling thread and B in a second one (the loops release the GIL)."""
    out: dict[str, SideView] = {}

    def work(side: str) -> None:
        out[side] = run_side(setting, side)

    th = threading.Thread(target=work, args=("b",), name="telecrane-explore-b", daemon=True)
    th.start()
    work("a")
    th.join()
    return out


def page_columns(views: Mapping[str, SideView]) -> dict[str, np.ndarray]:
    """All plotted columns of all sides in one table (one data source: one redraw per run).

    Columns ``t_<side>`` and ``<name>_<side>`` for every name of :data:`PLOTTED`. Sides of
    different lengths (a diverged run) are padded with NaN, where a line simply stops. The
    targets are in :func:`target_columns` (two points per line, not one per sample).
    """
    length = max([2, *(v.series["t"].size for v in views.values() if v.series)])
    out: dict[str, np.ndarray] = {}
    for side, view in views.items():
        for name in ("t", *PLOTTED):
            col = np.full(length, np.nan)
            if view.series:
                col[: view.series[name].size] = view.series[name]
            out[f"{name}_{side}"] = col
    return out


def target_columns(views: Mapping[str, SideView]) -> dict[str, np.ndarray]:
    """The dashed target lines: two points per side and output, at the first and last time.

    Columns ``t_<side>`` (the first and the last plotted time) and ``<name>_target_<side>``
    (the constant target, display units) for the five outputs; NaN for a side without samples.
    """
    out: dict[str, np.ndarray] = {}
    for side, view in views.items():
        has = bool(view.series) and view.series["t"].size > 0
        t = view.series["t"] if has else None
        out[f"t_{side}"] = np.array([t[0], t[-1]]) if has else np.full(2, np.nan)
        for name, *_ in OUTPUTS:
            out[f"{name}_target_{side}"] = np.full(2, view.targets[name] if has else np.nan)
    return out


#: Padding of a plot's value range on either side, as a fraction of the data's span.
RANGE_PADDING = 0.05


def plot_ranges(
    series: Mapping[str, np.ndarray], targets: Mapping[str, np.ndarray]
) -> dict[str, tuple[float, float]]:
    """The value range of each plot of :data:`PLOTTED`, from every line drawn on it.

    ``series`` are the columns of :func:`page_columns`, ``targets`` those of
    :func:`target_columns`. The range spans the finite values of both sides (and the targets of
    an output) padded by :data:`RANGE_PADDING` of the span on either side; a flat line gets
    +-1 around its value (+-5 % of it when that is larger), and a plot without a finite
    value gets (0, 1). Computed once on the server, the page sets it with the data, so the
    browser neither rescans every line nor paints the plot a second time for a new range.
    """
    sides = sorted({k.rpartition("_")[2] for k in series if k.startswith("t_")})
    out: dict[str, tuple[float, float]] = {}
    for name in PLOTTED:
        cols = [series[f"{name}_{s}"] for s in sides]
        cols += [targets[k] for k in (f"{name}_target_{s}" for s in sides) if k in targets]
        vals = np.concatenate([np.asarray(c, dtype=float) for c in cols]) if cols else np.zeros(0)
        vals = vals[np.isfinite(vals)]
        if vals.size == 0:
            out[name] = (0.0, 1.0)
            continue
        lo, hi = float(vals.min()), float(vals.max())
        if hi - lo > 1e-12 * max(1.0, abs(lo), abs(hi)):
            pad = RANGE_PADDING * (hi - lo)
        else:
            pad = max(1.0, 0.05 * abs(lo))
        out[name] = (lo - pad, hi + pad)
    return out


def _fmt(v: float) -> str:
    if v is None or not math.isfinite(v):
        return "inf" if v == math.inf else "-"
    return f"{v:.4g}"


def metric_rows(views: Mapping[str, SideView]) -> dict[str, list]:
    """Columns of the metrics table: metric, output, unit, then the value of each side.

    ``a`` and ``b`` hold the floats (NaN for a side without a finished run); ``a_text`` and
    ``b_text`` the shown text. Values and units are those of :mod:`telecrane.metrics` computed
    on the full run in :func:`run_side` (units from ``frame.attrs``).
    """
    rows: dict[str, list] = {"metric": [], "output": [], "unit": []}
    frames = {side: view.frames for side, view in views.items() if view.frames}
    template = frames[next(iter(frames))] if frames else None
    for side in views:
        rows[side] = []
        rows[f"{side}_text"] = []
    if template is None:
        return rows
    for k, frame in enumerate(template):
        units = frame.attrs["units"]
        for m in frame.index:
            for o in frame.columns:
                rows["metric"].append(m)
                rows["output"].append(o)
                rows["unit"].append(units[m][o])
                for side in views:
                    v = float(frames[side][k].loc[m, o]) if side in frames else math.nan
                    rows[side].append(v)
                    rows[f"{side}_text"].append(_fmt(v))
    return rows


class LatestRunner:
    """Runs ``fn(arg)`` in a worker thread, at most one at a time, delivering only the latest.

    :meth:`submit` while a run is in flight replaces any waiting argument (intermediate
    settings are dropped). When a run ends and a newer argument waits, that result is stale:
    it is dropped and the newer argument starts. ``deliver(arg, result)`` is called from the
    worker thread for fresh results only (the caller hands it over to its event loop).
    """

    def __init__(self, fn: Callable[[Any], Any], deliver: Callable[[Any, Any], None]) -> None:
        self._fn = fn
        self._deliver = deliver
        self._lock = threading.Lock()
        self._busy = False
        self._pending: Any = None
        self._has_pending = False
        self.started = 0
        self.delivered = 0
        self.dropped = 0

    def submit(self, arg: Any) -> None:
        """Run ``arg`` now, or after the run in flight (replacing any waiting argument)."""
        with self._lock:
            if self._busy:
                self._pending, self._has_pending = arg, True
                return
            self._busy = True
            self.started += 1
        threading.Thread(target=self._work, args=(arg,), daemon=True).start()

    @property
    def busy(self) -> bool:
        """True while a run is in flight."""
        with self._lock:
            return self._busy

    def _work(self, arg: Any) -> None:
        while True:
            try:
                result = self._fn(arg)
            except Exception as exc:  # delivered as a result, never lost
                _LOG.exception("explore: a run failed")
                result = exc
            with self._lock:
                if self._has_pending:
                    arg, self._pending, self._has_pending = self._pending, None, False
                    self.dropped += 1
                    self.started += 1
                    continue
                self._busy = False
                self.delivered += 1
            self._deliver(arg, result)
            return
