"""The two-parameter Mittag-Leffler function ``E_{a,b}(z) = sum_k z^k / Gamma(a k + b)``.

A wrapper of ``pymittagleffler`` (Garrappa's algorithm, SIAM J. Numer. Anal. 53 (2015) 1350,
by inversion of the Laplace transform on an optimal contour) with three repairs, each found by
measuring it against mpmath at 30 digits (``tests/fractional/make_ml_reference.py``):

* ``|z| <= 1``: the Taylor series in float64 (the terms are bounded by 1.13 and the sum has no
  cancellation to speak of); Garrappa's algorithm loses up to 7.6e-13 relative there for
  ``b = 2`` and 1.6e-11 for ``a = 1, b = 2``;
* ``a = 1, b = 1``: ``exp(z)``; ``a = 1, b = 2``: ``expm1(z) / z``;
* real ``z < 0`` with ``|z|^(1/a) >= 60`` (``0 < a < 1``): the asymptotic series
  ``E_{a,b}(z) = -sum_{k>=1} z^-k / Gamma(b - a k)`` (Podlubny 1999, Theorem 1.4), truncated
  where its terms' envelope is smallest and used only where that envelope (the error
  estimate) is below 1e-16 of the value; there Garrappa's algorithm loses up to 1.2e-13
  relative for ``b = a`` (``E_{a,a}`` decays like ``z^-2``), the series about 2e-16;
* real ``z`` returns a real array (the imaginary part of the wrapped result is round-off and is
  checked to be below 1e-12 of the modulus before being dropped).

Measured relative error against mpmath on real ``z in [-50, 0]`` (328 points,
``a in {0.1, 0.25, 0.5, 0.6, 0.75, 0.9, 0.95, 0.99, 1}``): at most 3.7e-14 for ``b = 1``,
5.8e-15 for ``b = 2`` and 5.0e-13 for ``b = a`` (at ``a = 0.99``, ``z = -50``, where
``E_{a,a} = 4.3e-6`` is a small difference and Garrappa's algorithm loses digits; absolute
error 2e-18). See ``docs/fractional.md``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import gammaln, rgamma

from telecrane.errors import ConfigError

__all__ = ["mittag_leffler"]

_TAYLOR_RADIUS = 1.0
_ASYMPTOTIC_FROM = 60.0  # use the asymptotic series on z < 0 where |z|^(1/a) >= this


def _taylor(z: np.ndarray, a: float, b: float) -> np.ndarray:
    """Taylor series, |z| <= 1: terms decay like 1/Gamma(a k + b)."""
    # number of terms: 1/Gamma(a k + b) < 1e-18 (log Gamma grows like x log x)
    k_max = 8
    while True:
        x = a * k_max + b
        if x > 2.0 and math.lgamma(x) > 42.0:
            break
        k_max += 8
    k = np.arange(k_max + 1, dtype=float)
    c = rgamma(a * k + b)
    out = np.zeros_like(z)
    for j in range(k_max, -1, -1):  # Horner
        out = out * z + c[j]
    return out


def _asymptotic(z: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """``-sum_{k>=1} z^-k / Gamma(b - a k)`` (z < 0, 0 < a < 1) and its error estimate.

    The terms are truncated where their envelope ``|z|^-k Gamma(1 - b + a k) / pi`` (from
    ``1/Gamma(x) = Gamma(1 - x) sin(pi x) / pi``) is smallest; the envelope there is returned
    as the error estimate (the exponentially small remainder of the divergent series).
    """
    out = np.zeros_like(z)
    est = np.full_like(z, np.inf)
    active = np.ones(z.shape, dtype=bool)
    logabs = np.log(np.abs(z))
    zinv = 1.0 / z
    p = np.ones_like(z)
    for k in range(1, 2000):
        p = p * zinv
        x = 1.0 - b + a * k
        env = np.exp(-k * logabs + (gammaln(x) if x > 0 else 0.0)) / np.pi
        grow = active & (env > est)
        active &= ~grow
        out = np.where(active, out - p * rgamma(b - a * k), out)
        est = np.where(active, env, est)
        if not np.any(active):
            break
        active &= ~(env < 1e-20 * np.abs(out))
    return out, est


def mittag_leffler(z, a: float, b: float = 1.0) -> np.ndarray:
    """Mittag-Leffler function ``E_{a,b}(z)``, vectorised over ``z``.

    Parameters
    ----------
    z
        Real or complex scalar or array.
    a
        ``a > 0``.
    b
        ``b`` real (default 1; ``E_a = E_{a,1}``).

    Returns
    -------
    ndarray
        Same shape as ``z``; real when ``z`` is real.

    Examples
    --------
    ``E_{1,1}(z) = exp(z)``, ``E_{2,1}(-z^2) = cos z``, ``E_{a,1}(0) = 1``; the solution of
    ``D_C^a y = -lam y``, ``y(0) = 1`` is ``y = E_a(-lam t^a)``.
    """
    for name, v in (("a", a), ("b", b)):
        if isinstance(v, bool) or not isinstance(v, int | float | np.floating):
            raise ConfigError(f"mittag_leffler: expected a real {name}, got {v!r}")
        if not math.isfinite(v):
            raise ConfigError(f"mittag_leffler: expected a finite {name}, got {v!r}")
    a = float(a)
    b = float(b)
    if not a > 0:
        raise ConfigError(f"mittag_leffler: expected a > 0, got a={a!r}")
    zin = np.asarray(z)
    if zin.dtype.kind not in "biufc":
        raise ConfigError(f"mittag_leffler: expected numeric z, got dtype {zin.dtype}")
    is_complex = zin.dtype.kind == "c"
    zz = zin.astype(complex if is_complex else float)
    if not np.all(np.isfinite(zz)):
        raise ConfigError("mittag_leffler: expected finite z, got NaN or inf")
    shape = zz.shape
    zf = zz.ravel()
    out = np.empty_like(zf)
    if a == 1.0 and b == 1.0:
        out[:] = np.exp(zf)
        return out.reshape(shape)
    if a == 1.0 and b == 2.0:
        nz = zf != 0
        out[~nz] = 1.0
        out[nz] = np.expm1(zf[nz]) / zf[nz]
        return out.reshape(shape)
    small = np.abs(zf) <= _TAYLOR_RADIUS
    if np.any(small):
        out[small] = _taylor(zf[small], a, b)
    if a < 1.0 and not is_complex:
        asym = ~small & (zf < 0) & (np.abs(zf) ** (1.0 / a) >= _ASYMPTOTIC_FROM)
        if np.any(asym):
            v, est = _asymptotic(zf[asym], a, b)
            ok = est <= 1e-16 * np.abs(v)  # else leave the point to Garrappa's algorithm
            idx = np.flatnonzero(asym)
            out[idx[ok]] = v[ok]
            asym[idx[~ok]] = False
        small = small | asym
    if np.any(~small):
        from pymittagleffler import mittag_leffler as _ml

        v = np.asarray(_ml(zf[~small].astype(complex), a, b))
        if not is_complex:
            bad = np.abs(v.imag) > 1e-12 * np.maximum(np.abs(v), 1e-300)
            if np.any(bad):  # pragma: no cover - never seen on the real axis
                raise ArithmeticError(
                    "mittag_leffler: pymittagleffler returned a complex value for real z"
                )
            v = v.real
        out[~small] = v
    return out.reshape(shape)
