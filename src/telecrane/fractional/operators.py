"""Fractional operators: *what* is computed, apart from *how* (see :mod:`.methods`).

All operators act on a signal given on the uniform grid ``t_k = k h`` starting at ``t_0 = 0``
(the lower terminal of every operator is the first sample).

Definitions (``Gamma`` is Euler's gamma function)::

    I^mu f(t)     = 1/Gamma(mu) * int_0^t (t - s)^(mu - 1) f(s) ds                 mu > 0
    D_RL^nu f(t)  = d/dt I^(1 - nu) f(t)                                       0 <= nu <= 1
    D_C^nu f(t)   = I^(1 - nu) f'(t) = D_RL^nu (f - f(0))(t)                    0 <  nu <= 1

so that ``D_RL^nu f = D_C^nu f + f(0) t^(-nu) / Gamma(1 - nu)``. The limits are exact: ``I^1`` is
the integral, ``D^1`` the first derivative (both kinds), ``D_RL^0`` the identity. The paper
(Tuan & Duong 2022, Section 3) writes every operator as Caputo; the project specification
(``docs/model.md`` section 4) explains why the outer ``D^{2(1 - alpha)}`` of the control law must
be Riemann-Liouville.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from telecrane.errors import ConfigError

__all__ = [
    "CaputoDerivative",
    "FractionalIntegral",
    "FractionalOperator",
    "RiemannLiouvilleDerivative",
]


def _check_real(cls: str, name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(
            f"{cls}.{name}: expected a real number, got {value!r} of type "
            f"{type(value).__name__}; pass a float such as 0.9"
        )
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(f"{cls}.{name}: expected a finite number, got {v!r}")
    return v


class FractionalOperator:
    """Base class of the operators. Subclasses are frozen dataclasses with one order field."""

    @property
    def order(self) -> float:
        """Order of the operator: positive for derivatives, negative for integrals."""
        raise NotImplementedError


@dataclass(frozen=True)
class CaputoDerivative(FractionalOperator):
    """Caputo derivative ``D_C^nu f = I^(1 - nu) f'`` of order ``0 < nu <= 1``.

    At ``nu = 1`` it is the first derivative. At the first sample (``t = 0``) every
    discretisation returns 0 (the Caputo derivative of a signal starting at its initial value).
    """

    nu: float
    """nu: order of the derivative, 0 < nu <= 1 (dimensionless); the result has units of
    [f] s^-nu."""

    def __post_init__(self) -> None:
        v = _check_real("CaputoDerivative", "nu", self.nu)
        if not 0.0 < v <= 1.0:
            if v > 1.0:
                hint = (
                    "orders above 1 are not supported (for 1 < nu <= 2 differentiate once, "
                    "then apply CaputoDerivative(nu - 1) to the derivative)"
                )
            elif v == 0.0:
                hint = "for nu = 0 use RiemannLiouvilleDerivative(0.0) (the identity)"
            else:
                hint = "a negative order is an integral: use FractionalIntegral(mu=-nu)"
            raise ConfigError(f"CaputoDerivative.nu: expected 0 < nu <= 1, got {v!r}; {hint}")
        object.__setattr__(self, "nu", v)

    @property
    def order(self) -> float:
        return self.nu


@dataclass(frozen=True)
class RiemannLiouvilleDerivative(FractionalOperator):
    """Riemann-Liouville derivative ``D_RL^nu f = d/dt I^(1 - nu) f`` of order ``0 <= nu <= 1``.

    ``nu = 0`` is the identity exactly. For ``f(0) != 0`` the derivative is singular at
    ``t = 0`` (it contains ``f(0) t^-nu / Gamma(1 - nu)``); the discretisations return a finite,
    documented first value (see :class:`telecrane.fractional.methods.L1`).
    """

    nu: float
    """nu: order of the derivative, 0 <= nu <= 1 (dimensionless); the result has units of
    [f] s^-nu."""

    def __post_init__(self) -> None:
        v = _check_real("RiemannLiouvilleDerivative", "nu", self.nu)
        if not 0.0 <= v <= 1.0:
            raise ConfigError(
                f"RiemannLiouvilleDerivative.nu: expected 0 <= nu <= 1, got {v!r}; orders above "
                "1 are not supported, for integrals use FractionalIntegral(mu)"
            )
        object.__setattr__(self, "nu", v)

    @property
    def order(self) -> float:
        return self.nu


@dataclass(frozen=True)
class FractionalIntegral(FractionalOperator):
    """Riemann-Liouville fractional integral ``I^mu`` of order ``mu > 0``.

    ``mu = 1`` is the ordinary integral from 0. At the first sample it returns 0.
    """

    mu: float
    """mu: order of the integral, mu > 0 (dimensionless); the result has units of [f] s^mu."""

    def __post_init__(self) -> None:
        v = _check_real("FractionalIntegral", "mu", self.mu)
        if not v > 0.0:
            raise ConfigError(
                f"FractionalIntegral.mu: expected mu > 0, got {v!r}; mu = 0 is the identity "
                "(RiemannLiouvilleDerivative(0.0))"
            )
        object.__setattr__(self, "mu", v)

    @property
    def order(self) -> float:
        return -self.mu
