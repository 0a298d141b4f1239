"""A drawing of the crane from the model's own kinematics (`telecrane.crane.kinematics`).

``draw_crane`` draws the boom sections, the luffing cylinder, the rope, the payload, the drum
and the wind loads at any configuration q, labelled with the symbols the equations use.
``python -m telecrane.crane.drawing docs/figures/crane.png`` regenerates the figure of
docs/model.md.
"""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from telecrane.crane.geometry import CraneGeometry, crane_geometry
from telecrane.crane.params import CraneParams

__all__ = ["draw_crane", "save_model_figure"]


def _pyplot() -> Any:
    try:
        import matplotlib

        if "matplotlib.pyplot" not in sys.modules:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
        raise ImportError("draw_crane needs matplotlib: `pip install matplotlib`.") from exc
    return plt


def _v(x: float, y: float) -> np.ndarray:
    return np.array([x, y])


def draw_crane(
    params: CraneParams | None = None,
    q: ArrayLike | None = None,
    ax: Any = None,
    annotate: bool = True,
    wind: bool = True,
) -> tuple[Any, Any]:
    """Draw the crane at coordinates ``q = [phi, psi, q, s, theta]`` (default: x(0) of 4.1).

    Returns
    -------
    (fig, ax)
        The matplotlib figure and axes (metres, pivot A at the origin). The cylinder base I is
        drawn at -gamma below the horizontal and K at lam below the boom axis: one placement
        with the included angle gamma - lam + psi of ll(psi); Table 1's n = 9 m and d = 5.5 m
        put I well below A (the paper's h0 and r appear in no equation and are not drawn).
    """
    plt = _pyplot()
    p = params if params is not None else CraneParams()
    if q is None:
        from telecrane.crane.operating_point import initial_state

        q = initial_state(p)[:5]
    q = np.asarray(q, dtype=float)
    geo = crane_geometry(p, q)
    pts = geo.points
    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 7.2))
    else:
        fig = ax.figure
    _, psi, qq, s, th = q
    e_t = np.array([-math.sin(psi), math.cos(psi)])

    _draw_parts(plt, ax, geo, e_t, s)
    if annotate:
        _annotate(ax, geo, e_t, psi, th)
    if wind:
        _draw_wind(ax, pts)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (horizontal, + outward)")
    ax.set_ylabel("y [m] (up, from the pivot A)")
    ax.set_title(
        rf"LTF 1060 at $\psi$ = {math.degrees(psi):.0f} deg, q = {qq:.3f} m, "
        rf"s = {s:.3f} m, $\theta$ = {math.degrees(th):.0f} deg"
    )
    ax.grid(alpha=0.25)
    return fig, ax


def save_model_figure(path: str) -> None:
    """Write the figure of docs/model.md (x(0) with a 12 deg swing to show theta) to ``path``."""
    plt = _pyplot()
    from telecrane.crane.operating_point import initial_state

    p = CraneParams()
    q = initial_state(p)[:5]
    q[4] = math.radians(12.0)
    fig, _ = draw_crane(p, q)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _draw_parts(plt: Any, ax: Any, geo: CraneGeometry, e_t: np.ndarray, s: float) -> None:
    """Turntable, boom sections, luffing cylinder, rope, payload, drum and centres of mass."""
    pts = geo.points
    # turntable: a rigid frame carrying the pivot A, the cylinder base I and the drum
    frame = geo.frame
    ax.fill(frame[:, 0], frame[:, 1], color="0.92", ec="0.6", lw=0.8, zorder=0)

    def seg(a, b, **kw):
        ax.plot([a[0], b[0]], [a[1], b[1]], **kw)

    # boom: base section (wide) and top section (narrow, drawn on top)
    ax.fill(*geo.base.T, color="#f2c14e", ec="k", lw=1, zorder=2)
    ax.fill(*geo.top.T, color="#e07a1f", ec="k", lw=1, zorder=3)
    seg(pts["A"], pts["tip"], color="k", lw=0.6, ls="-.", zorder=4)
    # luffing cylinder I-K
    seg(pts["I"], pts["K"], color="#3a6ea5", lw=5, solid_capstyle="round", zorder=1)
    seg(pts["I"], pts["A"], color="0.3", lw=1, ls=":")
    for key in ("A", "I", "K"):
        ax.plot(*pts[key], "o", color="k", ms=5, zorder=5)
    # rope and payload
    seg(pts["tip"], pts["P"], color="k", lw=1.2, zorder=4)
    seg(pts["P"], pts["payload"], color="0.2", lw=1.2, zorder=4)
    ax.plot(*pts["payload"], "s", color="#5b8c3a", ms=16, mec="k", zorder=5)
    vert = pts["P"] + np.array([0.0, -0.6 * s])
    seg(pts["P"], vert, color="0.4", lw=0.8, ls="--")
    # drum on the turntable behind the pivot
    drum, rh = geo.drum_centre, geo.drum_radius
    ax.add_patch(plt.Circle(drum, rh, fc="0.8", ec="k", zorder=3))
    seg(*geo.drum_spoke, color="0.3", lw=1.0, zorder=3)
    seg(drum + np.array([0.0, rh]), pts["A"] + 0.45 * e_t, color="k", lw=0.8)
    # centres of mass
    for key in ("base_centre", "top_centre"):
        ax.plot(*pts[key], "o", mfc="w", mec="k", ms=7, zorder=6)


def _annotate(ax: Any, geo: CraneGeometry, e_t: np.ndarray, psi: float, th: float) -> None:
    """Labels of the points, lengths, angles and parameters."""
    pts = geo.points
    drum = geo.drum_centre
    kw = {"fontsize": 11, "zorder": 7}
    ax.annotate(r"$A$ (pivot)", pts["A"], xytext=(-1.2, 0.6), **kw)
    ax.annotate(r"$I$", pts["I"], xytext=pts["I"] + _v(0.2, -0.4), **kw)
    ax.annotate(r"$K$", pts["K"], xytext=pts["K"] + _v(0.2, -0.6), **kw)
    mid = 0.5 * (pts["I"] + pts["K"])
    ax.annotate(r"$l_l(\psi)$, $k_l$, $b_l$, $F_l$", mid, xytext=mid + _v(0.4, -0.6), **kw)
    ax.text(*(pts["I"] + _v(-3.6, 0.5)), r"$\angle IAK = \gamma - \lambda + \psi$", **kw)
    ax.text(*(0.5 * (pts["A"] + pts["I"]) + _v(-0.7, -0.5)), r"$n$", **kw)
    ax.text(*(0.5 * pts["K"] + 0.4 * e_t - _v(0.6, 0)), r"$d$", **kw)
    ax.annotate(
        r"$m_b, J_b$ at $l_b/2$", pts["base_centre"],
        xytext=pts["base_centre"] + 1.3 * e_t + _v(-2.5, 0.3), arrowprops={"arrowstyle": "-"},
        **kw,
    )  # fmt: skip
    ax.annotate(
        r"$m_t, J_t$ at $L_t = l_b/2 + q$", pts["top_centre"],
        xytext=pts["top_centre"] + 1.4 * e_t + _v(-2.8, 0.4), arrowprops={"arrowstyle": "-"},
        **kw,
    )  # fmt: skip
    ax.annotate(
        r"tip: $L = (l_t + l_b)/2 + q$; $k_e$, $b_e$, $F_e$", pts["tip"],
        xytext=pts["tip"] + _v(-3.0, 1.3), arrowprops={"arrowstyle": "-"}, **kw,
    )  # fmt: skip
    ax.annotate(r"$M$ ($k$ below the axis)", pts["P"], xytext=pts["P"] + _v(0.5, 0.2), **kw)
    ax.annotate(
        r"$s$ ($k_p$, $b_p$)", 0.5 * (pts["P"] + pts["payload"]),
        xytext=0.5 * (pts["P"] + pts["payload"]) + _v(0.4, 0.0), **kw,
    )  # fmt: skip
    ax.annotate(r"$m_p$", pts["payload"], xytext=pts["payload"] + _v(0.5, -0.3), **kw)
    ax.text(*(pts["P"] + _v(-0.9, -1.6)), r"$\theta$", **kw)
    arc = np.linspace(-math.pi / 2, -math.pi / 2 + th, 20)
    ax.plot(pts["P"][0] + 1.3 * np.cos(arc), pts["P"][1] + 1.3 * np.sin(arc), "k", lw=0.8)
    arc = np.linspace(0.0, psi, 30)
    ax.plot(3.0 * np.cos(arc), 3.0 * np.sin(arc), "k", lw=0.8)
    ax.plot([0, 3.6], [0, 0], color="0.4", lw=0.8, ls="--")
    ax.text(3.1, 0.5, r"$\psi$", **kw)
    ax.annotate(r"drum $J_h$, $R_h$, $\varphi$, $M_h$", drum, xytext=drum + _v(-0.9, -1.5), **kw)


def _draw_wind(ax: Any, pts: dict[str, np.ndarray]) -> None:
    """Arrows of the wind forces on the base section, the top section and the payload."""
    for key, lab in (("base_centre", "w_B"), ("top_centre", "w_C"), ("payload", "w_p")):
        start = pts[key] - np.array([2.2, 0.0])
        ax.annotate(
            "", pts[key] - _v(0.25, 0.0), xytext=start,
            arrowprops={"arrowstyle": "->", "color": "#4a90d9", "lw": 1.5},
        )  # fmt: skip
        ax.text(*(start + _v(0.1, 0.15)), rf"${lab}$", color="#2a6fb9", fontsize=11)


if __name__ == "__main__":  # pragma: no cover
    save_model_figure(sys.argv[1] if len(sys.argv) > 1 else "crane.png")
