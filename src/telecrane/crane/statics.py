"""The crane's statics: static deformations (63)-(64) and the springs' rest positions.

They belong to the model (:class:`telecrane.crane.CraneModel` derives its default
``references`` from :func:`spring_references`; docs/model.md#item-3, #item-4, #item-6) and are
re-exported by :mod:`telecrane.crane.model` and :mod:`telecrane.crane.operating_point`.
"""

from __future__ import annotations

import math
from typing import Literal

from telecrane.crane.params import CraneParams, SpringReferences
from telecrane.errors import ConfigError

__all__ = ["spring_references", "static_deformations"]


def static_deformations(params: CraneParams, wC: float = 0.0) -> tuple[float, float]:
    """Static deformations (q_bar, s_bar) [m] of the telescopic cylinder and the rope.

    Equations (63)-(64) as resolved in docs/model.md#item-6::

        s_bar = mp g / (a kp)                                                     (63)
        q_bar = [((mp + mt) sin psi0 + mp / (a eta)) g - Wc cos psi0] / ke        (64)

    Parameters
    ----------
    params
        Crane parameters; ``psi0`` is the initial luff angle.
    wC
        Wind force on the top section at t = 0 [N] (the paper's Wc; zero because the wind pulse
        starts at 20 s).

    Returns
    -------
    (q_bar, s_bar)
        0.3005928 m and 0.0262768 m for Table 1.
    """
    p = params
    s_bar = p.mp * p.g / (p.a * p.kp)
    q_bar = (
        ((p.mp + p.mt) * math.sin(p.psi0) + p.mp / (p.a * p.eta)) * p.g - wC * math.cos(p.psi0)
    ) / p.ke
    return q_bar, s_bar


def spring_references(
    params: CraneParams, spring_ref: Literal["initial", "nominal"] = "initial"
) -> SpringReferences:
    """Spring rest positions for the reading ``spring_ref`` (docs/model.md#item-3, #item-4).

    'initial': (phi0, psi0, q0 - q_bar, s0 + s_bar), lls = les = 0, i.e. the pose x(0)[:4] of
    :func:`telecrane.crane.operating_point.initial_state`: the crane starts in exact static
    equilibrium under the holding inputs.
    'nominal': the printed phi0, psi0, q0, s0 with les = q_bar, lls = 0 (the rope starts
    stretched by xi(0) = a s_bar - q_bar).
    The rope pre-tension is T0 = mp g / a in both.
    """
    p = params
    if spring_ref == "initial":
        q_bar, s_bar = static_deformations(p)
        return SpringReferences(
            float(p.phi0), float(p.psi0), float(p.q0 - q_bar), float(p.s0 + s_bar), 0.0, 0.0, p.T0
        )
    if spring_ref == "nominal":
        q_bar, _ = static_deformations(p)
        return SpringReferences(p.phi0, p.psi0, p.q0, p.s0, 0.0, q_bar, p.T0)
    raise ConfigError(
        f"spring_ref: expected 'initial' or 'nominal', got {spring_ref!r}; "
        "choose one of the readings documented in ModelOptions.spring_ref."
    )
