"""Two small parts of a :class:`telecrane.scenario.Scenario`: sensor noise and divergence bounds.

:class:`SensorNoise`
    Additive white Gaussian noise on each state the controller sees (the plant is never
    perturbed), seeded by ``Scenario.seed``; all zero by default (the paper's case).
:class:`DivergenceBounds`
    When a run counts as diverged and stops (non-finite values, the rope, swing, luff and
    extension bounds); packed for the compiled loop by :attr:`DivergenceBounds.packed`.

Both are frozen dataclasses validated on construction; both are re-exported by
:mod:`telecrane.scenario`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from telecrane.crane.model import STATE_NAMES
from telecrane.errors import ConfigError
from telecrane.validation import real

__all__ = ["DivergenceBounds", "SensorNoise"]


@dataclass(frozen=True)
class SensorNoise:
    """Additive white Gaussian measurement noise on each state the controller sees.

    The controller is given ``x + n_k`` at sample ``k``, with ``n_k ~ N(0, diag(std^2))``
    drawn from ``numpy.random.default_rng(Scenario.seed)`` (one (n, 10) draw per run, the same
    for every engine: same seed, same trajectory). The plant is never perturbed. All zero by
    default (the paper's case).
    """

    std_phi: float = 0.0
    """sigma_phi: noise on the drum angle phi [rad]."""
    std_psi: float = 0.0
    """sigma_psi: noise on the luff angle psi [rad]."""
    std_q: float = 0.0
    """sigma_q: noise on the extension q [m]."""
    std_s: float = 0.0
    """sigma_s: noise on the rope length s [m]."""
    std_theta: float = 0.0
    """sigma_theta: noise on the swing angle theta [rad]."""
    std_phi_dot: float = 0.0
    """noise on the drum rate [rad/s]."""
    std_psi_dot: float = 0.0
    """noise on the luff rate [rad/s]."""
    std_q_dot: float = 0.0
    """noise on the extension rate [m/s]."""
    std_s_dot: float = 0.0
    """noise on the rope rate [m/s]."""
    std_theta_dot: float = 0.0
    """noise on the swing rate [rad/s]."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = real(getattr(self, f.name), f"SensorNoise.{f.name}")
            if v < 0:
                raise ConfigError(
                    f"SensorNoise.{f.name}: expected a standard deviation >= 0, got {v!r}."
                )
            object.__setattr__(self, f.name, v)

    @property
    def std(self) -> np.ndarray:
        """The ten standard deviations in state order (SI units)."""
        return np.array([getattr(self, f"std_{n}") for n in STATE_NAMES])

    @property
    def active(self) -> bool:
        """True when any standard deviation is non-zero."""
        return bool(np.any(self.std > 0))


@dataclass(frozen=True)
class DivergenceBounds:
    """When a run counts as diverged (it then stops, keeping every sample up to then).

    Checked on the true plant state at every control sample, and on the inputs: a non-finite
    state or input, a rope length ``s <= s_min``, a swing ``|theta| > theta_max``, a luff
    angle outside ``[psi_min, psi_max]`` or a boom extension outside ``[q_min, q_max]``.
    """

    theta_max: float = 0.5 * math.pi
    """|theta| bound [rad]: past pi/2 the payload would be above the rope point."""
    psi_min: float = -0.5 * math.pi
    """lower luff bound [rad] (boom pointing straight down)."""
    psi_max: float = 0.5 * math.pi
    """upper luff bound [rad] (boom vertical)."""
    s_min: float = 0.0
    """minimum rope length [m]; the model needs s > 0."""
    q_min: float = -9.0
    """lower extension bound [m]: at q = -(lt + lb)/2 = -9 m (Table 1) the boom tip reaches the
    pivot (L = 0) and the kinematics of the model lose their meaning."""
    q_max: float = 50.0
    """upper extension bound [m]: beyond any telescopic boom of this class (the LTF 1060's is
    48 m long at full extension); a larger q is a runaway, not a crane."""

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(
                self, f.name, real(getattr(self, f.name), f"DivergenceBounds.{f.name}")
            )
        if not self.theta_max > 0:
            raise ConfigError(
                f"DivergenceBounds.theta_max: expected > 0 rad, got {self.theta_max!r}."
            )
        if not self.psi_min < self.psi_max:
            raise ConfigError(
                f"DivergenceBounds: expected psi_min < psi_max, got {self.psi_min!r} >= "
                f"{self.psi_max!r}."
            )
        if self.s_min < 0:
            raise ConfigError(f"DivergenceBounds.s_min: expected >= 0 m, got {self.s_min!r}.")
        if not self.q_min < self.q_max:
            raise ConfigError(
                f"DivergenceBounds: expected q_min < q_max, got {self.q_min!r} >= {self.q_max!r}."
            )

    @property
    def packed(self) -> np.ndarray:
        """[theta_max, psi_min, psi_max, s_min, q_min, q_max] for the compiled loop."""
        return np.array(
            [self.theta_max, self.psi_min, self.psi_max, self.s_min, self.q_min, self.q_max]
        )
