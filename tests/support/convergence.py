"""The experimental order of convergence (EOC), computed one way for every convergence test.

A method of order ``p`` has errors ``err ~ C h^p`` as the step ``h`` goes to 0, so
``log err = log C + p log h``: the order is the slope of ``log err`` against ``log h``.
Each test keeps its own asserted order and tolerance; only the fit lives here (as pycaputo
keeps its ``EOCRecorder`` once).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["eoc", "local_eoc"]


def _logs(
    h: Sequence[float] | NDArray[np.floating], err: Sequence[float] | NDArray[np.floating]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(log h, log err)`` after checking both: 1-d, same length >= 2, finite and > 0."""
    ha = np.asarray(h, dtype=float)
    ea = np.asarray(err, dtype=float)
    if ha.ndim != 1 or ha.shape != ea.shape or ha.size < 2:
        raise ValueError(
            "eoc: expected two 1-d sequences of the same length >= 2 (step sizes, errors), "
            f"got shapes {ha.shape} and {ea.shape}."
        )
    if not (np.all(np.isfinite(ha) & (ha > 0)) and np.all(np.isfinite(ea) & (ea > 0))):
        raise ValueError(
            "eoc: step sizes and errors must be finite and > 0 (an error of 0 has no order), "
            f"got h = {ha.tolist()}, err = {ea.tolist()}."
        )
    return np.log(ha), np.log(ea)


def eoc(
    h: Sequence[float] | NDArray[np.floating], err: Sequence[float] | NDArray[np.floating]
) -> float:
    """Least-squares slope of ``log err`` against ``log h``: the fitted order of convergence.

    Parameters
    ----------
    h : sequence of float, shape (n,)
        Step sizes (any order, all > 0), n >= 2.
    err : sequence of float, shape (n,)
        The error measured at each step size (all > 0).

    Returns
    -------
    float
        ``p`` minimising ``sum_i (log err_i - log C - p log h_i)^2`` (``numpy.polyfit`` of
        degree 1); with two points, the slope through both.

    Raises
    ------
    ValueError
        If the shapes differ, fewer than two points are given, or a value is <= 0 or not finite.
    """
    lh, le = _logs(h, err)
    return float(np.polyfit(lh, le, 1)[0])


def local_eoc(
    h: Sequence[float] | NDArray[np.floating], err: Sequence[float] | NDArray[np.floating]
) -> NDArray[np.float64]:
    """The order between each pair of successive step sizes (stricter than one fitted slope).

    Parameters
    ----------
    h, err : sequence of float, shape (n,)
        As in :func:`eoc`, in the order of refinement.

    Returns
    -------
    numpy.ndarray, shape (n - 1,)
        ``log(err[i+1] / err[i]) / log(h[i+1] / h[i])``; with halved steps this is
        ``log2(err[i] / err[i+1])``.
    """
    lh, le = _logs(h, err)
    return np.diff(le) / np.diff(lh)
