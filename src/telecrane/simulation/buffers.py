"""The output arrays of a run and what an engine hands back to the driver."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from telecrane.simulation.divergence import Divergence

__all__ = ["Buffers", "EngineRun", "allocate", "n_stored", "trim"]


class Buffers(NamedTuple):
    """The stored samples of a run (rows ``k = 0, N, 2N, ...`` for ``store_every = N``)."""

    t: np.ndarray
    """(m,) sample times [s]."""
    x: np.ndarray
    """(m, 10) true plant states at the samples [SI, rad]."""
    u: np.ndarray
    """(m, 3) inputs held from each sample [N m, N, N]."""
    info: np.ndarray
    """(m, 6) the controller's ``info`` (``INFO_FIELDS``: sliding variables, ``Lhat``); NaN
    where an engine does not record it (the continuous mode)."""


class EngineRun(NamedTuple):
    """What an engine returns: the filled buffers, why it stopped and when."""

    out: Buffers
    """The stored samples (rows past the stop are left as allocated)."""
    code: Divergence
    """:attr:`Divergence.OK` when the horizon was reached."""
    k_fail: int
    """Index of the first sample that failed (``n`` when none did)."""
    x_fail: np.ndarray
    """(10,) the last state (the failing one on a divergence)."""
    extra: str
    """The model's error text for :attr:`Divergence.MODEL_REJECTED`, else empty."""
    wall: float
    """Seconds of the loop alone (no set-up, no compilation)."""


def n_stored(n: int, store_every: int) -> int:
    """Rows kept of ``n`` samples when every ``store_every``-th is stored (k = 0, N, 2N, ...)."""
    return -(-n // store_every)


def trim(a: np.ndarray, keep: int) -> np.ndarray:
    """The first ``keep`` rows of ``a`` (no copy when that is all of it)."""
    return a if a.shape[0] == keep else a[:keep].copy()


def allocate(n: int, store_every: int = 1) -> Buffers:
    """Output arrays for the stored samples of an ``n``-sample run (``info`` NaN-filled)."""
    m = n_stored(n, store_every)
    return Buffers(
        t=np.zeros(m), x=np.zeros((m, 10)), u=np.zeros((m, 3)), info=np.full((m, 6), np.nan)
    )
