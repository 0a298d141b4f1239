"""Animations of saved runs: the crane to scale, the force arrows and the five outputs.

``telecrane animate RUN_DIR --out FILE.gif|.mp4`` (and :func:`animate`) reads a run folder
written by ``telecrane simulate`` or ``telecrane reproduce`` (``runs/<id>/``), samples it at
``fps`` frames per second of video, ``speed`` seconds of simulated time per second of video,
and draws each frame with :class:`telecrane.animation.scene.Scene`: the side view from
:func:`telecrane.crane.geometry.crane_geometry` (the model's own kinematics), the target pose
as a dashed ghost, the force arrows scaled to the actuator limits (or to the run's largest
force when the scenario sets none), the clock and the five outputs with their targets. Two
runs (``compare``) are drawn side by side with their outputs overlaid.

A sweep folder holds no time series (only the metrics of every draw; ``worst_cases.csv``
names the draw, seed and inputs of the worst runs): :func:`load_run` says so, and
:func:`telecrane.animation.sweep_case.sweep_case` rebuilds and re-simulates one of its runs
(``telecrane animate SWEEP_DIR --draw N --controller LABEL``).

GIF is written with Pillow (a dependency, through matplotlib); MP4 needs imageio-ffmpeg, the
optional extra ``telecrane[anim]``.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from telecrane.errors import ConfigError

__all__ = [
    "AnimationOptions",
    "AnimationSummary",
    "RunFolderError",
    "animate",
    "frame_times",
    "load_run",
    "report_animation",
    "sample_run",
]


#: Most frames one animation may have (about 33 minutes of video at 25 fps).
MAX_FRAMES = 50_000


class RunFolderError(ConfigError):
    """A path given as a run folder is missing or holds no saved run."""


@dataclass(frozen=True)
class AnimationOptions:
    """How a run is turned into frames.

    Examples
    --------
    >>> AnimationOptions(fps=10, speed=3.0).fps
    10.0
    """

    fps: float = 25.0
    """Frames per second of video [1/s], > 0."""
    speed: float = 1.0
    """Simulated seconds per second of video [-], > 0 (2: twice as fast as real time)."""
    start: float | None = None
    """First simulated time shown [s]; None: the run's start."""
    end: float | None = None
    """Last simulated time shown [s]; None: the run's end (the longer run's when comparing)."""
    scale: float = 1.0
    """Frame size factor [-] in [0.3, 3] (1: 960 x 544 px, 1280 x 544 with two runs)."""

    def __post_init__(self) -> None:
        c = type(self).__name__
        for name in ("fps", "speed", "scale"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ConfigError(f"{c}.{name}: expected a finite number, got {v!r}.")
            object.__setattr__(self, name, float(v))
        if not self.fps > 0:
            raise ConfigError(f"{c}.fps: expected frames per second > 0 (e.g. 25), got {self.fps}.")
        if not self.speed > 0:
            raise ConfigError(
                f"{c}.speed: expected a speed-up > 0 (e.g. 1 or 2), got {self.speed}."
            )
        if not 0.3 <= self.scale <= 3.0:
            raise ConfigError(f"{c}.scale: expected a size factor in [0.3, 3], got {self.scale}.")
        for name in ("start", "end"):
            v = getattr(self, name)
            if v is not None and (
                isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v)
            ):
                raise ConfigError(f"{c}.{name}: expected a time in s or None, got {v!r}.")
        if self.start is not None and self.end is not None and not self.end > self.start:
            raise ConfigError(
                f"{c}: expected end > start, got start = {self.start} s, end = {self.end} s."
            )


@dataclass(frozen=True)
class AnimationSummary:
    """What :func:`animate` wrote.

    Attributes
    ----------
    path : Path
        The file written.
    n_frames : int
        Frames rendered (a GIF stores identical consecutive frames once, with a longer delay).
    size : tuple of int
        (width, height) in pixels.
    t_span : tuple of float
        First and last simulated time shown [s].
    seconds : float
        Wall-clock time of rendering and writing [s].
    """

    path: Path
    n_frames: int
    size: tuple[int, int]
    t_span: tuple[float, float]
    seconds: float


def load_run(path: str | Path) -> Any:
    """Read a saved run folder (:meth:`telecrane.results.SimulationResult.load`), clearly.

    Raises
    ------
    RunFolderError
        The folder is missing, is a file, is a sweep or reproduce output folder (the message
        says where the run folders are) or holds no time series.
    """
    from telecrane.results import SimulationResult

    p = Path(path)
    if not p.exists():
        raise RunFolderError(
            f"{p}: no such folder; expected a run folder written by "
            "`telecrane simulate --out DIR` (or reproduce's runs/<id>/)."
        )
    if not p.is_dir():
        raise RunFolderError(
            f"{p}: is a file; expected a run folder (with timeseries.parquet or "
            "timeseries.csv, result.json, scenario.json)."
        )
    if (p / "sweep.json").exists():
        raise RunFolderError(
            f"{p}: is a sweep folder, which saves the metrics of every draw but no time series; "
            "add --draw N (and --controller LABEL) to re-simulate one of its runs, e.g. a draw "
            "of worst_cases.csv."
        )
    has_series = (p / "timeseries.parquet").exists() or (p / "timeseries.csv").exists()
    if not has_series and (p / "runs").is_dir():
        ids = sorted(d.name for d in (p / "runs").iterdir() if d.is_dir())[:4]
        example = p / "runs" / (ids[0] if ids else "<id>")
        raise RunFolderError(
            f"{p}: is a reproduce folder; animate one of its runs, e.g. {example} "
            f"(first ids: {', '.join(ids)})."
        )
    if not has_series:
        raise RunFolderError(
            f"{p}: not a run folder (no timeseries.parquet or timeseries.csv); expected the "
            "--out folder of `telecrane simulate`."
        )
    try:
        res = SimulationResult.load(p)
    except (ValueError, KeyError, OSError) as exc:
        raise RunFolderError(f"{p}: cannot read the saved run: {exc}") from None
    if res.n < 1:
        raise RunFolderError(f"{p}: the time series is empty.")
    return res


def frame_times(t0: float, t1: float, fps: float, speed: float) -> np.ndarray:
    """Frame times ``t0 + k speed / fps`` [s], k = 0, 1, ... while <= t1, then t1 itself.

    The last frame shows the end of the window even off the grid (the state at which a
    diverged run stopped).
    """
    dt = speed / fps
    n = max(math.floor((t1 - t0) / dt + 1e-9) + 1, 1)
    times = t0 + dt * np.arange(n)
    if t1 - times[-1] > 1e-9 * max(1.0, abs(t1)):
        times = np.append(times, t1)
    return times


def sample_run(res: Any, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """States (m, 10) and inputs (m, 3) of ``res`` at ``times``, linearly interpolated.

    Outside the run's time span (a run that diverged, or the shorter of two) the first or last
    sample is held. Non-finite samples are skipped (the last finite one is held).
    """
    t = np.asarray(res.t, dtype=float)
    ok = np.isfinite(t) & np.all(np.isfinite(res.x), axis=1)
    t, x, u = t[ok], res.x[ok], np.nan_to_num(res.u[ok])
    if t.size == 0:
        raise RunFolderError("the run holds no finite sample to draw.")
    xs = np.column_stack([np.interp(times, t, x[:, j]) for j in range(x.shape[1])])
    us = np.column_stack([np.interp(times, t, u[:, j]) for j in range(3)])
    return xs, us


def _label(res: Any, path: Any) -> str:
    scn = getattr(res, "scenario", {}) or {}
    ctrl = scn.get("controller", {}) if isinstance(scn, dict) else {}
    name = ctrl.get("name", "?") if isinstance(ctrl, dict) else "?"
    alpha = ctrl.get("alpha") if isinstance(ctrl, dict) else None
    a = f", alpha = {alpha:g}" if isinstance(alpha, int | float) else ""
    where = Path(path).name if path is not None else scn.get("name", "run")
    return f"{name.upper()}{a} ({where})"


def _check_out(out: str | Path) -> Path:
    from telecrane.animation.writers import SUFFIXES

    p = Path(out)
    if p.suffix.lower() not in SUFFIXES:
        raise ConfigError(
            f"--out {p}: unknown suffix {p.suffix or '(none)'!r}; expected a file ending in "
            f"{' or '.join(SUFFIXES)} (e.g. --out crane.gif)."
        )
    if p.is_dir():
        raise ConfigError(
            f"--out {p}: is a folder; expected a file name such as {p / 'crane.gif'}."
        )
    if not p.parent.exists():
        raise ConfigError(f"--out {p}: the folder {p.parent} does not exist; create it first.")
    return p


def animate(
    runs: Any,
    out: str | Path,
    options: AnimationOptions | None = None,
    labels: Sequence[str | None] | None = None,
) -> AnimationSummary:
    """Render one run, or two side by side, into ``out`` (``.gif`` or ``.mp4``).

    Parameters
    ----------
    runs : SimulationResult, path, or a sequence of one or two of them
        The run(s); a path is read with :func:`load_run`.
    out : path
        The file to write; its suffix picks the format. Its folder must exist.
    options : AnimationOptions, optional
        fps, speed, time window and size (defaults: 25 fps, real time, the whole run).
    labels : sequence of str or None, optional
        Titles of the runs (None, or a None entry: controller, alpha and folder name).

    Returns
    -------
    AnimationSummary
        The path, the number of frames, their size, the time span and the wall time.
    """
    from telecrane.animation.scene import Scene
    from telecrane.animation.writers import mp4_available, palette_from, write_gif, write_mp4

    opts = options or AnimationOptions()
    items = list(runs) if isinstance(runs, list | tuple) else [runs]
    if not 1 <= len(items) <= 2:
        raise ConfigError(f"animate: expected one run or two to compare, got {len(items)}.")
    path = _check_out(out)
    if path.suffix.lower() == ".mp4" and not mp4_available():
        from telecrane.animation.writers import MP4_HINT

        raise ConfigError(MP4_HINT)
    results, names = [], []
    for r in items:
        if isinstance(r, str | Path):
            results.append(load_run(r))
            names.append(r)
        else:
            results.append(r)
            names.append(None)
    given = list(labels) if labels is not None else [None] * len(results)
    if len(given) != len(results):
        raise ConfigError(f"animate: {len(results)} runs but {len(given)} labels.")
    labels = [
        lab if lab is not None else _label(r, nm)
        for lab, r, nm in zip(given, results, names, strict=True)
    ]
    t_lo = min(float(r.t[0]) for r in results)
    t_hi = max(float(r.t[-1]) for r in results)
    t0 = t_lo if opts.start is None else opts.start
    t1 = t_hi if opts.end is None else min(opts.end, t_hi)
    if not (t_lo <= t0 < t_hi) or not t1 > t0:
        raise ConfigError(
            f"--start/--end: expected a window inside the run's [{t_lo:g}, {t_hi:g}] s, got "
            f"start = {t0:g} s, end = {t1:g} s."
        )
    n_frames = (t1 - t0) * opts.fps / opts.speed
    if n_frames > MAX_FRAMES:
        raise ConfigError(
            f"--fps/--speed: {opts.fps:g} fps at {opts.speed:g}x over {t1 - t0:g} s would be "
            f"{n_frames:.0f} frames (at most {MAX_FRAMES}); lower --fps, raise --speed or "
            "shorten --start/--end."
        )
    tic = time.perf_counter()
    times = frame_times(t0, t1, opts.fps, opts.speed)
    sampled = [sample_run(r, times) for r in results]
    scene = Scene(results, labels, times, [s[0] for s in sampled], [s[1] for s in sampled],
                  scale=opts.scale)  # fmt: skip
    # written beside the target and renamed at the end: an interrupted render leaves no
    # half file under the requested name (the suffix stays: ffmpeg picks the format by it)
    tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
    try:
        frames = (scene.render(i) for i in range(len(times)))
        if path.suffix.lower() == ".gif":
            probe = sorted({0, len(times) // 2, len(times) - 1})
            pal = palette_from([scene.render(i) for i in probe])
            n = write_gif(frames, tmp, opts.fps, len(times), pal)
        else:
            n = write_mp4(frames, tmp, opts.fps, scene.size)
        os.replace(tmp, path)
    finally:
        scene.close()
        tmp.unlink(missing_ok=True)
    return AnimationSummary(path, n, scene.size, (float(times[0]), float(times[-1])),
                            time.perf_counter() - tic)  # fmt: skip


#: The run the reproduce report animates (NFOC, alpha = 0.9, wind and faults).
REPORT_RUN = "nfoc-a0.9-wf"
#: Small on purpose (the report embeds it): 45 s in 7.5 s of video, 61 frames of 672 x 380 px.
REPORT_OPTIONS = AnimationOptions(fps=8.0, speed=6.0, scale=0.7)


def report_animation(analysis: Any, fig_dir: str | Path) -> Path | None:
    """Add a small GIF of :data:`REPORT_RUN` to a reproduce analysis' figures.

    Writes ``fig_dir/anim_nfoc_a09_wf.gif`` from ``analysis.results[REPORT_RUN]`` and appends
    ``(stem, caption, gif, None)`` to ``analysis.figures`` (the report embeds it like the other
    figures); when the run is missing or the drawing fails, a line goes to
    ``analysis.missing_figures`` instead. Returns the GIF's path or None.
    """
    stem = "anim_nfoc_a09_wf"
    res = getattr(analysis, "results", {}).get(REPORT_RUN)
    if res is None:
        analysis.missing_figures.append(f"{stem}: run {REPORT_RUN} missing")
        return None
    path = Path(fig_dir) / f"{stem}.gif"
    opts = REPORT_OPTIONS
    try:
        animate(res, path, opts, labels=[f"NFOC, alpha = 0.9, wind + faults ({REPORT_RUN})"])
    except (ValueError, RuntimeError, OSError) as exc:
        analysis.missing_figures.append(f"{stem}: failed ({type(exc).__name__}: {exc})")
        return None
    caption = (
        f"Animation of the run {REPORT_RUN} ({opts.speed:g}x real time, {opts.fps:g} fps): the "
        "crane to scale with the target pose dashed, the force arrows and the five outputs. "
        f"`telecrane animate runs/{REPORT_RUN} --out FILE.gif` (or .mp4) renders it full size."
    )
    analysis.figures.append((stem, caption, path, None))
    return path
