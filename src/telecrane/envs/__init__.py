"""Gymnasium environments for the telescopic crane (optional extra ``telecrane[gym]``).

Importing this package registers :data:`ENV_ID` (``"telecrane/TelescopicCrane-v0"``), so that::

    import gymnasium
    import telecrane.envs  # noqa: F401

    env = gymnasium.make("telecrane/TelescopicCrane-v0", disturbance="wind+faults")

works. Keyword arguments of ``gymnasium.make`` go to :class:`TelescopicCraneEnv`, which is built
from a :class:`telecrane.scenario.Scenario` (``scenario=...``; the paper's by default). Without
Gymnasium installed the import raises ``ImportError`` with the install hint
``pip install "telecrane[gym]"``; the rest of telecrane never imports this package.
"""

from __future__ import annotations

try:
    import gymnasium
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "telecrane.envs needs Gymnasium, an optional dependency; install it with "
        '`pip install "telecrane[gym]"` (or `pip install gymnasium`).'
    ) from exc

from telecrane.envs.crane_env import (
    ABSOLUTE_HIGH,
    ABSOLUTE_LOW,
    ACTION_MODES,
    DISTURBANCES,
    EFFORT_WEIGHT,
    ENV_ID,
    ERROR_SCALE,
    OBS_NAMES,
    OBS_UNITS,
    RANDOMIZABLE,
    RESIDUAL_SCALE,
    TERMINATION_COST_RATE,
    EpisodeLimits,
    TelescopicCraneEnv,
)

__all__ = [
    "ABSOLUTE_HIGH",
    "ABSOLUTE_LOW",
    "ACTION_MODES",
    "DISTURBANCES",
    "EFFORT_WEIGHT",
    "ENV_ID",
    "ERROR_SCALE",
    "OBS_NAMES",
    "OBS_UNITS",
    "RANDOMIZABLE",
    "RESIDUAL_SCALE",
    "TERMINATION_COST_RATE",
    "EpisodeLimits",
    "TelescopicCraneEnv",
]

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="telecrane.envs.crane_env:TelescopicCraneEnv")
