"""The animated figure: crane side views to scale and the five outputs, updated in place.

A :class:`Scene` draws everything that does not move once (turntable, drum, the target pose as a
dashed ghost, axes, targets, the faint full traces, wind and fault marks) and keeps that picture
as the background. For each frame it restores the background, draws the moving shapes of the
crane with Agg (boom sections, cylinder, rope, payload, drum spoke, force arrows: blitting, so
only these few artists are rasterised) and adds the clock, the values, the traces up to t and
the status with Pillow (:mod:`telecrane.animation.overlay`).

Force arrows: ``Mh`` tangent to the drum at its top, ``Fl`` along the cylinder at K (I -> K
positive), ``Fe`` along the boom beside the top section (outward positive). An arrow of
:data:`ARROW_LENGTH` metres stands for the actuator limit ``u_max`` when the scenarios set a
finite one for every input, else for the largest ``|u|`` of the runs shown (the legend says
which); one scale for all runs, so compared runs are comparable.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from telecrane.animation.overlay import TextSlot, Trace
from telecrane.crane.geometry import TOP_HALF_WIDTH, CraneGeometry, crane_geometry
from telecrane.crane.params import CraneParams
from telecrane.errors import ConfigError

__all__ = ["ARROW_LENGTH", "OUTPUTS", "ForceScale", "Scene", "force_scale", "run_params"]

#: Drawn length [m] of a force arrow at full scale (the limit, or the largest |u|).
ARROW_LENGTH: float = 3.0
#: The five outputs: (state name, symbol, factor from SI, unit) - angles psi, theta in deg.
OUTPUTS: tuple[tuple[str, str, float, str], ...] = (
    ("phi", "\u03c6", 1.0, "rad"),
    ("psi", "\u03c8", 180.0 / math.pi, "deg"),
    ("q", "q", 1.0, "m"),
    ("s", "s", 1.0, "m"),
    ("theta", "\u03b8", 180.0 / math.pi, "deg"),
)
_LABELS = ("$\\varphi$ [rad]", "$\\psi$ [deg]", "$q$ [m]", "$s$ [m]", "$\\theta$ [deg]")
_RUN_COLORS = ("#1f5fa8", "#c0392b")
_FORCE_COLOR = "#b03a2e"
_INPUTS = ("Mh", "Fl", "Fe")
#: Left edge [m] of every side view: the values box sits there, behind the pivot.
_BOX_LEFT = -9.0


def run_params(res: Any) -> CraneParams:
    """The true plant's parameters of a run (``scenario["plant"]``; Table 1 when absent)."""
    scn = getattr(res, "scenario", None) or {}
    plant = scn.get("plant") if isinstance(scn, dict) else None
    if not isinstance(plant, dict):
        return CraneParams()
    try:
        return CraneParams(**plant)
    except (TypeError, ValueError) as exc:
        raise ConfigError(
            f"the run's scenario.json 'plant' does not describe a crane ({exc}); re-run the "
            "simulation with this version of telecrane."
        ) from None


@dataclass(frozen=True)
class ForceScale:
    """What a full-length force arrow stands for, per input ``[Mh, Fl, Fe]``.

    Attributes
    ----------
    full : ndarray, shape (3,)
        The force (N m, N, N) drawn as :data:`ARROW_LENGTH` metres (> 0).
    source : str
        ``"limits"`` (the scenarios' ``u_max``) or ``"run"`` (the largest ``|u|`` shown).
    """

    full: np.ndarray
    source: str

    def lengths(self, u: Any) -> np.ndarray:
        """Signed arrow lengths [m] (3,) of the inputs ``u`` (3,), clipped to 1.5 full scale."""
        return ARROW_LENGTH * np.clip(np.asarray(u, dtype=float) / self.full, -1.5, 1.5)


def force_scale(runs: Sequence[Any]) -> ForceScale:
    """The common arrow scale of ``runs``: their finite ``limits.u_max``, else their max |u|."""
    lim = np.zeros(3)
    for r in runs:
        scn = getattr(r, "scenario", None) or {}
        limits = scn.get("limits") if isinstance(scn, dict) else None
        u_max = limits.get("u_max") if isinstance(limits, dict) else None
        if u_max is not None:
            arr = np.broadcast_to(np.asarray(u_max, dtype=float), (3,))
            lim = np.maximum(lim, np.where(np.isfinite(arr), np.abs(arr), 0.0))
    if np.all(lim > 0):
        return ForceScale(lim, "limits")
    peak = np.zeros(3)
    for r in runs:
        u = np.asarray(r.u, dtype=float)
        if u.size:
            peak = np.maximum(peak, np.where(np.isfinite(u), np.abs(u), 0.0).max(axis=0))
    return ForceScale(np.where(peak > 0, peak, 1.0), "run")


def arrows(geo: CraneGeometry, lengths: Any) -> tuple[np.ndarray, np.ndarray]:
    """Bases (3, 2) and vectors (3, 2) [m] of the Mh, Fl and Fe arrows at one pose."""
    psi = float(geo.q[1])
    e_r = np.array([math.cos(psi), math.sin(psi)])
    e_t = np.array([-math.sin(psi), math.cos(psi)])
    cyl = geo.cylinder[1] - geo.cylinder[0]
    e_c = cyl / max(float(np.linalg.norm(cyl)), 1e-12)
    top_of_drum = geo.drum_centre + np.array([0.0, geo.drum_radius])
    beside_top = geo.points["top_start"] + (TOP_HALF_WIDTH + 0.45) * e_t
    bases = np.array([top_of_drum, geo.points["K"], beside_top])
    # the drum spoke turns clockwise for phi > 0, so at the drum's top +Mh points to +x
    dirs = np.array([[1.0, 0.0], e_c, e_r])
    return bases, dirs * np.asarray(lengths, dtype=float)[:, None]


def _events(res: Any) -> tuple[tuple[float, float] | None, list[tuple[str, float, float]]]:
    """Wind window and the (input, onset, end) of each fault of a run's scenario."""
    scn = getattr(res, "scenario", None) or {}
    w = scn.get("wind") if isinstance(scn, dict) else None
    wind = None
    if isinstance(w, dict) and w.get("scale", 1.0) != 0 and "t_on" in w and "t_off" in w:
        wind = (float(w["t_on"]), float(w["t_off"]))
    f = scn.get("faults") if isinstance(scn, dict) else None
    faults = []
    if isinstance(f, dict) and "t_on" in f:
        on = np.broadcast_to(np.asarray(f["t_on"], dtype=float), (3,))
        off = np.broadcast_to(np.asarray(f.get("t_off", math.inf), dtype=float), (3,))
        faults = [(_INPUTS[i], float(on[i]), float(off[i])) for i in range(3)]
    return wind, faults


class _CranePanel:
    """One run's side view: static parts drawn once, moving parts updated in place."""

    def __init__(self, ax: Any, params: CraneParams, geos: list[CraneGeometry], res: Any,
                 title: str, scale: ForceScale, bounds: tuple[float, ...], font: float,
                 color: str) -> None:  # fmt: skip
        from matplotlib.patches import Circle, Polygon

        self.ax, self.geos, self.scale, self.res = ax, geos, scale, res
        g0 = geos[0]
        ax.fill(*g0.frame.T, color="0.92", ec="0.6", lw=0.8, zorder=0)
        ax.add_patch(Circle(tuple(g0.drum_centre), g0.drum_radius, fc="0.8", ec="k", zorder=1))
        ax.plot([0.0], [0.0], "o", color="k", ms=3, zorder=6)
        ref = np.asarray(res.ref, dtype=float)
        if ref.shape == (5,) and np.all(np.isfinite(ref)):
            gh = crane_geometry(params, ref)
            kw = {"fc": "none", "ec": "0.55", "lw": 0.8, "ls": "--", "zorder": 1}
            ax.add_patch(Polygon(gh.base, closed=True, **kw))
            ax.add_patch(Polygon(gh.top, closed=True, **kw))
            ax.plot(*gh.cylinder.T, color="0.6", lw=1.0, ls="--", zorder=1)
            ax.plot(*gh.rope.T, color="0.6", lw=0.8, ls="--", zorder=1)
            ax.plot(*gh.payload, "s", mfc="none", mec="0.55", ms=7, zorder=1)
        ax.set_xlim(bounds[0], bounds[1])
        ax.set_ylim(bounds[2], bounds[3])
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(title, fontsize=font + 1, color=color)
        ax.tick_params(labelsize=font - 1)
        ax.set_xlabel("x [m]", fontsize=font, labelpad=1)
        ax.set_ylabel("y [m] (boom pivot at 0)", fontsize=font, labelpad=1)
        ax.grid(alpha=0.2)
        src = "actuator limit" if scale.source == "limits" else "largest |u| shown"
        ax.text(0.01, 0.01, f"arrows: {ARROW_LENGTH:g} m = {src}; dashed: target pose",
                transform=ax.transAxes, fontsize=font - 2, color="0.3", va="bottom")  # fmt: skip
        anim = {"animated": True}
        self.base = ax.add_patch(Polygon(g0.base, closed=True, fc="#f2c14e", ec="k", lw=0.8,
                                         zorder=2, **anim))  # fmt: skip
        self.top = ax.add_patch(Polygon(g0.top, closed=True, fc="#e07a1f", ec="k", lw=0.8,
                                        zorder=3, **anim))  # fmt: skip
        (self.cyl,) = ax.plot(*g0.cylinder.T, color="#3a6ea5", lw=3.5, solid_capstyle="round",
                              zorder=1.5, **anim)  # fmt: skip
        (self.rope,) = ax.plot(*g0.rope.T, color="k", lw=1.0, zorder=4, **anim)
        (self.load,) = ax.plot(*g0.payload, "s", color="#5b8c3a", mec="k", ms=8, zorder=5,
                               **anim)  # fmt: skip
        (self.spoke,) = ax.plot(*g0.drum_spoke.T, color="0.2", lw=1.2, zorder=2, **anim)
        bases, vecs = arrows(g0, np.zeros(3))
        self.quiver = ax.quiver(*bases.T, *vecs.T, angles="xy", scale_units="xy", scale=1.0,
                                color=_FORCE_COLOR, width=0.006, zorder=6, **anim)  # fmt: skip
        self.artists = [self.base, self.top, self.cyl, self.rope, self.load, self.spoke,
                        self.quiver]  # fmt: skip
        self.values = TextSlot(ax.transAxes, (0.02, 0.98), "la", "k", font, mono=True, box=True)
        self.status = TextSlot(ax.transAxes, (0.98, 0.98), "ra", "#a02020", font, bold=True)
        self.labels = [TextSlot(ax.transData, (0.0, 0.0), "mm", _FORCE_COLOR, font - 1.5)
                       for _ in _INPUTS]  # fmt: skip
        self.wind, self.faults = _events(res)
        # a diverged run stops at its last finite sample, at or just before t_fail
        t_fail = float(getattr(res, "t_fail", math.nan))
        self.t_fail = t_fail
        self.t_stop = min(t_fail, float(res.t[-1])) if math.isfinite(t_fail) else math.nan

    @property
    def slots(self) -> list[TextSlot]:
        return [self.values, self.status, *self.labels]

    def update(self, i: int, t: float, x: np.ndarray, u: np.ndarray, height: int) -> None:
        """Move the shapes to frame ``i`` and set the texts (values at time ``t``)."""
        g = self.geos[i]
        self.base.set_xy(g.base)
        self.top.set_xy(g.top)
        self.cyl.set_data(*g.cylinder.T)
        self.rope.set_data(*g.rope.T)
        self.load.set_data([g.payload[0]], [g.payload[1]])
        self.spoke.set_data(*g.drum_spoke.T)
        u = np.nan_to_num(u)
        bases, vecs = arrows(g, self.scale.lengths(u))
        self.quiver.set_offsets(bases)
        self.quiver.set_UVC(vecs[:, 0], vecs[:, 1])
        tips = self.ax.transData.transform(bases + vecs * (1.0 + 0.5 / ARROW_LENGTH))
        for slot, name, tip in zip(self.labels, _INPUTS, tips, strict=True):
            slot.text = name
            slot.move_to(tip[0], height - tip[1])
        lines = [f"t = {t:6.2f} s", "    now      target"]
        for j, (_, sym, factor, unit) in enumerate(OUTPUTS):
            target = self.res.ref[j] * factor
            lines.append(f"{sym} {x[j] * factor:8.3f} {target:8.3f} {unit}")
        for name, v, unit in zip(_INPUTS, u / 1e3, ("kN m", "kN", "kN"), strict=True):
            lines.append(f"{name} {v:8.1f} {unit}")
        self.values.text = "\n".join(lines)
        status = []
        if math.isfinite(self.t_stop) and t >= self.t_stop:
            status.append(f"diverged at t = {self.t_fail:.2f} s")
        if self.wind is not None and self.wind[0] <= t < self.wind[1]:
            status.append("wind")
        on = [name for name, lo, hi in self.faults if lo <= t <= hi]
        if on:
            status.append("fault: " + ", ".join(on))
        self.status.text = "\n".join(status)


def _bounds(geos: Sequence[CraneGeometry]) -> tuple[float, float, float, float]:
    """Axis limits holding every drawn pose, the arrows' reach and the values box."""
    allp = np.vstack([np.vstack([g.base, g.top, g.rope, g.frame, g.cylinder]) for g in geos])
    lo = allp.min(axis=0) - 0.5 * ARROW_LENGTH
    hi = allp.max(axis=0) + 0.5 * ARROW_LENGTH
    # room on the upper left (behind the pivot, where the boom never is) for the values box
    return min(float(lo[0]), _BOX_LEFT), float(hi[0]), float(lo[1]), float(hi[1])


class Scene:
    """The animated figure of one or two runs at given frame times (see the module docstring).

    Parameters
    ----------
    runs : sequence of SimulationResult
        One run, or two drawn side by side (``--compare``).
    labels : sequence of str
        A title for each run.
    times : ndarray, shape (m,)
        Frame times [s].
    states : sequence of ndarray, shape (m, 10)
        Each run's state at the frame times.
    inputs : sequence of ndarray, shape (m, 3)
        Each run's inputs at the frame times.
    scale : float
        Figure size factor (1: 960 x 544 px for one run, 1280 x 544 for two).
    """

    def __init__(self, runs: Sequence[Any], labels: Sequence[str], times: np.ndarray,
                 states: Sequence[np.ndarray], inputs: Sequence[np.ndarray],
                 scale: float = 1.0) -> None:  # fmt: skip
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        n = len(runs)
        self.times, self.states, self.inputs, self.runs = times, states, inputs, runs
        self.fig = Figure(figsize=(9.6 if n == 1 else 12.8, 5.44), dpi=100 * scale)
        self.canvas = FigureCanvasAgg(self.fig)
        font = 8.0
        split = 0.58 if n == 1 else 0.69
        params = [run_params(r) for r in runs]
        self.geos = [
            [crane_geometry(p, x) for x in st] for p, st in zip(params, states, strict=True)
        ]
        fscale = force_scale(runs)
        b = np.array([_bounds(g) for g in self.geos])
        common = (b[:, 0].min(), b[:, 1].max(), b[:, 2].min(), b[:, 3].max())
        w = split / n
        self.panels = []
        for k in range(n):
            ax = self.fig.add_axes((0.055 + k * w, 0.08, w - 0.065, 0.86))
            self.panels.append(_CranePanel(ax, params[k], self.geos[k], runs[k], labels[k],
                                           fscale, common, font, _RUN_COLORS[k]))  # fmt: skip
        gs = self.fig.add_gridspec(5, 1, left=split + 0.04, right=0.985, top=0.94, bottom=0.08,
                                   hspace=0.12)  # fmt: skip
        self._traces(gs, font)
        self.animated = [a for p in self.panels for a in p.artists]
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)
        height = self.size[1]
        for slot in (s for p in self.panels for s in p.slots):
            slot.resolve(height, self.fig.dpi)
        for tr in self.traces:
            tr.resolve(self.times, height)
        self._line_px = max(1, round(1.2 * self.fig.dpi / 72.0))

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) of a frame in pixels."""
        w, h = self.canvas.get_width_height()
        return int(w), int(h)

    def _traces(self, gs: Any, font: float) -> None:
        """The five output panels: static parts now, the moving traces drawn by Pillow later."""
        from telecrane.plotting import _mark_events, decimate

        self.traces: list[Trace] = []
        t = self.times
        axes: list[Any] = []
        for j, (_, _, factor, _) in enumerate(OUTPUTS):
            ax = self.fig.add_subplot(gs[j, 0], sharex=axes[0] if axes else None)
            axes.append(ax)
            _mark_events(ax, self.runs)
            for k, run in enumerate(self.runs):
                col = _RUN_COLORS[k]
                if np.isfinite(run.ref[j]):
                    ax.axhline(float(run.ref[j]) * factor, color=col, ls="--", lw=0.7, alpha=0.7)
                y = self.states[k][:, j] * factor
                ax.plot(*decimate(t, y), color=col, lw=0.6, alpha=0.25)
                self.traces.append(Trace(ax, y, col))
            ax.set_ylabel(_LABELS[j], fontsize=font - 0.5, labelpad=1)
            ax.tick_params(labelsize=font - 1.5, pad=1)
            ax.grid(alpha=0.2)
            if j < len(OUTPUTS) - 1:
                ax.tick_params(labelbottom=False)
        axes[0].set_title("outputs (dashed: targets; shaded: wind; dotted: fault onsets)",
                          fontsize=font - 0.5)  # fmt: skip
        axes[-1].set_xlabel("t [s]", fontsize=font)
        axes[0].set_xlim(float(t[0]), float(t[-1]) if t[-1] > t[0] else float(t[0]) + 1.0)

    def render(self, i: int) -> Any:
        """The frame at index ``i`` as an RGB :class:`PIL.Image.Image`."""
        from PIL import Image, ImageDraw

        t = float(self.times[i])
        w, h = self.size
        self.canvas.restore_region(self.background)
        for k, panel in enumerate(self.panels):
            panel.update(i, t, self.states[k][i], self.inputs[k][i], h)
        for a in self.animated:
            a.axes.draw_artist(a)
        img = Image.frombuffer("RGBA", (w, h), self.canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        img = img.convert("RGB")
        draw = ImageDraw.Draw(img)
        for tr in self.traces:
            tr.draw(draw, i, self._line_px)
        for p in self.panels:
            for slot in p.slots:
                slot.draw(draw)
        return img

    def render_array(self, i: int) -> np.ndarray:
        """The frame at index ``i`` as an RGB array (height, width, 3) of uint8."""
        return np.asarray(self.render(i))

    def close(self) -> None:
        """Release the figure."""
        self.fig.clear()
