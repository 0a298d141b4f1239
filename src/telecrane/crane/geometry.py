"""The crane's outline at one pose, as polygons and line segments in metres (pose -> geometry).

:func:`crane_geometry` turns coordinates ``q = [phi, psi, q, s, theta]`` into the shapes a side
view draws: the two boom sections, the luffing cylinder, the rope (tip -> rope point M ->
payload), the payload, the turntable frame and the drum with a spoke that turns with phi. Every
point comes from :func:`telecrane.crane.kinematics.points` (the model's own kinematics, the
points of the Lagrangian); this module adds only the drawn widths of the sections and the
place of the drum, which no equation fixes. The static figure (:func:`telecrane.crane.drawing.
draw_crane`), the animation (:mod:`telecrane.animation`) and any other front end (a browser
view: :meth:`CraneGeometry.to_dict` is JSON-able) draw from this one function.

Frame: pivot A at the origin, x horizontal (+ outward, towards the payload), y up; metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from telecrane.crane.kinematics import points
from telecrane.crane.params import CraneParams

__all__ = [
    "BASE_HALF_WIDTH",
    "DRUM_CENTRE",
    "TOP_HALF_WIDTH",
    "CraneGeometry",
    "crane_geometry",
]

#: Half the drawn depth of the base section [m] (a drawing choice: no equation uses it).
BASE_HALF_WIDTH: float = 0.35
#: Half the drawn depth of the top section [m] (narrower, so it reads as sliding inside).
TOP_HALF_WIDTH: float = 0.22
#: Where the hoist drum is drawn on the turntable, behind the pivot [m] (no equation uses it).
DRUM_CENTRE: tuple[float, float] = (-1.8, -0.9)


def _box(a: np.ndarray, b: np.ndarray, half: float, e_t: np.ndarray) -> np.ndarray:
    """The rectangle (4, 2) of depth ``2 half`` around the segment a-b (normal ``e_t``)."""
    return np.array([a + half * e_t, b + half * e_t, b - half * e_t, a - half * e_t])


@dataclass(frozen=True)
class CraneGeometry:
    """The outline of the crane at one pose (every array in metres, pivot A at the origin).

    Attributes
    ----------
    q : ndarray, shape (5,)
        The pose ``[phi, psi, q, s, theta]`` (rad, rad, m, m, rad).
    points : dict of str to ndarray (2,)
        The named points of :func:`telecrane.crane.kinematics.points` (``A``, ``tip``, ``P``,
        ``payload``, ``I``, ``K``, ...).
    base, top : ndarray, shape (4, 2)
        Rectangles of the base section (A to base_tip) and the top section (top_start to tip).
    cylinder : ndarray, shape (2, 2)
        The luffing cylinder, from its base I to its boom joint K (length ll(psi)).
    rope : ndarray, shape (3, 2)
        Polyline tip -> rope point M (k below the axis) -> payload.
    payload : ndarray, shape (2,)
        Position of the payload (point mass m_p).
    frame : ndarray, shape (5, 2)
        The turntable carrying A, I and the drum.
    drum_centre : ndarray, shape (2,)
        Centre of the hoist drum.
    drum_radius : float
        Its radius, R_h of the parameters.
    drum_spoke : ndarray, shape (2, 2)
        A radius of the drum at angle ``pi/2 - phi`` (turns with the drum angle phi).
    """

    q: np.ndarray
    points: dict[str, np.ndarray]
    base: np.ndarray
    top: np.ndarray
    cylinder: np.ndarray
    rope: np.ndarray
    payload: np.ndarray
    frame: np.ndarray
    drum_centre: np.ndarray
    drum_radius: float
    drum_spoke: np.ndarray

    @property
    def boom_axis(self) -> np.ndarray:
        """The boom axis (2, 2), from the pivot A to the tip."""
        return np.array([self.points["A"], self.points["tip"]])

    def polylines(self) -> dict[str, np.ndarray]:
        """Every drawn shape as an (m, 2) polyline (polygons closed), by name."""
        close = lambda a: np.vstack([a, a[:1]])  # noqa: E731
        return {
            "frame": close(self.frame),
            "base": close(self.base),
            "top": close(self.top),
            "axis": self.boom_axis,
            "cylinder": self.cylinder,
            "rope": self.rope,
            "drum_spoke": self.drum_spoke,
        }

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and floats (JSON-able): the polylines, the points and the drum."""
        out: dict[str, Any] = {k: v.tolist() for k, v in self.polylines().items()}
        out["points"] = {k: v.tolist() for k, v in self.points.items()}
        out["payload"] = self.payload.tolist()
        out["drum"] = {"centre": self.drum_centre.tolist(), "radius": self.drum_radius}
        out["q"] = self.q.tolist()
        return out


def crane_geometry(params: CraneParams, q: ArrayLike) -> CraneGeometry:
    """The outline of the crane at coordinates ``q = [phi, psi, q, s, theta]``.

    Parameters
    ----------
    params : CraneParams
        The crane (lengths lb, lt, k, n, d, gamma, lam and the drum radius Rh are used).
    q : array_like, shape (5,) or (10,)
        Generalised coordinates (a full state is accepted; its rates are ignored).

    Returns
    -------
    CraneGeometry
        Polygons and segments in metres; the payload is exactly ``points(params, q)["payload"]``.
    """
    qv = np.asarray(q, dtype=float).reshape(-1)
    if qv.shape[0] not in (5, 10) or not np.all(np.isfinite(qv[:5])):
        raise ValueError(
            f"crane_geometry: expected 5 finite coordinates [phi, psi, q, s, theta] (or a state "
            f"of 10), got {np.asarray(q).tolist()!r}"
        )
    qv = qv[:5].copy()
    pts = points(params, qv)
    phi, psi = qv[0], qv[1]
    e_t = np.array([-math.sin(psi), math.cos(psi)])
    base = _box(pts["A"], pts["base_tip"], BASE_HALF_WIDTH, e_t)
    top = _box(pts["top_start"], pts["tip"], TOP_HALF_WIDTH, e_t)
    I = pts["I"]
    frame = np.array(
        [
            [-2.8, -0.2],
            [0.4, 0.5],
            I + np.array([0.6, 0.0]),
            I - np.array([0.6, 0.2]),
            [-2.8, -1.8],
        ],
        dtype=float,
    )
    centre = np.array(DRUM_CENTRE, dtype=float)
    r = float(params.Rh)
    ang = 0.5 * math.pi - phi  # the spoke starts upright and turns clockwise for phi > 0
    spoke = np.array([centre, centre + r * np.array([math.cos(ang), math.sin(ang)])])
    return CraneGeometry(
        q=qv,
        points=pts,
        base=base,
        top=top,
        cylinder=np.array([I, pts["K"]]),
        rope=np.array([pts["tip"], pts["P"], pts["payload"]]),
        payload=pts["payload"].copy(),
        frame=frame,
        drum_centre=centre,
        drum_radius=r,
        drum_spoke=spoke,
    )
