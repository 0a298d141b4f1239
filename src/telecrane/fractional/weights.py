"""Convolution weights of the discretisations, computed without cancellation.

Every streamed method is written as one discrete convolution on the grid ``t_k = k h``::

    out_k = C * ( sum_{m=0}^{k} omega_m g_{k-m} + e_k f_0 )           (g_0 = 0)

* L1 (Caputo, order 2 - nu):   ``g_j = f_j - f_{j-1}``, ``omega_m = (m+1)^(1-nu) - m^(1-nu)``,
  ``C = h^-nu / Gamma(2 - nu)``, ``e_k = 0``.
* L1 (Riemann-Liouville): as Caputo plus the exact singular term
  ``f_0 t_k^-nu / Gamma(1 - nu)``, i.e. ``e_k = (1 - nu) k^-nu`` for ``k >= 1``; at ``k = 0``
  the term is replaced by its mean over the first step, ``e_0 = 1`` (value ``f_0 h^-nu /
  Gamma(2 - nu)``).
* Product trapezoidal (``I^mu``, order 2):  ``g_j = f_j`` for ``j >= 1``, ``omega_0 = 1``,
  ``omega_m = (m+1)^(mu+1) - 2 m^(mu+1) + (m-1)^(mu+1)``, ``e_k = (k-1)^(mu+1) - (k-mu-1) k^mu``,
  ``C = h^mu / Gamma(mu + 2)`` (Diethelm, Ford & Freed 2002, eq. (3.4)).

The naive differences of large powers lose up to ``2 log10(k)`` digits (9 at k = 45,000);
here they are evaluated by ``expm1/log1p`` and by binomial series in ``1/m``.
"""

from __future__ import annotations

import numpy as np
from scipy.special import gamma

__all__ = [
    "gl_weights",
    "l1_extra",
    "l1_weights",
    "pt_endpoint",
    "pt_weights",
    "rect_weights",
]

_SERIES_FROM = 4  # use the binomial series for m >= this (direct formula loses <= m^2 there)
_SERIES_TERMS = 64


def _binom_coeffs(p: float, n: int) -> np.ndarray:
    """Generalised binomial coefficients C(p, j), j = 0..n-1."""
    c = np.empty(n)
    c[0] = 1.0
    for j in range(1, n):
        c[j] = c[j - 1] * (p - j + 1) / j
    return c


def rect_weights(q: float, n: int) -> np.ndarray:
    """``(m+1)^q - m^q`` for ``m = 0..n-1`` (q > 0), accurate to round-off."""
    m = np.arange(n, dtype=float)
    out = np.empty(n)
    out[0] = 1.0
    mm = m[1:]
    out[1:] = mm**q * np.expm1(q * np.log1p(1.0 / mm))
    return out


def l1_weights(nu: float, n: int) -> np.ndarray:
    """L1 weights ``b_m = (m+1)^(1-nu) - m^(1-nu)``, ``m = 0..n-1``; at nu = 1: ``[1, 0, ...]``."""
    if nu == 1.0:
        out = np.zeros(n)
        out[0] = 1.0
        return out
    return rect_weights(1.0 - nu, n)


def l1_extra(nu: float, n: int) -> np.ndarray:
    """Riemann-Liouville start term ``e_k`` (see module docstring), ``k = 0..n-1``."""
    out = np.empty(n)
    out[0] = 1.0
    k = np.arange(1, n, dtype=float)
    out[1:] = (1.0 - nu) * k**-nu
    return out


def pt_weights(mu: float, n: int) -> np.ndarray:
    """Product-trapezoidal interior weights ``omega_m`` (``omega_0 = 1``), ``m = 0..n-1``."""
    p = mu + 1.0
    out = np.empty(n)
    out[0] = 1.0
    m_direct = np.arange(1, min(n, _SERIES_FROM), dtype=float)
    out[1 : 1 + m_direct.size] = (m_direct + 1) ** p - 2 * m_direct**p + (m_direct - 1) ** p
    if n > _SERIES_FROM:
        m = np.arange(_SERIES_FROM, n, dtype=float)
        c = _binom_coeffs(p, _SERIES_TERMS)
        # second central difference: m^p * 2 * sum_{i >= 1} C(p, 2i) m^-2i  (Horner in m^-2)
        y = 1.0 / (m * m)
        s = np.zeros_like(m)
        for i in range((_SERIES_TERMS - 1) // 2, 0, -1):
            s = s * y + c[2 * i]
        out[_SERIES_FROM:] = 2.0 * m**p * (s * y)
    return out


def pt_endpoint(mu: float, n: int) -> np.ndarray:
    """Product-trapezoidal weight of ``f_0``: ``e_k = (k-1)^(mu+1) - (k-mu-1) k^mu``; e_0 = 0."""
    p = mu + 1.0
    out = np.zeros(n)
    k_direct = np.arange(1, min(n, _SERIES_FROM), dtype=float)
    out[1 : 1 + k_direct.size] = (k_direct - 1) ** p - (k_direct - p) * k_direct ** (p - 1)
    if n > _SERIES_FROM:
        k = np.arange(_SERIES_FROM, n, dtype=float)
        c = _binom_coeffs(p, _SERIES_TERMS)
        out[_SERIES_FROM:] = k**p * _tail2(c, -1.0 / k)
    return out


def _tail2(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``sum_{j >= 2} c_j x^j`` by Horner's rule."""
    s = np.zeros_like(x)
    for j in range(c.size - 1, 1, -1):
        s = s * x + c[j]
    return s * x * x


def gl_weights(order: float, n: int) -> np.ndarray:
    """Grünwald-Letnikov weights ``(-1)^j C(order, j)``, j = 0..n-1 (order < 0: integral)."""
    w = np.empty(n)
    w[0] = 1.0
    j = np.arange(1, n, dtype=float)
    w[1:] = np.cumprod(1.0 - (order + 1.0) / j)
    return w


def l1_scale(nu: float, h: float) -> float:
    """``C = h^-nu / Gamma(2 - nu)``."""
    return float(h**-nu / gamma(2.0 - nu))


def pt_scale(mu: float, h: float) -> float:
    """``C = h^mu / Gamma(mu + 2)``."""
    return float(h**mu / gamma(mu + 2.0))
