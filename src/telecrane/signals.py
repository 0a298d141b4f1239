"""Measures of sampled signals: the chattering of control inputs (one home for them).

:mod:`telecrane.metrics` reports them per run; :mod:`telecrane.controllers.switching`
re-exports them beside the switching functions whose effect they measure. Neither a plant nor a
controller is imported here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from telecrane.errors import ConfigError

__all__ = ["chattering_index", "highpass_power", "total_variation_rate"]


def _check_signal(t: ArrayLike, u: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ConfigError(f"chattering: expected a time vector of >= 2 samples, got {t.shape}.")
    if u.shape[0] != t.size:
        raise ConfigError(
            f"chattering: u must have one row per time sample: t has {t.size}, u has shape "
            f"{u.shape}."
        )
    dt = np.diff(t)
    if not np.all(dt > 0):
        raise ConfigError("chattering: t must be strictly increasing.")
    return t, u


def total_variation_rate(t: ArrayLike, u: ArrayLike) -> np.ndarray:
    """Total variation of each input per second: ``sum_k |u_{k+1} - u_k| / (t_end - t_0)``.

    A smooth input of bounded slope gives at most that slope; a chattering input
    (``+A, -A, +A, ...`` every sample of period Ts) gives ``2 A / Ts``. Units: those of u per s.

    Parameters
    ----------
    t : array_like, shape (n,)
    u : array_like, shape (n,) or (n, m)

    Returns
    -------
    ndarray, shape () or (m,)
    """
    t, u = _check_signal(t, u)
    return np.sum(np.abs(np.diff(u, axis=0)), axis=0) / (t[-1] - t[0])


def highpass_power(t: ArrayLike, u: ArrayLike, cutoff: float = 10.0) -> np.ndarray:
    """Mean power of the part of each input above ``cutoff`` Hz (uniform grid required).

    Computed exactly on the sampled signal by the discrete Fourier transform: the bins with
    frequency > ``cutoff`` are kept and Parseval's theorem gives
    ``P = (1/n) sum_k |u_hf,k|^2`` (units of u squared). A sinusoid of amplitude A at a bin
    frequency above the cutoff contributes ``A^2 / 2``.
    """
    t, u = _check_signal(t, u)
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-9, atol=0.0):
        raise ConfigError("highpass_power: expected a uniform time grid.")
    if not (np.isfinite(cutoff) and cutoff > 0):
        raise ConfigError(f"highpass_power: expected cutoff > 0 Hz, got {cutoff!r}.")
    n = t.size
    U = np.fft.rfft(u, axis=0)
    f = np.fft.rfftfreq(n, d=dt[0])
    U[f <= cutoff] = 0.0
    u_hf = np.fft.irfft(U, n=n, axis=0)
    return np.mean(u_hf**2, axis=0)


def chattering_index(
    t: ArrayLike, u: ArrayLike, method: str = "tv", cutoff: float = 10.0
) -> np.ndarray:
    """Chattering of the control inputs, per input channel.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times (s).
    u : array_like, shape (n, m)
        Inputs, e.g. ``[Mh, Fl, Fe]``.
    method : {"tv", "hf"}
        ``"tv"``: :func:`total_variation_rate` (units of u per second; the default).
        ``"hf"``: :func:`highpass_power` above ``cutoff`` Hz (units of u squared).
    """
    if method == "tv":
        return total_variation_rate(t, u)
    if method == "hf":
        return highpass_power(t, u, cutoff)
    raise ConfigError(f"chattering_index: expected method 'tv' or 'hf', got {method!r}.")
