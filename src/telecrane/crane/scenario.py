"""Scenario of Section 4.1: static deformations, initial state, target, holding inputs.

Equations (63)-(64) of the paper, resolved by the spec (section 1.4, items 3-6)::

    s_bar = mp g / (a kp)                                                     (63)
    q_bar = [((mp + mt) sin psi0 + mp / (a eta)) g - Wc cos psi0] / ke,  Wc(0) = 0   (64)
    x(0)  = [phi0, psi0, q0 - q_bar, s0 + s_bar, 0, 0, 0, 0, 0, 0]
    qd    = [phi_d, pi/3, 1.5, 3, 0]
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np

from telecrane.crane.params import CraneParams, SpringReferences
from telecrane.errors import ConfigError
from telecrane.paper.setup import SECTION_4_1_TARGET

if TYPE_CHECKING:
    from telecrane.crane.model import CraneModel

__all__ = [
    "PAPER_TARGET",
    "holding_inputs",
    "initial_state",
    "spring_references",
    "static_deformations",
    "target",
]

PAPER_TARGET = SECTION_4_1_TARGET
"""(psi_d [rad], q_d [m], s_d [m]) of Section 4.1; theta_d = 0."""


def static_deformations(params: CraneParams, wC: float = 0.0) -> tuple[float, float]:
    """Static deformations (q_bar, s_bar) [m] of the telescopic cylinder and the rope.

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
        eqs. (64) and (63): 0.3005928 m and 0.0262768 m for Table 1.
    """
    p = params
    s_bar = p.mp * p.g / (p.a * p.kp)
    q_bar = (
        ((p.mp + p.mt) * math.sin(p.psi0) + p.mp / (p.a * p.eta)) * p.g - wC * math.cos(p.psi0)
    ) / p.ke
    return q_bar, s_bar


def initial_state(params: CraneParams) -> np.ndarray:
    """x(0) (10,) = [phi0, psi0, q0 - q_bar, s0 + s_bar, 0] and zero rates (Section 4.1)."""
    q_bar, s_bar = static_deformations(params)
    p = params
    x0 = np.zeros(10)
    x0[:5] = [p.phi0, p.psi0, p.q0 - q_bar, p.s0 + s_bar, 0.0]
    return x0


def spring_references(
    params: CraneParams, spring_ref: Literal["initial", "nominal"] = "initial"
) -> SpringReferences:
    """Spring rest positions for the reading ``spring_ref`` (spec items 3-4).

    'initial': (phi0, psi0, q0, s0) = x(0)[:4] of :func:`initial_state`, lls = les = 0: the
    crane starts in exact static equilibrium under the holding inputs.
    'nominal': the printed phi0, psi0, q0, s0 with les = q_bar, lls = 0 (the rope starts
    stretched by xi(0) = a s_bar - q_bar).
    The rope pre-tension is T0 = mp g / a in both.
    """
    p = params
    if spring_ref == "initial":
        x0 = initial_state(p)
        return SpringReferences(
            float(x0[0]), float(x0[1]), float(x0[2]), float(x0[3]), 0.0, 0.0, p.T0
        )
    if spring_ref == "nominal":
        q_bar, _ = static_deformations(p)
        return SpringReferences(p.phi0, p.psi0, p.q0, p.s0, 0.0, q_bar, p.T0)
    raise ConfigError(
        f"spring_ref: expected 'initial' or 'nominal', got {spring_ref!r}; "
        "choose one of the readings documented in ModelOptions.spring_ref."
    )


def target(
    params: CraneParams,
    phi_d_mode: Literal["consistent", "paper"] = "consistent",
    spring_ref: Literal["initial", "nominal"] = "initial",
    psi_d: float = PAPER_TARGET[0],
    q_d: float = PAPER_TARGET[1],
    s_d: float = PAPER_TARGET[2],
) -> np.ndarray:
    """Target qd (5,) = [phi_d, psi_d, q_d, s_d, 0] of Section 4.1.

    ``phi_d_mode='consistent'`` (default, spec item 5) puts the rope at its rest stretch at the
    target, xi(qd) = 0: ``phi_d = phi0 + [a (s0 - s_d) - (q_d - q0)] / Rh`` with the spring
    references of ``spring_ref`` (18.2612859 rad for 'initial', 18.75 rad for 'nominal').
    ``'paper'``: the printed ``phi_d = 2 a / Rh`` (20 rad), which ignores the boom extension.
    """
    p = params
    if phi_d_mode == "consistent":
        ref = spring_references(p, spring_ref)
        phi_d = ref.phi0 + (p.a * (ref.s0 - s_d) - (q_d - ref.q0)) / p.Rh
    elif phi_d_mode == "paper":
        phi_d = 2.0 * p.a / p.Rh
    else:
        raise ConfigError(
            f"phi_d_mode: expected 'consistent' or 'paper', got {phi_d_mode!r}; "
            "'consistent' rests the rope at the target, 'paper' is the printed 2a/Rh."
        )
    if not s_d > 0.0:
        raise ConfigError(f"s_d: expected a rope length > 0 m, got {s_d!r}.")
    return np.array([phi_d, psi_d, q_d, s_d, 0.0])


def holding_inputs(model: CraneModel, x0: np.ndarray) -> np.ndarray:
    """Inputs Ua (3,) = [Mh, Fl, Fe] that hold the actuated coordinates at rest at ``x0``.

    From the reduced dynamics (9): with qdot = 0 the actuated accelerations vanish when
    ``Jua Ua = Geq + Feq`` (no wind). At the initial state of Section 4.1 with the 'initial'
    spring references the unactuated coordinates are at rest too, and
    ``Ua0 = [294.3 N m, 220735.52 N, 8093.25 N]`` (printed luff map; 36153.8 N for Fl with the
    geometric map). Where the unactuated coordinates are not at rest (e.g. the 'nominal' spring
    references, whose rope starts stretched by -0.1955 m) no holding input exists; the inputs
    returned then zero the actuated accelerations at t = 0 only, and s, theta still accelerate.
    """
    x0 = model._check_x(x0)
    red = model.reduced(x0[:5], np.zeros(5))
    return red.L_nom / red.Jua
