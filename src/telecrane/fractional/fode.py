"""Fractional ODE solver ``D_C^a y = f(t, y)``, ``y(0) = y0``, ``0 < a <= 1``.

The product-integration predictor-corrector of Diethelm, Ford & Freed (2002, Nonlinear Dyn.
29, 3-22, eqs. (3.4)-(3.7)), a fractional Adams-Bashforth-Moulton scheme (PE(CE)^m, ``m``
corrector iterations, PECE for m = 1) on the grid ``t_n = n h``::

    y^P_{n+1} = y0 + h^a / Gamma(a+1) * sum_{j=0}^{n} b_{n-j} F_j           (rectangle rule)
    y_{n+1}   = y0 + h^a / Gamma(a+2) * ( F(t_{n+1}, y^P_{n+1}) + e_{n+1} F_0
                                         + sum_{j=1}^{n} omega_{n+1-j} F_j )    (trapezoid)

with ``F_j = f(t_j, y_j)``, ``b_m = (m+1)^a - m^a`` and the product-trapezoidal weights
``omega``, ``e`` of :mod:`.weights`. Order ``1 + a`` at fixed ``t`` for solutions like
``E_a(-t^a)`` (not smooth at 0; slower in the first steps), 2 for smooth ones; at ``a = 1`` the
corrector is the cumulative trapezoidal rule and the predictor the cumulative rectangle rule
over the stored values of f (order 2).

Both history sums have a fast twin: the kernels ``x^(a-1)`` of the two rules are replaced by
the same sum of exponentials (:func:`.soe.soe_power_kernel`, ``beta = 1 - a``), so a step
costs O(n_exp d) instead of O(n d). ``history="exact"`` keeps the full sums (the reference).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Literal, NamedTuple

import numba
import numpy as np
from numba.core.registry import CPUDispatcher
from scipy.special import gamma

from telecrane.errors import ConfigError
from telecrane.fractional.soe import soe_power_kernel
from telecrane.fractional.stream import _hat_moments, _phi_rect
from telecrane.fractional.weights import pt_endpoint, pt_weights, rect_weights

__all__ = ["FODESolution", "solve_fode"]


class FODESolution(NamedTuple):
    """Solution on the grid."""

    t: np.ndarray
    """(n_steps + 1,) times t_n = n h (s)"""
    y: np.ndarray
    """(n_steps + 1, d) solution y(t_n); (n_steps + 1,) when y0 was a scalar"""


@numba.njit(cache=True)
def _predict_nb(n, F, UP, wP, b, y0, cP, exact, out):  # pragma: no cover - compiled
    d = F.shape[1]
    for c in range(d):
        out[c] = b[0] * F[n, c]
    if exact:
        for j in range(n):
            w = b[n - j]
            for c in range(d):
                out[c] += w * F[j, c]
    else:
        for i in range(wP.shape[0]):
            w = wP[i]
            for c in range(d):
                out[c] += w * UP[i, c]
    for c in range(d):
        out[c] = y0[c] + cP * out[c]


@numba.njit(cache=True)
def _correct_base_nb(n, F, UC, wC, omega, e, y0, cC, exact, out):  # pragma: no cover
    """Known part of the corrector for y_{n+1} (everything but the new F)."""
    d = F.shape[1]
    en = e[n + 1]
    for c in range(d):
        out[c] = en * F[0, c]
    if exact:
        for j in range(1, n + 1):
            w = omega[n + 1 - j]
            for c in range(d):
                out[c] += w * F[j, c]
    else:
        if n >= 1:
            for c in range(d):
                out[c] += omega[1] * F[n, c]
        for i in range(wC.shape[0]):
            w = wC[i]
            for c in range(d):
                out[c] += w * UC[i, c]
    for c in range(d):
        out[c] = y0[c] + cC * out[c]


@numba.njit(cache=True)
def _advance_nb(n, F, UP, UC, decay):  # pragma: no cover - compiled
    """Move F_n into the exponential histories (UP -> index n+1, UC -> index n+2)."""
    d = F.shape[1]
    for i in range(decay.shape[0]):
        q = decay[i]
        for c in range(d):
            fn = F[n, c]
            UP[i, c] = q * (UP[i, c] + fn)
            if n >= 1:
                UC[i, c] = q * (UC[i, c] + q * fn)
            else:
                UC[i, c] = q * UC[i, c]


@numba.njit(cache=True)
def _begin_step_nb(n, F, UP, UC, decay, wP, wC, b, omega, e, y0, cP, cC, exact, yp, base):
    """Start step n -> n+1: fold F_{n-1} into the histories, predict, corrector's known part.

    Returns False if F_n is not finite.
    """  # pragma: no cover - compiled
    for c in range(F.shape[1]):
        if not np.isfinite(F[n, c]):
            return False
    if not exact and n >= 1:
        _advance_nb(n - 1, F, UP, UC, decay)
    _predict_nb(n, F, UP, wP, b, y0, cP, exact, yp)
    _correct_base_nb(n, F, UC, wC, omega, e, y0, cC, exact, base)
    return True


@numba.njit(cache=True)
def _solve_nb(f, N, h, F, y, UP, UC, decay, wP, wC, b, omega, e, y0, cP, cC, exact, iters):
    """Whole solve for a numba-compiled f; returns the number of steps done."""  # pragma: no cover
    d = y0.shape[0]
    yp = np.empty(d)
    base = np.empty(d)
    for n in range(N):
        if not _begin_step_nb(
            n, F, UP, UC, decay, wP, wC, b, omega, e, y0, cP, cC, exact, yp, base
        ):
            return n
        t1 = (n + 1) * h
        yc = yp.copy()
        for _ in range(iters):
            fp = f(t1, yc)
            for c in range(d):
                yc[c] = base[c] + cC * fp[c]
        for c in range(d):
            y[n + 1, c] = yc[c]
        fn = f(t1, yc)
        for c in range(d):
            F[n + 1, c] = fn[c]
    for c in range(d):
        if not np.isfinite(F[N, c]):
            return N
    return N + 1


def _as_state(v, d: int, where: str, n: int) -> np.ndarray:
    """Shape check of f's value (finiteness is checked in the compiled step)."""
    if type(v) is not np.ndarray or v.shape != (d,) or v.dtype != np.float64:
        v = np.asarray(v, dtype=float)
        if v.ndim == 0 and d == 1:
            v = v.reshape(1)
        if v.shape != (d,):
            raise ConfigError(
                f"solve_fode: f(t, y) must return shape ({d},) like y0, got shape {v.shape} at "
                f"{where} (step {n}); return one derivative per component"
            )
    return v


def _check_arguments(
    f: Callable | CPUDispatcher,
    y0: float | np.ndarray,
    alpha: float,
    h: float,
    n_steps: int,
    history: str,
    corrector_iterations: int,
) -> tuple[np.ndarray, bool]:
    """The checks of :func:`solve_fode`: y0 as a (d,) array, and whether it was a scalar."""
    if isinstance(alpha, bool) or not isinstance(alpha, int | float) or not 0 < alpha <= 1:
        raise ConfigError(f"solve_fode: expected 0 < alpha <= 1, got alpha={alpha!r}")
    if isinstance(h, bool) or not isinstance(h, int | float) or not (math.isfinite(h) and h > 0):
        raise ConfigError(f"solve_fode: expected a step h > 0 (s), got {h!r}")
    if isinstance(n_steps, bool) or not isinstance(n_steps, int | np.integer) or n_steps < 1:
        raise ConfigError(f"solve_fode: expected n_steps an integer >= 1, got {n_steps!r}")
    if history not in ("fast", "exact"):
        raise ConfigError(f"solve_fode: expected history 'fast' or 'exact', got {history!r}")
    if (
        isinstance(corrector_iterations, bool)
        or not isinstance(corrector_iterations, int)
        or corrector_iterations < 1
    ):
        raise ConfigError(
            f"solve_fode: expected corrector_iterations >= 1, got {corrector_iterations!r}"
        )
    if not callable(f):
        raise ConfigError(f"solve_fode: expected a callable f(t, y), got {f!r}")
    y0a = np.asarray(y0, dtype=float)
    scalar = y0a.ndim == 0
    y0v = np.ascontiguousarray(y0a.reshape(-1))
    if y0v.ndim != 1 or y0v.size == 0 or (not scalar and y0a.ndim != 1):
        raise ConfigError(f"solve_fode: expected y0 a scalar or shape (d,), got {y0a.shape}")
    if not np.all(np.isfinite(y0v)):
        raise ConfigError(f"solve_fode: expected a finite y0, got {y0v}")
    return y0v, scalar


def solve_fode(
    f: Callable[[float, np.ndarray], np.ndarray],
    y0,
    alpha: float,
    h: float,
    n_steps: int,
    history: Literal["fast", "exact"] = "fast",
    tol: float = 1e-12,
    corrector_iterations: int = 1,
) -> FODESolution:
    """Solve the Caputo fractional ODE ``D^alpha y = f(t, y)``, ``y(0) = y0``.

    Parameters
    ----------
    f
        Right-hand side ``f(t, y) -> (d,)``, vectorised over the d components.
    y0
        Initial value, scalar or shape (d,).
    alpha
        Order, ``0 < alpha <= 1``.
    h
        Step (s).
    n_steps
        Number of steps; the grid is ``t_n = n h``, ``n = 0..n_steps``.
    history
        ``"fast"`` (sum of exponentials, O(1) per step) or ``"exact"`` (O(n) per step).
    tol
        Relative accuracy of the fast history's kernel approximation.
    corrector_iterations
        ``m`` of PE(CE)^m (1 = PECE).

    Returns
    -------
    FODESolution
        ``t`` (n_steps + 1,) and ``y`` (n_steps + 1, d) (or (n_steps + 1,) for scalar y0).
    """
    y0v, scalar = _check_arguments(f, y0, alpha, h, n_steps, history, corrector_iterations)
    a = float(alpha)
    h = float(h)
    N = int(n_steps)
    d = y0v.size

    b = rect_weights(a, N + 1)
    omega = pt_weights(a, N + 2)
    e = pt_endpoint(a, N + 2)
    cP = h**a / gamma(a + 1.0)
    cC = h**a / gamma(a + 2.0)
    exact = history == "exact"
    if exact:
        sigma = np.zeros(0)
        wP = wC = np.zeros(0)
    else:
        soe = soe_power_kernel(1.0 - a, float(N + 2), float(tol))
        sigma = soe.sigma
        wP = a * soe.weight * _phi_rect(sigma)
        wC = a * (a + 1.0) * soe.weight * _hat_moments(sigma)[0]
    decay = np.exp(-sigma)
    UP = np.zeros((sigma.size, d))
    UC = np.zeros((sigma.size, d))

    t = np.arange(N + 1) * h
    y = np.empty((N + 1, d))
    F = np.empty((N + 1, d))
    y[0] = y0v
    F[0] = _as_state(f(0.0, y0v.copy()), d, "t=0", 0)
    args = (UP, UC, decay, wP, wC, b, omega, e, y0v, cP, cC, exact)
    if isinstance(f, CPUDispatcher):
        done = _solve_nb(f, N, h, F, y, *args, corrector_iterations)
        if done != N + 1:
            raise ConfigError(
                f"solve_fode: f(t, y) returned a non-finite value at step {done} "
                f"(t={done * h!r}); the solution blew up, reduce h or check f"
            )
        return FODESolution(t, y[:, 0] if scalar else y)
    yp = np.empty(d)
    base = np.empty(d)
    for n in range(N):
        t1 = t[n + 1]
        if not _begin_step_nb(n, F, *args, yp, base):
            raise ConfigError(
                f"solve_fode: f(t, y) returned a non-finite value at step {n} (t={t[n]!r}); "
                "the solution blew up, reduce h or check f"
            )
        yc = yp
        for _ in range(corrector_iterations):
            fp = _as_state(f(t1, yc), d, f"t={t1!r}", n + 1)
            yc = base + cC * fp
        y[n + 1] = yc
        F[n + 1] = _as_state(f(t1, yc), d, f"t={t1!r}", n + 1)
    if not np.all(np.isfinite(F[N])):
        raise ConfigError(
            f"solve_fode: f(t, y) returned a non-finite value at step {N}; reduce h or check f"
        )
    return FODESolution(t, y[:, 0] if scalar else y)
