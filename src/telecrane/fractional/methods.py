"""Whole-signal discretisations (*how*) of the operators on the uniform grid ``t_k = k h``.

=====================  ==========================  =============================================
method                 operators                   order (declared by ``method.order(op)``)
=====================  ==========================  =============================================
GrunwaldLetnikov       Caputo, RL, integral        1
L1                     Caputo, RL                  2 - nu (smooth signals)
ProductTrapezoidal     integral                    2 (smooth signals)
=====================  ==========================  =============================================

Grünwald-Letnikov (Podlubny 1999, eq. (7.4)): with ``g_j = (-1)^j binom(p, j)``,
``p = nu`` (derivatives) or ``p = -mu`` (integral), the sum ``h^-p sum_{j=0}^{k} g_j g_{k-j}``
is applied to ``g = f - f_0`` for every operator, and the operator of the constant ``f_0`` is
added exactly, as :class:`L1` does: ``f_0 t_k^-nu / Gamma(1 - nu)`` for the RL derivative
(at ``k = 0`` its mean over the first step, ``f_0 h^-nu / Gamma(2 - nu)``, the value L1 gives)
and ``f_0 t_k^mu / Gamma(1 + mu)`` for the integral (0 at ``k = 0``). The plain Podlubny sum
on ``f`` itself is first order only at a fixed ``t > 0``: its error near ``t = 0`` decays like
``h^(1 - nu)`` (11 % at the first sample), so its order in a norm over the grid is far below
1; on ``f - f_0`` the sum is first order on the whole grid for smooth signals.

L1 and product trapezoidal are the convolutions of :mod:`.weights` (the same formulas as the
streams of :mod:`.stream`), evaluated here by FFT convolution in O(n log n).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from telecrane.errors import ConfigError
from telecrane.fractional.operators import (
    CaputoDerivative,
    FractionalIntegral,
    FractionalOperator,
    RiemannLiouvilleDerivative,
)
from telecrane.fractional.weights import (
    gl_weights,
    l1_extra,
    l1_scale,
    l1_weights,
    pt_endpoint,
    pt_scale,
    pt_weights,
)

__all__ = ["L1", "GrunwaldLetnikov", "Method", "ProductTrapezoidal", "evaluate"]

_DIRECT_MAX = 256  # below this many samples convolve directly (exact sums, no FFT round-off)


class Method:
    """A discretisation; subclasses implement ``order(op)`` and ``_apply``."""

    def order(self, op: FractionalOperator) -> float:
        """Declared order of convergence for ``op`` (smooth signals)."""
        raise NotImplementedError

    def _apply(self, op: FractionalOperator, f: np.ndarray, h: float) -> np.ndarray:
        raise NotImplementedError


def _conv(omega: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``out_k = sum_{m=0}^{k} omega_m g_{k-m}`` along axis 0 of g (n, c)."""
    n = g.shape[0]
    if n <= _DIRECT_MAX:
        out = np.empty_like(g)
        for k in range(n):
            out[k] = omega[: k + 1] @ g[k::-1]
        return out
    from scipy.signal import fftconvolve  # lazy: scipy.signal takes ~0.7 s to import

    return fftconvolve(omega[:, None], g, axes=0)[:n]


@dataclass(frozen=True)
class GrunwaldLetnikov(Method):
    """Grünwald-Letnikov sums, first order (Podlubny 1999, Section 7.2)."""

    def order(self, op: FractionalOperator) -> float:
        _check_op(op)
        return 1.0

    def _apply(self, op, f, h):
        n = f.shape[0]
        g = f - f[0]
        f0 = f[0][None, :]
        if isinstance(op, FractionalIntegral):
            t_mu = (np.arange(n, dtype=float) * h) ** op.mu / math.gamma(1.0 + op.mu)
            return h**op.mu * _conv(gl_weights(-op.mu, n), g) + t_mu[:, None] * f0
        out = h**-op.nu * _conv(gl_weights(op.nu, n), g)
        if isinstance(op, RiemannLiouvilleDerivative):
            # the RL derivative of the constant f_0, exactly as in L1 (same k = 0 value)
            out += l1_scale(op.nu, h) * l1_extra(op.nu, n)[:, None] * f0
        return out


@dataclass(frozen=True)
class L1(Method):
    """L1 scheme (piecewise-linear interpolation of f), order ``2 - nu``.

    Caputo: ``C sum_{m=0}^{k-1} b_m (f_{k-m} - f_{k-m-1})``, ``b_m = (m+1)^(1-nu) - m^(1-nu)``,
    ``C = h^-nu / Gamma(2 - nu)`` (Oldham & Spanier 1974; Lin & Xu 2007). Riemann-Liouville adds
    the exact term ``f_0 t_k^-nu / Gamma(1 - nu)`` for ``k >= 1`` and, at ``k = 0``, its mean
    over the first step, ``f_0 h^-nu / Gamma(2 - nu)`` (finite, consistent: ``nu = 0`` gives
    ``f`` itself, ``nu = 1`` gives ``(f_k - f_{k-1}) / h`` with ``f_{-1} = 0``).
    """

    def order(self, op: FractionalOperator) -> float:
        _check_op(op)
        if isinstance(op, FractionalIntegral):
            raise ConfigError(
                "L1: expected a Caputo or Riemann-Liouville derivative, got "
                f"{op!r}; use ProductTrapezoidal() or GrunwaldLetnikov() for integrals"
            )
        return 2.0 - op.nu

    def _apply(self, op, f, h):
        self.order(op)
        n = f.shape[0]
        nu = op.nu
        if isinstance(op, RiemannLiouvilleDerivative) and nu == 0.0:
            return f.copy()  # the identity, exactly (the sum below gives it up to round-off)
        g = np.zeros_like(f)
        g[1:] = np.diff(f, axis=0)
        acc = _conv(l1_weights(nu, n), g)
        if isinstance(op, RiemannLiouvilleDerivative):
            acc += l1_extra(nu, n)[:, None] * f[0][None, :]
        return l1_scale(nu, h) * acc


@dataclass(frozen=True)
class ProductTrapezoidal(Method):
    """Product-trapezoidal quadrature of ``I^mu`` (piecewise-linear f), order 2.

    ``I^mu f(t_k) ~= h^mu / Gamma(mu + 2) * (e_k f_0 + sum_{j=1}^{k} omega_{k-j} f_j)`` with the
    weights of :func:`telecrane.fractional.weights.pt_weights` (Diethelm, Ford & Freed 2002,
    eq. (3.4)); ``mu = 1`` is the cumulative trapezoid.
    """

    def order(self, op: FractionalOperator) -> float:
        _check_op(op)
        if not isinstance(op, FractionalIntegral):
            raise ConfigError(
                f"ProductTrapezoidal: expected a FractionalIntegral, got {op!r}; use L1() or "
                "GrunwaldLetnikov() for derivatives"
            )
        return 2.0

    def _apply(self, op, f, h):
        self.order(op)
        n = f.shape[0]
        g = f.copy()
        g[0] = 0.0
        acc = _conv(pt_weights(op.mu, n), g)
        acc += pt_endpoint(op.mu, n)[:, None] * f[0][None, :]
        return pt_scale(op.mu, h) * acc


def _check_op(op: object) -> None:
    if not isinstance(op, CaputoDerivative | RiemannLiouvilleDerivative | FractionalIntegral):
        raise ConfigError(
            "expected an operator (CaputoDerivative, RiemannLiouvilleDerivative or "
            f"FractionalIntegral), got {op!r}"
        )


def default_method(op: FractionalOperator) -> Method:
    """L1 for derivatives, product trapezoidal for integrals."""
    _check_op(op)
    return ProductTrapezoidal() if isinstance(op, FractionalIntegral) else L1()


def _grid_step(h, n: int) -> float:
    """Validate ``h`` (a step, or the grid itself) and return the step."""
    if isinstance(h, np.ndarray | list | tuple):
        t = np.asarray(h, dtype=float)
        if t.ndim != 1 or t.size != n:
            raise ConfigError(
                f"evaluate: expected a grid t of shape ({n},) matching f, got shape {t.shape}"
            )
        if n < 2:
            raise ConfigError("evaluate: a grid needs at least 2 points to define its step")
        if not np.all(np.isfinite(t)):
            raise ConfigError("evaluate: the grid contains NaN or inf")
        dt = np.diff(t)
        step = (t[-1] - t[0]) / (n - 1)
        if t[0] != 0.0 or not step > 0 or np.max(np.abs(dt - step)) > 1e-9 * step:
            raise ConfigError(
                "evaluate: expected a uniform grid t_k = k h starting at 0, got t[0]="
                f"{t[0]!r} and steps from {dt.min()!r} to {dt.max()!r}; resample the signal "
                "onto a uniform grid"
            )
        return float(step)
    if isinstance(h, bool) or not isinstance(h, int | float | np.floating):
        raise ConfigError(f"evaluate: expected a step h > 0 (s) or a grid array, got {h!r}")
    h = float(h)
    if not (math.isfinite(h) and h > 0):
        raise ConfigError(f"evaluate: expected a step h > 0 (s), got {h!r}")
    return h


def evaluate(op: FractionalOperator, f, h, method: Method | None = None) -> np.ndarray:
    """Apply ``op`` to a whole sampled signal.

    Parameters
    ----------
    op
        The operator.
    f
        Samples ``f(t_k)``, shape (n,) or (n, c) (c channels), n >= 1, finite.
    h
        Grid step (s), grid ``t_k = k h``; or the grid ``t`` itself (shape (n,), uniform,
        starting at 0), which is checked.
    method
        :class:`L1` (default for derivatives), :class:`ProductTrapezoidal` (default for
        integrals) or :class:`GrunwaldLetnikov`.

    Returns
    -------
    ndarray
        ``(op f)(t_k)``, the shape of ``f``.
    """
    arr = np.asarray(f, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[0] == 0:
        raise ConfigError(
            f"evaluate: expected f of shape (n,) or (n, c) with n >= 1, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.argmax(~np.isfinite(arr.reshape(arr.shape[0], -1)).any(axis=1)))
        raise ConfigError(f"evaluate: expected finite samples, got NaN/inf at index {bad}")
    step = _grid_step(h, arr.shape[0])
    if method is None:
        method = default_method(op)
    if not isinstance(method, Method):
        raise ConfigError(
            f"evaluate: expected a method (L1(), GrunwaldLetnikov(), ProductTrapezoidal()), "
            f"got {method!r}"
        )
    method.order(op)
    squeeze = arr.ndim == 1
    f2 = arr[:, None] if squeeze else arr
    out = method._apply(op, np.ascontiguousarray(f2), step)
    return out[:, 0] if squeeze else out
