"""Shared fixtures of the crane tests: random states over the operating range."""

from __future__ import annotations

import numpy as np
import pytest


def random_states(n: int, seed: int = 0) -> np.ndarray:
    """n states (n, 10) over the operating range of Section 4.1 and beyond.

    phi in [-5, 25] rad, psi in [0.1, 1.35] rad, q in [0.1, 2.5] m, s in [0.5, 8] m,
    theta in [-0.6, 0.6] rad, rates uniform in [-1, 1] (rad/s or m/s).
    """
    rng = np.random.default_rng(seed)
    lo = np.array([-5.0, 0.1, 0.1, 0.5, -0.6, -1, -1, -1, -1, -1])
    hi = np.array([25.0, 1.35, 2.5, 8.0, 0.6, 1, 1, 1, 1, 1])
    return lo + (hi - lo) * rng.random((n, 10))


@pytest.fixture(scope="session")
def states() -> np.ndarray:
    return random_states(200, seed=12345)


@pytest.fixture(scope="session")
def make_states():
    return random_states
