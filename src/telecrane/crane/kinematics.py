"""Kinematics of the crane in the boom plane, pivot A at the origin, y up (docs/model.md, sec. 2).

Only these points enter the Lagrangian: the base-section centre (0.5 lb e_r), the top-section
centre (Lt e_r), the payload (P + s (sin theta, -cos theta)) and the cylinder triangle
(sides n, d, included angle gamma - lam + psi). The placement of the cylinder joints I and K
(I at angle -gamma, K at psi - lam) is one placement with that included angle; only ll(psi)
matters for the equations.
"""

from __future__ import annotations

import math

import numpy as np

from telecrane.crane.params import CraneParams

__all__ = ["points"]


def points(params: CraneParams, q: np.ndarray) -> dict[str, np.ndarray]:
    """Named points (each (2,), metres) of the crane at coordinates q = [phi, psi, q, s, theta].

    Keys: ``A`` (pivot), ``base_tip``, ``base_centre``, ``top_start``, ``top_centre``,
    ``tip`` (boom axis end, L e_r), ``P`` (rope point M, k below the axis), ``payload``,
    ``I`` (cylinder base), ``K`` (cylinder joint on the boom).
    """
    p = params
    _, psi, qq, s, th = (float(v) for v in q)
    e_r = np.array([math.cos(psi), math.sin(psi)])
    e_t = np.array([-math.sin(psi), math.cos(psi)])
    L = 0.5 * (p.lt + p.lb) + qq
    Lt = 0.5 * p.lb + qq
    P = L * e_r - p.k * e_t
    return {
        "A": np.zeros(2),
        "base_tip": p.lb * e_r,
        "base_centre": 0.5 * p.lb * e_r,
        "top_start": (Lt - 0.5 * p.lt) * e_r,
        "top_centre": Lt * e_r,
        "tip": L * e_r,
        "P": P,
        "payload": P + s * np.array([math.sin(th), -math.cos(th)]),
        "I": p.n * np.array([math.cos(-p.gamma), math.sin(-p.gamma)]),
        "K": p.d * np.array([math.cos(psi - p.lam), math.sin(psi - p.lam)]),
    }
