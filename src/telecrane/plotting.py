"""Figures of closed-loop runs (the equivalents of the paper's Figs. 2-13).

Every function reads :class:`telecrane.results.SimulationResult` objects (or anything with the
same attributes ``t, x, u, Lhat, ref, status, t_fail``) and returns a
:class:`matplotlib.figure.Figure` built without :mod:`matplotlib.pyplot`, so nothing depends on
a display or a global backend; they display in Jupyter all the same (each is a
:class:`telecrane._figure.DisplayFigure`, with a ``_repr_png_``). :func:`save_figure` writes
PNG and SVG.

Units on the axes: angles in degrees (the drum angle phi in rad, as its target is 18.26 rad),
lengths in m, the drum torque in kN m and the cylinder forces in kN. The wind pulse is shaded
and the fault onsets are drawn as dotted vertical lines (read from the run's resolved scenario
when it names them, else the paper's 20-25 s window and 25/30/32 s onsets).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "OUTPUT_LABELS",
    "figure_closed_form",
    "figure_deviation_overlay",
    "figure_inputs",
    "figure_lhat",
    "figure_output_cases",
    "figure_outputs_grid",
    "save_figure",
]

_STATE_INDEX = {"phi": 0, "psi": 1, "q": 2, "s": 3, "theta": 4}
_INPUT_INDEX = {"Mh": 0, "Fl": 1, "Fe": 2}

#: (axis label, factor from SI) of every plotted signal.
OUTPUT_LABELS: dict[str, tuple[str, float]] = {
    "phi": ("drum rotation $\\varphi$ [rad]", 1.0),
    "psi": ("boom luff $\\psi$ [deg]", 180.0 / math.pi),
    "q": ("boom extension $q$ [m]", 1.0),
    "s": ("rope length $s$ [m]", 1.0),
    "theta": ("payload swing $\\theta$ [deg]", 180.0 / math.pi),
    "Mh": ("drum torque $M_h$ [kN m]", 1e-3),
    "Fl": ("luff-cylinder force $F_l$ [kN]", 1e-3),
    "Fe": ("telescopic-cylinder force $F_e$ [kN]", 1e-3),
}
_TITLES = {
    "phi": "Rotation of the hoisting drum",
    "psi": "Luffing angle of the boom",
    "q": "Extension of the telescopic boom",
    "s": "Lifting the payload (rope length)",
    "theta": "Payload swing",
    "Mh": "Torque of the hoisting drum",
    "Fl": "Pushing force of the luff cylinder",
    "Fe": "Force of the telescopic cylinder",
}
_LHAT_LABELS = (
    "$\\hat L_\\varphi$ [N m]",
    "$\\hat L_\\psi$ [N m]",
    "$\\hat L_q$ [N]",
)
_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f")


def _figure(nrows: int, ncols: int, size: tuple[float, float]):
    from telecrane._figure import DisplayFigure

    fig = DisplayFigure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def _events(res: Any) -> tuple[tuple[float, float] | None, list[float]]:
    """Wind window and fault onsets of a run (from its scenario dict, else the paper's)."""
    scn = getattr(res, "scenario", None) or {}
    wind: tuple[float, float] | None = (20.0, 25.0)
    faults: list[float] = [25.0, 30.0, 32.0]
    w = scn.get("wind", "missing") if isinstance(scn, Mapping) else "missing"
    if w is None:
        wind = None
    elif isinstance(w, Mapping) and "t_on" in w and "t_off" in w:
        wind = (float(w["t_on"]), float(w["t_off"]))
    f = scn.get("faults", "missing") if isinstance(scn, Mapping) else "missing"
    if f is None:
        faults = []
    elif isinstance(f, Mapping):
        onsets = []
        for k, v in f.items():
            if k.startswith("t_on"):
                vals = v if isinstance(v, list | tuple) else [v]
                onsets += [float(x) for x in vals if _is_num(x)]
        if onsets:
            faults = sorted(set(onsets))
    return wind, faults


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def _mark_events(ax, runs: Sequence[Any]) -> None:
    winds = set()
    faults: set[float] = set()
    for r in runs:
        w, f = _events(r)
        if w is not None:
            winds.add(w)
        faults.update(f)
    for lo, hi in sorted(winds):
        ax.axvspan(lo, hi, color="0.85", alpha=0.5, lw=0, zorder=0)
    for tf in sorted(faults):
        ax.axvline(tf, color="0.45", ls=":", lw=0.8, zorder=0)


#: Largest number of points drawn per line (longer series are decimated by min/max per bin).
MAX_POINTS = 2500


def decimate(t: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS):
    """Reduce a series to at most ``max_points`` points keeping each bin's min and max.

    Peaks, chattering envelopes and divergences stay visible (the envelope of the drawn
    line equals that of the full series at the bin resolution), while PNG and SVG files stay
    small. Series shorter than ``max_points`` are returned unchanged.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.size
    if n <= max_points or max_points < 4:
        return t, y
    nb = max_points // 2
    size = -(-n // nb)
    pad = nb * size - n
    tp = np.concatenate([t, np.full(pad, t[-1])])
    yp = np.concatenate([y, np.full(pad, y[-1])]).reshape(nb, size)
    tb = tp.reshape(nb, size)
    with np.errstate(invalid="ignore"):
        finite = np.isfinite(yp)
        ymin = np.where(finite, yp, np.inf)
        ymax = np.where(finite, yp, -np.inf)
    i_min = np.argmin(ymin, axis=1)
    i_max = np.argmax(ymax, axis=1)
    rows = np.arange(nb)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    t_out = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    y_out = np.column_stack([yp[rows, first], yp[rows, second]]).ravel()
    return t_out, y_out


def _plot(ax, t, y, **kw):
    td, yd = decimate(t, y)
    return ax.plot(td, yd, **kw)


def _axis(name: str) -> tuple[str, float]:
    """Axis label and SI factor of a signal; unknown names are a clear error."""
    try:
        return OUTPUT_LABELS[name]
    except KeyError:
        from telecrane.errors import ConfigError

        raise ConfigError(
            f"plotting: unknown signal {name!r}; valid signals are {list(OUTPUT_LABELS)}"
        ) from None


def _signal(res: Any, name: str) -> np.ndarray:
    if name in _STATE_INDEX:
        return res.x[:, _STATE_INDEX[name]]
    if name in _INPUT_INDEX:
        return res.u[:, _INPUT_INDEX[name]]
    raise KeyError(f"unknown signal {name!r}; valid: {list(_STATE_INDEX) + list(_INPUT_INDEX)}")


def _label(res: Any, label: str) -> str:
    if getattr(res, "status", "ok") != "ok":
        tf = getattr(res, "t_fail", float("nan"))
        when = f" at t = {tf:.2f} s" if _is_num(tf) else ""
        return f"{label} (diverged{when})"
    return label


def _plot_target(ax, runs: Sequence[Any], name: str, factor: float) -> None:
    if name not in _STATE_INDEX:
        return
    targets = {float(r.ref[_STATE_INDEX[name]]) for r in runs if np.all(np.isfinite(r.ref))}
    for i, yd in enumerate(sorted(targets)):
        ax.axhline(yd * factor, color="k", ls="--", lw=0.8, label="target" if i == 0 else None)


def figure_output_cases(
    runs: Mapping[str, Any],
    name: str,
    baselines: Mapping[str, Any] | None = None,
    title: str | None = None,
    deviation_from: float = 15.0,
):
    """One output of several runs against time (Figs. 2-6 style).

    Parameters
    ----------
    runs : mapping label -> result
        The runs to overlay (e.g. ``{"alpha = 1": r1, "alpha = 0.95": r2, ...}``).
    name : {"phi", "psi", "q", "s", "theta"}
        The output.
    baselines : mapping label -> result, optional
        Undisturbed twins of ``runs`` (same keys). When given, a lower panel shows the
        deviation ``y_run - y_baseline`` for ``t >= deviation_from`` (the quantity behind Aw
        and Af).
    title : str, optional
        Figure title (default: the paper's caption of that output).
    """
    label, k = _axis(name)
    two = bool(baselines)
    fig, axes = _figure(2 if two else 1, 1, (7.0, 5.6 if two else 3.6))
    ax = axes[0, 0]
    _mark_events(ax, list(runs.values()))
    for i, (lab, r) in enumerate(runs.items()):
        _plot(
            ax,
            r.t,
            _signal(r, name) * k,
            color=_COLORS[i % len(_COLORS)],
            lw=1.3,
            label=_label(r, lab),
        )
    _plot_target(ax, list(runs.values()), name, k)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(label)
    ax.set_title(title or _TITLES[name])
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    if two:
        ax2 = axes[1, 0]
        _mark_events(ax2, list(runs.values()))
        for i, (lab, r) in enumerate(runs.items()):
            b = baselines.get(lab) if baselines else None
            if b is None:
                continue
            n = min(r.t.size, b.t.size)
            sel = r.t[:n] >= deviation_from
            dev = (_signal(r, name)[:n] - _signal(b, name)[:n]) * k
            _plot(ax2, r.t[:n][sel], dev[sel], color=_COLORS[i % len(_COLORS)], lw=1.1, label=lab)
        unit = label.split("[")[-1].rstrip("]")
        ax2.set_xlabel("time t [s]")
        ax2.set_ylabel(f"deviation from the undisturbed run [{unit}]")
        ax2.set_title("Effect of wind (shaded, 20-25 s) and faults (dotted onsets)", fontsize=9)
        ax2.grid(alpha=0.3)
        ax2.legend(fontsize=8, loc="best")
    return fig


def figure_inputs(
    runs: Mapping[str, Any],
    name: str,
    title: str | None = None,
    zoom: tuple[float, float] | None = (0.0, 1.0),
):
    """One control input of several runs (Figs. 7-9 style), with a zoom on the start-up.

    The fractional laws have a start-up peak (docs/model.md#item-17: ``w ~ v(0) t^-nu``); the
    right panel zooms on ``zoom`` (s) so the peak and the chattering are visible.
    """
    label, k = _axis(name)
    ncols = 2 if zoom else 1
    fig, axes = _figure(1, ncols, (10.0 if zoom else 7.0, 3.6))
    for j in range(ncols):
        ax = axes[0, j]
        if j == 0:
            _mark_events(ax, list(runs.values()))
        for i, (lab, r) in enumerate(runs.items()):
            t = r.t
            y = _signal(r, name) * k
            if j == 1:
                sel = (t >= zoom[0]) & (t <= zoom[1])
                t, y = t[sel], y[sel]
            _plot(ax, t, y, color=_COLORS[i % len(_COLORS)], lw=1.0, label=_label(r, lab))
        ax.set_xlabel("time t [s]")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_title(title or _TITLES[name])
            ax.legend(fontsize=8, loc="best")
        else:
            ax.set_title(f"zoom on {zoom[0]:g}-{zoom[1]:g} s (start-up)", fontsize=9)
    return fig


def figure_lhat(
    runs: Mapping[str, Any],
    title: str = "Estimator output $\\hat L(z)$ (46)",
    show_mismatch: bool = False,
):
    """The three components of the estimator output of several runs (Fig. 10 style).

    ``show_mismatch=True`` draws, dashed, the lumped mismatch ``H`` each result records
    (:mod:`telecrane.mismatch`): what ``Lhat`` estimates.
    """
    fig, axes = _figure(3, 1, (7.0, 7.0))
    for c in range(3):
        ax = axes[c, 0]
        _mark_events(ax, list(runs.values()))
        for i, (lab, r) in enumerate(runs.items()):
            color = _COLORS[i % len(_COLORS)]
            _plot(ax, r.t, r.Lhat[:, c], color=color, lw=1.0, label=_label(r, lab))
            H = getattr(r, "H", None)
            if show_mismatch and H is not None and np.any(np.isfinite(H[:, c])):
                hl = f"H (what Lhat estimates), {_label(r, lab)}" if c == 0 else None
                _plot(ax, r.t, H[:, c], color=color, lw=0.8, ls="--", alpha=0.8, label=hl)
        ax.set_ylabel(_LHAT_LABELS[c])
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    axes[0, 0].set_title(title)
    axes[0, 0].legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("time t [s]")
    return fig


def _finish_panel(ax, legend: bool) -> None:
    """Time axis label, grid and (on the first panel) the legend of a grid panel."""
    ax.set_xlabel("time t [s]")
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8, loc="best")


def _finish_grid(fig, flat, n: int, title: str | None):
    """Hide the unused panels of a grid figure and set its title; return the figure."""
    for ax in flat[n:]:
        ax.set_visible(False)
    if title:
        fig.suptitle(title)
    return fig


def figure_outputs_grid(
    runs: Mapping[str, Any],
    names: Sequence[str] = ("phi", "psi", "q", "s", "theta"),
    title: str = "",
    styles: Mapping[str, Mapping[str, Any]] | None = None,
):
    """Several outputs of several runs, one panel per output (Figs. 11-13 style)."""
    n = len(names)
    ncols = 2 if n > 2 else 1
    nrows = math.ceil(n / ncols)
    fig, axes = _figure(nrows, ncols, (10.0, 2.6 * nrows + 0.6))
    flat = [axes[i // ncols, i % ncols] for i in range(nrows * ncols)]
    for j, name in enumerate(names):
        ax = flat[j]
        label, k = _axis(name)
        _mark_events(ax, list(runs.values()))
        for i, (lab, r) in enumerate(runs.items()):
            kw = {"color": _COLORS[i % len(_COLORS)], "lw": 1.2}
            if styles and lab in styles:
                kw.update(styles[lab])
            _plot(ax, r.t, _signal(r, name) * k, label=_label(r, lab), **kw)
        _plot_target(ax, list(runs.values()), name, k)
        ax.set_ylabel(label)
        _finish_panel(ax, legend=j == 0)
    return _finish_grid(fig, flat, n, title)


def figure_deviation_overlay(
    runs: Mapping[str, Any],
    reference: Any,
    names: Sequence[str] = ("psi", "q", "s", "theta"),
    title: str = "",
):
    """Difference of several runs from one reference run, one panel per output.

    Used for the sensitivity study (Fig. 11 complement) and the literal readings, where the
    differences are too small to see on the full response.
    """
    n = len(names)
    ncols = 2 if n > 2 else 1
    nrows = math.ceil(n / ncols)
    fig, axes = _figure(nrows, ncols, (10.0, 2.6 * nrows + 0.6))
    flat = [axes[i // ncols, i % ncols] for i in range(nrows * ncols)]
    for j, name in enumerate(names):
        ax = flat[j]
        label, k = _axis(name)
        _mark_events(ax, [reference, *runs.values()])
        for i, (lab, r) in enumerate(runs.items()):
            m = min(r.t.size, reference.t.size)
            dev = (_signal(r, name)[:m] - _signal(reference, name)[:m]) * k
            _plot(
                ax,
                r.t[:m],
                dev,
                color=_COLORS[(i + 1) % len(_COLORS)],
                lw=1.1,
                label=_label(r, lab),
            )
        unit = label.split("[")[-1].rstrip("]")
        ax.set_ylabel(f"$\\Delta$ {label.split('[')[0].strip()} [{unit}]")
        _finish_panel(ax, legend=j == 0)
    return _finish_grid(fig, flat, n, title)


def figure_closed_form(rows: Sequence[Mapping[str, Any]], results: Mapping[str, Any]):
    """Measured sliding variables and tracking errors against their closed-form prediction.

    Parameters
    ----------
    rows
        Rows of :func:`telecrane.reproduce.analyse_closed_form` (each with ``run``,
        ``alpha``, ``output`` in ``("psi", "q")`` and the prediction ``_pred``: ``t``, ``e``,
        ``ea``).
    results
        The runs by id.

    Returns
    -------
    matplotlib.figure.Figure
        Upper row: the sliding variable e of the luff and extension channels, measured (solid)
        and closed form (dashed); lower row: the absolute tracking error, log scale.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 6.4), layout="constrained")
    axes = fig.subplots(2, 2, squeeze=False)
    colours = {1.0: "#1f77b4", 0.95: "#d62728", 0.9: "#2ca02c"}
    dec = decimate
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
        k = 180.0 / math.pi if row["output"] == "psi" else 1.0
        idx = _STATE_INDEX[row["output"]]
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


def save_figure(
    fig, directory: str | Path, stem: str, formats: Sequence[str] = ("png", "svg"), dpi: int = 110
) -> list[Path]:
    """Write ``fig`` as ``directory/stem.<fmt>`` for each format; return the paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        p = out / f"{stem}.{fmt}"
        fig.savefig(p, format=fmt, dpi=dpi)
        # the first save laid the figure out; the other formats keep that layout (the layout
        # engine would compute the same positions again: a tenth of the drawing time)
        fig.set_layout_engine("none")
        paths.append(p)
    return paths
