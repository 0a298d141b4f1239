"""Mittag-Leffler function: closed forms, mpmath reference at 30 digits, bad input."""

from __future__ import annotations

import csv
import pathlib

import numpy as np
import pytest
from scipy.special import erfcx

from telecrane.errors import ConfigError
from telecrane.fractional import mittag_leffler

DATA = pathlib.Path(__file__).with_name("data") / "ml_reference.csv"


def test_closed_forms():
    z = np.linspace(-50, 5, 221)
    np.testing.assert_allclose(mittag_leffler(z, 1.0), np.exp(z), rtol=1e-15)
    x = np.linspace(0, 6, 61)
    np.testing.assert_allclose(mittag_leffler(-(x**2), 2.0), np.cos(x), atol=1e-13)
    for a in (0.1, 0.5, 0.9, 1.0, 1.7):
        assert mittag_leffler(0.0, a) == 1.0
    # E_{1/2}(-x) = exp(x^2) erfc(x)
    xs = np.linspace(0, 50, 101)
    np.testing.assert_allclose(mittag_leffler(-xs, 0.5), erfcx(xs), rtol=1e-13)
    # E_{1,2}(z) = (e^z - 1) / z
    zz = np.array([-50.0, -3.0, -1e-8, 1e-3])
    np.testing.assert_allclose(mittag_leffler(zz, 1.0, 2.0), np.expm1(zz) / zz, rtol=1e-15)


def test_against_mpmath_reference():
    """Relative error vs mpmath (30 digits, ``make_ml_reference.py``), 0 < a <= 1, z in [-50, 0].

    b in {1, 2}: < 1e-13. b = a: < 1e-12 (measured worst 5e-13 at a = 0.99, z = -50, where
    E_{a,a} = 4.3e-6 is the small difference of large parts; absolute error 2e-18).
    """
    with DATA.open(newline="") as fh:  # closed again: an open file left behind is an error
        rows = list(csv.DictReader(fh))
    assert len(rows) >= 300
    worst: dict[str, tuple[float, object]] = {}
    for r in rows:
        a, b, z = float(r["a"]), float(r["b"]), float(r["z"])
        ref = float(r["E_ab_z"])
        got = float(mittag_leffler(np.array([z]), a, b)[0])
        rel = abs(got - ref) / abs(ref)
        key = "b=a" if (b == a and a != 1.0) else "b in {1, 2}"
        if rel >= worst.get(key, (0.0, None))[0]:
            worst[key] = (rel, (a, b, z, got, ref))
    limits = {"b in {1, 2}": 1e-13, "b=a": 1e-12}
    for key, (rel, where) in worst.items():
        assert rel < limits[key], (
            f"{key}: largest relative error {rel:.3e} at (a, b, z, got, ref) = {where}"
        )


def test_vectorised_shapes_and_types():
    z = -np.linspace(0, 10, 12).reshape(3, 4)
    out = mittag_leffler(z, 0.8, 1.2)
    assert out.shape == (3, 4) and out.dtype == np.float64
    flat = np.array([float(mittag_leffler(v, 0.8, 1.2)) for v in z.ravel()])
    np.testing.assert_array_equal(out.ravel(), flat)
    zc = mittag_leffler(np.array([-1.0 + 0.5j]), 0.7)
    assert zc.dtype == np.complex128


def test_bad_input():
    with pytest.raises(ConfigError, match="a > 0"):
        mittag_leffler(1.0, 0.0)
    with pytest.raises(ConfigError, match="finite z"):
        mittag_leffler(np.array([np.nan]), 0.5)
    with pytest.raises(ConfigError, match="real b"):
        mittag_leffler(1.0, 0.5, "1")
