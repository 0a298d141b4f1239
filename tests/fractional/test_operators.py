"""Operators, weights and the sum-of-exponentials kernel: validation and accuracy."""

from __future__ import annotations

import dataclasses
import math

import mpmath as mp
import numpy as np
import pytest

from telecrane.errors import ConfigError
from telecrane.fractional import (
    CaputoDerivative,
    FractionalIntegral,
    RiemannLiouvilleDerivative,
    soe_power_kernel,
)
from telecrane.fractional.weights import l1_weights, pt_endpoint, pt_weights


def test_operator_ranges():
    assert CaputoDerivative(1).nu == 1.0 and CaputoDerivative(0.5).order == 0.5
    assert RiemannLiouvilleDerivative(0.0).nu == 0.0
    assert FractionalIntegral(1.9).order == -1.9
    for bad in (0.0, -0.1, 1.01, math.nan, math.inf):
        with pytest.raises(ConfigError, match=r"CaputoDerivative\.nu"):
            CaputoDerivative(bad)
    for bad in (-1e-9, 1.2, math.nan):
        with pytest.raises(ConfigError, match=r"RiemannLiouvilleDerivative\.nu"):
            RiemannLiouvilleDerivative(bad)
    for bad in (0.0, -1.0, math.inf):
        with pytest.raises(ConfigError, match=r"FractionalIntegral\.mu"):
            FractionalIntegral(bad)
    for bad in ("0.5", True, None):
        with pytest.raises(ConfigError, match="real number"):
            CaputoDerivative(bad)
    with pytest.raises(dataclasses.FrozenInstanceError):
        CaputoDerivative(0.5).nu = 0.6  # type: ignore[misc]


@pytest.mark.parametrize("mu", [0.3, 1.0, 1.5, 1.9, 3.3])
def test_weights_have_no_cancellation(mu):
    """Weights at m up to 49,999 against mpmath (40 digits): 2e-15 relative."""
    mp.mp.dps = 40
    n = 50_000
    w, e = pt_weights(mu, n), pt_endpoint(mu, n)
    b = l1_weights(mu / 4, n)
    p = mp.mpf(mu) + 1
    q = 1 - mp.mpf(mu / 4)
    worst = 0.0
    for m in (1, 2, 3, 4, 5, 10, 100, 1000, 45_000, 49_999):
        ref_w = (m + 1) ** p - 2 * mp.mpf(m) ** p + (m - 1) ** p
        ref_e = (m - 1) ** p - (m - p) * mp.mpf(m) ** (p - 1)
        ref_b = (m + 1) ** q - mp.mpf(m) ** q
        for got, ref in ((w[m], ref_w), (e[m], ref_e), (b[m], ref_b)):
            worst = max(worst, abs(float((got - ref) / ref)))
    assert worst < 2e-15, worst


@pytest.mark.parametrize("beta", [0.05, 0.1, 0.2, 0.5, 0.9, 0.95])
@pytest.mark.parametrize(("x_max", "tol"), [(45_001.0, 1e-12), (500_001.0, 1e-12), (1e4, 1e-8)])
def test_soe_accuracy_and_size(beta, x_max, tol):
    """sum w_i exp(-s_i x) vs x^-beta on [1, x_max], checked on an independent grid."""
    s = soe_power_kernel(beta, x_max, tol)
    x = np.concatenate([np.arange(1.0, 500.0), np.geomspace(1.3, x_max, 3001)])
    rel = np.max(np.abs((np.exp(-np.outer(x, s.sigma)) @ s.weight) * x**beta - 1))
    assert rel <= tol, f"beta={beta}: max rel err {rel:.3e} with {s.n_exp} exponentials"
    assert np.all(s.weight > 0) and np.all(s.sigma >= 0)
    assert s.n_exp <= 130


def test_soe_bad_input():
    for args in ((1.0, 100.0), (-0.1, 100.0), (0.5, 0.5), (0.5, 100.0, 0.0)):
        with pytest.raises(ConfigError):
            soe_power_kernel(*args)
