"""The closed-form (Mittag-Leffler) prediction used by the report."""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane import reproduce as R
from telecrane.reproduce import closed_form as CF

from ..support.convergence import local_eoc


def _ml(z, a):
    from pymittagleffler import mittag_leffler

    return np.real(np.asarray(mittag_leffler(np.asarray(z, dtype=float), a, 1.0)))


@pytest.mark.parametrize("alpha", [1.0, 0.95, 0.9])
def test_gl_solver_is_first_order_against_mittag_leffler(alpha):
    # D^a y + lam y = 0, y(0) = 1 has y = E_a(-lam t^a) (the relaxation equation).
    lam, T = 0.6, 5.0
    errs = []
    hs = (0.02, 0.01, 0.005)
    for h in hs:
        t = np.arange(0.0, T + 0.5 * h, h)
        y = CF._gl_linear(alpha, lam, 1.0, np.zeros_like(t), h)
        errs.append(float(np.max(np.abs(y - _ml(-lam * t**alpha, alpha)))))
    orders = local_eoc(hs, errs)
    assert np.all(np.abs(orders - 1.0) < 0.15), f"errors {errs}, fitted orders {orders}"


def test_compiled_kernel_equals_python_reference():
    rng = np.random.default_rng(1)
    f = rng.normal(size=400)
    w = np.cumprod(np.r_[1.0, 1.0 - 1.9 / np.arange(1, 400)])
    z1, z2 = np.zeros(400), np.zeros(400)
    CF._gl_linear_nb(w, f, 0.35, 0.2, 0.01**-0.9, z1)
    CF._gl_linear_py(w, f, 0.35, 0.2, 0.01**-0.9, z2)
    assert np.max(np.abs(z1 - z2)) <= 1e-12 * np.max(np.abs(z2)), np.max(np.abs(z1 - z2))


def test_alpha_one_matches_the_exponential_closed_form():
    # alpha = 1: e(t) = (e0 + c) exp(-lam t) - c until it reaches 0 (c = eta/lam sgn e0), and
    # ea' = -lam ea + e, whose solution is written out below.
    lam, eta, ea0 = 0.35, 0.015, -math.pi / 6
    e0 = lam * ea0
    out = R.closed_form_channel(1.0, lam, eta, ea0, e0, 30.0, h=5e-3)
    c = eta / lam * np.sign(e0)
    t_star = math.log((e0 + c) / c) / lam
    assert out["t_reach"] == pytest.approx(t_star, abs=5e-3)
    t = out["t"]

    def ea_exact(tt):
        tt = np.asarray(tt)
        before = (
            ea0 * np.exp(-lam * tt)
            + (e0 + c) * tt * np.exp(-lam * tt)
            - c * (1 - np.exp(-lam * tt)) / lam
        )
        at = (
            ea0 * math.exp(-lam * t_star)
            + (e0 + c) * t_star * math.exp(-lam * t_star)
            - c * (1 - math.exp(-lam * t_star)) / lam
        )
        return np.where(tt < t_star, before, at * np.exp(-lam * (tt - t_star)))

    err = np.max(np.abs(out["ea"] - ea_exact(t)))
    # Richardson extrapolation of a first-order scheme; the kink of e at t_star limits it.
    assert err < 2e-4 * abs(ea0), f"largest difference {err}"


def test_fractional_prediction_keeps_an_algebraic_tail():
    # At alpha < 1 the error left at 45 s is far larger than at alpha = 1 (algebraic decay).
    lam, eta, ea0 = 0.35, 0.015, -math.pi / 6
    e_1 = R.closed_form_channel(1.0, lam, eta, ea0, lam * ea0, 45.0, h=1e-2)["ea"][-1]
    e_09 = R.closed_form_channel(0.9, lam, eta, ea0, lam * ea0, 45.0, h=1e-2)
    assert abs(e_09["ea"][-1]) > 100 * abs(e_1)
    assert e_09["ea_err"] < 1e-2 * abs(e_09["ea"][-1])
