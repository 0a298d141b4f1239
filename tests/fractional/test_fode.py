"""Fractional ODE solver: Mittag-Leffler solution, order, fast vs exact, pycaputo PECE."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from telecrane.errors import ConfigError
from telecrane.fractional import mittag_leffler, solve_fode

from ..support.convergence import eoc


def _decay(t, y):
    return -y


@numba.njit(cache=True)
def _decay_nb(t, y):
    return -y


@pytest.mark.parametrize("alpha", [0.3, 0.6, 0.9, 1.0])
def test_relaxation_order_of_convergence(alpha):
    """D^a y = -y, y(0) = 1 has y = E_a(-t^a); PECE error at fixed t: O(h^(1+a)).

    (The solution is not smooth at 0; in the first steps the error decays more slowly, about
    like h^(2a) for a < 1, see docs/fractional.md. The order is measured at t = 1.)
    """
    hs = np.array([1 / 40, 1 / 80, 1 / 160, 1 / 320, 1 / 640])
    errs = []
    for h in hs:
        sol = solve_fode(_decay, 1.0, alpha, h, round(1 / h))
        errs.append(abs(sol.y[-1] - float(mittag_leffler(-1.0, alpha))))
    slope = eoc(hs, errs)
    declared = min(1.0 + alpha, 2.0)
    assert abs(slope - declared) < 0.2, f"alpha={alpha}: EOC {slope:.3f}, errors {errs}"


def test_relaxation_45000_steps_accuracy():
    """The benchmark's case: D^0.9 y = -y, h = 1e-3, 45,000 steps, max error <= 2e-7."""
    sol = solve_fode(_decay_nb, 1.0, 0.9, 1e-3, 45_000)
    err = np.max(np.abs(sol.y - mittag_leffler(-(sol.t**0.9), 0.9)))
    assert err <= 2e-7, f"max error {err:.3e}"


@pytest.mark.parametrize("alpha", [0.2, 0.5, 0.95])
def test_fast_history_matches_exact(alpha):
    rhs = lambda t, y: np.array([-y[0] + np.sin(3 * t), -0.5 * y[1] * abs(y[0])])  # noqa: E731
    y0 = np.array([1.0, 2.0])
    a = solve_fode(rhs, y0, alpha, 0.01, 3000, history="fast")
    b = solve_fode(rhs, y0, alpha, 0.01, 3000, history="exact")
    err = np.max(np.abs(a.y - b.y)) / np.max(np.abs(b.y))
    assert err < 1e-10, f"fast vs exact: {err:.3e}"


def test_compiled_rhs_path_equals_python_path():
    a = solve_fode(_decay, np.array([1.0, -2.0]), 0.7, 0.01, 2000, corrector_iterations=2)
    b = solve_fode(_decay_nb, np.array([1.0, -2.0]), 0.7, 0.01, 2000, corrector_iterations=2)
    np.testing.assert_allclose(a.y, b.y, rtol=1e-14, atol=1e-15)
    assert a.y.shape == (2001, 2)


def test_components_are_independent():
    y0 = np.array([1.0, 3.0, -0.5])
    sol = solve_fode(_decay, y0, 0.8, 0.01, 500)
    single = solve_fode(_decay, 3.0, 0.8, 0.01, 500)
    np.testing.assert_allclose(sol.y[:, 1], single.y, rtol=1e-13)


def test_pycaputo_pece_agrees_to_roundoff():
    pytest.importorskip("pycaputo", reason="pycaputo (the peer used as oracle) is not installed")
    from pycaputo import fracevolve
    from pycaputo.controller import make_fixed_controller
    from pycaputo.derivatives import CaputoDerivative as D
    from pycaputo.fode import caputo as pfc

    alpha, h, n = 0.8, 0.01, 300

    def rhs(t, y):
        return -y + np.sin(t)

    stepper = pfc.PECE(
        ds=(D(alpha),),
        control=make_fixed_controller(h, tstart=0.0, nsteps=n),
        source=rhs,
        y0=(np.array([1.0]),),
        corrector_iterations=1,
    )
    theirs = fracevolve(stepper, dtinit=h)
    ours = solve_fode(rhs, np.array([1.0]), alpha, h, n)
    np.testing.assert_allclose(np.asarray(theirs.t), ours.t, rtol=1e-12)
    err = np.max(np.abs(np.asarray(theirs.y).ravel() - ours.y[:, 0]))
    assert err < 1e-12, f"max |pycaputo PECE - ours| = {err:.3e}"


def test_bad_input():
    for kwargs, msg in (
        ({"alpha": 0.0}, "alpha"),
        ({"alpha": 1.5}, "alpha"),
        ({"h": 0.0}, "h > 0"),
        ({"n_steps": 0}, "n_steps"),
        ({"history": "slow"}, "history"),
        ({"corrector_iterations": 0}, "corrector"),
        ({"y0": np.array([np.nan])}, "finite"),
    ):
        args = {"f": _decay, "y0": 1.0, "alpha": 0.5, "h": 0.1, "n_steps": 3} | kwargs
        with pytest.raises(ConfigError, match=msg):
            solve_fode(**args)
    with pytest.raises(ConfigError, match="shape"):
        solve_fode(lambda t, y: np.zeros(3), np.ones(2), 0.5, 0.1, 3)
    with pytest.raises(ConfigError, match="non-finite"):
        solve_fode(lambda t, y: y * np.inf, 1.0, 0.5, 0.1, 3)
    with pytest.raises(ConfigError, match="callable"):
        solve_fode(3.0, 1.0, 0.5, 0.1, 3)


def _pece_reference(f, y0, a, h, n):
    """Readable NumPy PECE (Diethelm, Ford & Freed 2002, eqs. (3.4)-(3.7)), direct weights."""
    from math import gamma

    y = np.empty(n + 1)
    F = np.empty(n + 1)
    y[0] = y0
    F[0] = f(0.0, y0)
    for k in range(n):  # predict y_{k+1}
        j = np.arange(k + 1)
        b = (k + 1 - j) ** a - (k - j) ** a
        yp = y0 + h**a / gamma(a + 1) * np.dot(b, F[: k + 1])
        m = k + 1
        w = np.empty(k + 1)
        w[0] = (m - 1) ** (a + 1) - (m - a - 1) * m**a
        jj = np.arange(1, k + 1)
        w[1:] = (m - jj + 1) ** (a + 1) - 2 * (m - jj) ** (a + 1) + (m - jj - 1) ** (a + 1)
        y[m] = y0 + h**a / gamma(a + 2) * (f(m * h, yp) + np.dot(w, F[: k + 1]))
        F[m] = f(m * h, y[m])
    return y


@pytest.mark.parametrize("history", ["exact", "fast"])
def test_matches_readable_numpy_reference(history):
    def rhs(t, y):
        return -2.0 * y + np.cos(t)

    ref = _pece_reference(rhs, 0.5, 0.7, 0.02, 200)
    ours = solve_fode(rhs, 0.5, 0.7, 0.02, 200, history=history).y
    err = np.max(np.abs(ours - ref))
    assert err < 1e-13, f"{history}: max |ours - reference| = {err:.3e}"
