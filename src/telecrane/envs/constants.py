"""The documented constants of the crane environment and its termination limits.

Scales of actions, observations and rewards (see :class:`telecrane.envs.TelescopicCraneEnv`),
and :class:`EpisodeLimits`, the episode's termination limits that tighten the scenario's
:class:`~telecrane.scenario.DivergenceBounds`. Nothing here imports Gymnasium.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from telecrane.crane.params import CraneParams
from telecrane.errors import ConfigError
from telecrane.scenario import DISTURBANCES, DivergenceBounds
from telecrane.validation import is_number, short

__all__ = [
    "ABSOLUTE_HIGH",
    "ABSOLUTE_LOW",
    "ACTION_MODES",
    "DISTURBANCES",
    "EFFORT_WEIGHT",
    "ENV_ID",
    "ERROR_SCALE",
    "OBSERVATIONS",
    "OBS_CLIP",
    "OBS_NAMES",
    "OBS_SCALE",
    "OBS_UNITS",
    "RANDOMIZABLE",
    "RATE_SCALE",
    "RENDER_MODES",
    "RESIDUAL_SCALE",
    "TERMINATION_COST_RATE",
    "EpisodeLimits",
]

ENV_ID = "telecrane/TelescopicCrane-v0"
"""The id under which :mod:`telecrane.envs` registers :class:`TelescopicCraneEnv`."""

ACTION_MODES = ("residual", "absolute")
"""Valid values of ``action_mode``."""
RENDER_MODES = (None, "rgb_array")
"""Valid values of ``render_mode``."""

RESIDUAL_SCALE = np.array([2.0e4, 5.0e4, 1.0e3])
"""Input per unit action in ``action_mode='residual'``: [Mh N m, Fl N, Fe N]."""
ABSOLUTE_LOW = np.array([-5.0e4, 0.0, -1.0e4])
"""Input at action -1 in ``action_mode='absolute'``: [Mh N m, Fl N, Fe N]."""
ABSOLUTE_HIGH = np.array([5.0e4, 6.0e6, 5.0e4])
"""Input at action +1 in ``action_mode='absolute'``: [Mh N m, Fl N, Fe N]."""

ERROR_SCALE = np.array([10.0, 0.5, 1.0, 2.0, 0.1])
"""Error scales of the tracking cost [phi rad, psi rad, q m, s m, theta rad]."""
EFFORT_WEIGHT = 0.01
"""Weight of the control-effort term sum(a_i^2) of the reward [1/s]."""
TERMINATION_COST_RATE = 100.0
"""Cost per second of episode time lost by a divergence [1/s] (added once on termination)."""

S_MIN = 0.1
"""Rope length s [m] at or below which an episode terminates."""
THETA_MAX = math.radians(60.0)
"""|theta| [rad] beyond which an episode terminates."""
PSI_MIN = 0.0
"""Luff angle psi [rad] below which an episode terminates."""
PSI_MAX = math.radians(85.0)
"""Luff angle psi [rad] above which an episode terminates."""
Q_MIN, Q_MAX = DivergenceBounds().q_min, DivergenceBounds().q_max
"""Extension bounds [m] of the default scenario's ``DivergenceBounds`` (the boom tip at the
pivot, L = 0, and a runaway); the environment applies the scenario's own."""

OBS_NAMES = (
    "e_phi", "e_psi", "e_q", "e_s", "e_theta",
    "phi_dot", "psi_dot", "q_dot", "s_dot", "theta_dot", "time_fraction",
)  # fmt: skip
"""Names of the 11 observation entries."""
OBS_UNITS = ("rad", "rad", "m", "m", "rad", "rad/s", "rad/s", "m/s", "m/s", "rad/s", "-")
"""Units of the 11 observation entries."""
OBSERVATIONS = ("raw", "normalized")
"""Valid values of ``observation``."""
RATE_SCALE = np.array([5.0, 0.1, 0.2, 0.5, 0.05])
"""Rate scales of the normalised observation [phi_dot rad/s, psi_dot rad/s, q_dot m/s, s_dot m/s,
theta_dot rad/s]: about the largest rates of the NFOC and SMC paper runs (5.4, 0.09, 0.17, 0.58,
0.04 with wind and faults)."""
OBS_SCALE = np.concatenate([ERROR_SCALE, RATE_SCALE, [1.0]])
"""Divisors of the 11 observation entries with ``observation="normalized"``: the reward's
``ERROR_SCALE`` for the errors, ``RATE_SCALE`` for the rates, 1 for the time fraction."""
OBS_CLIP = 10.0
"""Normalised observations are clipped to [-OBS_CLIP, OBS_CLIP] (the space's bounds)."""

RANDOMIZABLE = tuple(
    f.name for f in fields(CraneParams) if f.name not in ("phi0", "psi0", "q0", "s0")
)
"""CraneParams fields that ``randomize`` accepts (those of ``ParameterUncertainty``)."""


@dataclass(frozen=True)
class EpisodeLimits:
    """When an episode terminates, beyond the scenario's divergence bounds.

    An RL episode ends well before a simulation counts as diverged: the environment checks the
    scenario's :class:`~telecrane.scenario.DivergenceBounds` tightened by these limits
    (:meth:`bounds`) after every RK4 substep. The extension bounds are the scenario's.
    """

    s_min: float = S_MIN
    """Rope length [m] at or below which the episode ends."""
    theta_max: float = THETA_MAX
    """|theta| [rad] beyond which the episode ends (60 deg)."""
    psi_min: float = PSI_MIN
    """Luff angle [rad] below which the episode ends (the boom horizontal)."""
    psi_max: float = PSI_MAX
    """Luff angle [rad] above which the episode ends (85 deg)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not is_number(v) or not math.isfinite(v):
                raise ConfigError(
                    f"EpisodeLimits.{f.name}: expected a finite number, got {short(v)}."
                )
            object.__setattr__(self, f.name, float(v))
        if self.s_min < 0 or not self.theta_max > 0 or not self.psi_min < self.psi_max:
            raise ConfigError(
                f"EpisodeLimits: expected s_min >= 0 m, theta_max > 0 rad and psi_min < psi_max, "
                f"got s_min = {self.s_min!r}, theta_max = {self.theta_max!r}, psi_min = "
                f"{self.psi_min!r}, psi_max = {self.psi_max!r}."
            )

    def bounds(self, base: DivergenceBounds) -> DivergenceBounds:
        """``base`` tightened by these limits (each bound the stricter of the two)."""
        try:
            return replace(
                base,
                s_min=max(base.s_min, self.s_min),
                theta_max=min(base.theta_max, self.theta_max),
                psi_min=max(base.psi_min, self.psi_min),
                psi_max=min(base.psi_max, self.psi_max),
            )
        except ConfigError as exc:
            raise ConfigError(
                f"EpisodeLimits: the limits leave no valid state within the scenario's "
                f"bounds ({exc}); widen them."
            ) from None
