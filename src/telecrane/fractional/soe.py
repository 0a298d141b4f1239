"""Sum-of-exponentials (SOE) approximation of the power kernel ``x^-beta`` on ``[1, X]``.

Construction (Jiang, Zhang, Zhang & Zhang 2017, "Fast evaluation of the Caputo fractional
derivative and its applications to fractional diffusion equations", Commun. Comput. Phys. 21,
Section 3), from the Laplace representation, exact for ``x > 0``::

    x^-beta = 1/Gamma(beta) int_0^inf s^(beta - 1) exp(-s x) ds,      0 < beta < 1

* ``s in [0, a]``: Gauss-Jacobi quadrature with weight ``s^(beta - 1)`` (the singularity is
  integrated exactly; ``exp(-s x)`` is a polynomial-like function there since ``a X = O(1)``);
* ``s in [a, S]``: Gauss-Legendre on panels of equal width in ``y = log s`` (the integrand
  ``exp(beta y - x e^y)`` is analytic and smooth in ``y``). Jiang et al. use dyadic panels in
  ``s``, i.e. panels of width ``log 2`` in ``y``; wider panels with more nodes give fewer
  exponentials for the same accuracy (70-86 instead of 88-104 for tol 1e-12 on [1, 45001]);
* ``s > S``: dropped, ``S`` chosen so that the tail is below ``tol / 10`` at ``x = 1``.

All weights are positive, so summing the exponentials loses nothing to cancellation. The
configurations (Jacobi nodes, Legendre nodes per panel, panel width) are tried from the
smallest total number of exponentials up; the first whose *measured* maximum relative error on
a dense check grid of ``[1, X]`` (all integers up to 2000 and 4000 log-spaced points) is below
``tol`` is kept, with its measured error. ``beta = 0`` gives the exact single term ``exp(0 x)``.

In grid units (``x = t / h``) one approximation serves every step size.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from scipy.special import gammaln, roots_jacobi, roots_legendre

from telecrane.errors import ConfigError

__all__ = ["SOE", "soe_power_kernel"]


class SOE(NamedTuple):
    """``x^-beta ~= sum_i weight[i] exp(-sigma[i] x)`` for ``x in [1, x_max]``."""

    sigma: np.ndarray
    """exponents sigma_i >= 0 (1 / grid step)"""
    weight: np.ndarray
    """weights w_i > 0"""
    beta: float
    """beta: kernel exponent, 0 <= beta < 1"""
    x_max: float
    """X: upper end of the range (grid steps)"""
    tol: float
    """requested maximum relative error"""
    error: float
    """measured maximum relative error on the check grid"""

    @property
    def n_exp(self) -> int:
        """Number of exponentials."""
        return int(self.sigma.size)


def _check_grid(x_max: float) -> np.ndarray:
    xi = np.arange(1.0, min(x_max, 2000.0) + 1.0)
    xl = np.geomspace(1.0, x_max, 4000)
    return np.unique(np.concatenate([xi, xl, [x_max]]))


def _build(beta: float, x_max: float, tol: float, n_jac: int, n_leg: int, width: float):
    lg = gammaln(beta)
    a = 1.0 / x_max
    # Gauss-Jacobi on [0, a] with weight s^(beta-1): s = a (1 + xi) / 2
    xi, lam = roots_jacobi(n_jac, 0.0, beta - 1.0)
    s_j = 0.5 * a * (1.0 + xi)
    w_j = np.exp(beta * math.log(0.5 * a) - lg) * lam
    # tail cut: s^(beta-1) e^-s / Gamma(beta) < tol/10 (x >= 1) => S ~ log(1/tol) + margin
    s_max = max(2.0, math.log(10.0 / tol) + 3.0)
    while math.exp((beta - 1.0) * math.log(s_max) - s_max - lg) > 0.1 * tol:
        s_max *= 1.2
    y0, y1 = math.log(a), math.log(s_max)
    n_pan = max(1, math.ceil((y1 - y0) / width))
    edges = np.linspace(y0, y1, n_pan + 1)
    z, wz = roots_legendre(n_leg)
    half = 0.5 * (edges[1:] - edges[:-1])
    mid = 0.5 * (edges[1:] + edges[:-1])
    y = (mid[:, None] + half[:, None] * z[None, :]).ravel()
    wy = (half[:, None] * wz[None, :]).ravel()
    s_l = np.exp(y)
    w_l = np.exp(beta * y - lg) * wy
    return np.concatenate([s_j, s_l]), np.concatenate([w_j, w_l])


def _rel_error(sigma: np.ndarray, weight: np.ndarray, beta: float, x: np.ndarray) -> float:
    approx = np.exp(-np.outer(x, sigma)) @ weight
    return float(np.max(np.abs(approx * x**beta - 1.0)))


@functools.lru_cache(maxsize=64)
def _soe_cached(beta: float, x_max: float, tol: float) -> SOE:
    if beta == 0.0:
        return SOE(np.zeros(1), np.ones(1), 0.0, x_max, tol, 0.0)
    x = _check_grid(x_max)
    x_coarse = np.unique(np.concatenate([np.arange(1.0, 51.0), np.geomspace(1.0, x_max, 300)]))
    y_range = math.log(x_max) + math.log(math.log(10.0 / tol) + 3.0)
    candidates = sorted(
        (n_jac + n_leg * max(1, math.ceil(y_range / width)), n_jac, n_leg, width)
        for n_leg in range(6, 21, 2)
        for width in (1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0)
        for n_jac in (4, 6, 8, 12)
    )
    best = None
    for _, n_jac, n_leg, width in candidates:  # smallest first; the first that passes wins
        sigma, weight = _build(beta, x_max, tol, n_jac, n_leg, width)
        if _rel_error(sigma, weight, beta, x_coarse) > tol:  # cheap screen first
            continue
        err = _rel_error(sigma, weight, beta, x)
        if err <= tol:
            best = SOE(sigma, weight, beta, x_max, tol, err)
            break
    if best is None:
        raise ConfigError(
            f"soe_power_kernel: could not reach tol={tol!r} for beta={beta!r} on "
            f"[1, {x_max!r}]; expected tol >= 1e-14, raise tol"
        )
    return best


def soe_power_kernel(beta: float, x_max: float, tol: float = 1e-12) -> SOE:
    """Sum-of-exponentials approximation of ``x^-beta`` on ``[1, x_max]``.

    Parameters
    ----------
    beta
        Exponent, ``0 <= beta < 1``.
    x_max
        Upper end of the range (``>= 1``), in grid steps (``n_max`` for a stream).
    tol
        Maximum relative error, ``1e-15 < tol < 1``.

    Returns
    -------
    SOE
        Exponents, weights and the measured maximum relative error on ``[1, x_max]``.
    """
    if not 0.0 <= beta < 1.0:
        raise ConfigError(f"soe_power_kernel: expected 0 <= beta < 1, got beta={beta!r}")
    if not (math.isfinite(x_max) and x_max >= 1.0):
        raise ConfigError(f"soe_power_kernel: expected x_max >= 1, got {x_max!r}")
    if not 1e-15 < tol < 1.0:
        raise ConfigError(
            f"soe_power_kernel: expected 1e-15 < tol < 1, got tol={tol!r}; 1e-12 is the default"
        )
    return _soe_cached(float(beta), float(max(x_max, 2.0)), float(tol))
