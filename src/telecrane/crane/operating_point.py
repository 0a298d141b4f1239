"""The paper's operating point (Section 4.1): initial state, target and holding inputs.

Equations (63)-(64) of the paper, resolved in docs/model.md#item-3 to #item-6::

    s_bar = mp g / (a kp)                                                     (63)
    q_bar = [((mp + mt) sin psi0 + mp / (a eta)) g - Wc cos psi0] / ke,  Wc(0) = 0   (64)
    x(0)  = [phi0, psi0, q0 - q_bar, s0 + s_bar, 0, 0, 0, 0, 0, 0]
    qd    = [phi_d, pi/3, 1.5, 3, 0]

The statics themselves (:func:`static_deformations`, :func:`spring_references`) belong to the
model (:mod:`telecrane.crane.statics`, used by :mod:`telecrane.crane.model`); they are
re-exported here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike

from telecrane.crane.params import CraneParams
from telecrane.crane.statics import spring_references, static_deformations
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


def initial_state(params: CraneParams) -> np.ndarray:
    """x(0) (10,) = [phi0, psi0, q0 - q_bar, s0 + s_bar, 0] and zero rates (Section 4.1).

    The positions are the 'initial' spring references (the crane starts at rest in static
    equilibrium, docs/model.md#item-3).
    """
    r = spring_references(params, "initial")
    x0 = np.zeros(10)
    x0[:5] = [r.phi0, r.psi0, r.q0, r.s0, 0.0]
    return x0


def target(
    params: CraneParams,
    phi_d_mode: Literal["consistent", "paper"] = "consistent",
    spring_ref: Literal["initial", "nominal"] = "initial",
    psi_d: float = PAPER_TARGET[0],
    q_d: float = PAPER_TARGET[1],
    s_d: float = PAPER_TARGET[2],
) -> np.ndarray:
    """Target qd (5,) = [phi_d, psi_d, q_d, s_d, 0] of Section 4.1.

    ``phi_d_mode='consistent'`` (default, docs/model.md#item-5) puts the rope at its rest
    stretch at the target, xi(qd) = 0: ``phi_d = phi0 + [a (s0 - s_d) - (q_d - q0)] / Rh`` with
    the spring references of ``spring_ref`` (18.2612859 rad for 'initial', 18.75 rad for
    'nominal'). ``'paper'``: the printed ``phi_d = 2 a / Rh`` (20 rad), which ignores the boom
    extension.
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


def holding_inputs(model: CraneModel, x0: ArrayLike) -> np.ndarray:
    """Inputs Ua (3,) = [Mh, Fl, Fe] that hold the actuated coordinates at rest at ``x0``.

    The same as :meth:`telecrane.crane.CraneModel.holding_inputs` (see there): about
    ``[294.3 N m, 220735.52 N, 8093.25 N]`` at the initial state of Section 4.1.
    """
    return model.holding_inputs(x0)
