"""Whole-signal methods: closed forms, convergence orders, pycaputo as oracle, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import gamma

from telecrane.errors import ConfigError
from telecrane.fractional import (
    L1,
    CaputoDerivative,
    FractionalIntegral,
    GrunwaldLetnikov,
    ProductTrapezoidal,
    RiemannLiouvilleDerivative,
    evaluate,
    mittag_leffler,
)

from ..support.convergence import eoc, local_eoc

NUS = [0.1, 0.3, 0.5, 0.7, 0.9]


def _grid(h: float, t_end: float = 1.0) -> np.ndarray:
    return np.arange(round(t_end / h) + 1) * h


@pytest.mark.parametrize("nu", NUS)
def test_caputo_and_rl_of_powers_and_constants(nu):
    h = 1e-3
    t = _grid(h)
    tt = t[1:]
    # L1 is exact for linear f: D t = t^(1-nu) / Gamma(2-nu), D_C 1 = 0, D_RL 1 = t^-nu/Gamma(1-nu)
    for op in (CaputoDerivative(nu), RiemannLiouvilleDerivative(nu)):
        out = evaluate(op, t, h)
        np.testing.assert_allclose(out[1:], tt ** (1 - nu) / gamma(2 - nu), rtol=1e-12)
    assert np.max(np.abs(evaluate(CaputoDerivative(nu), np.ones_like(t), h))) == 0.0
    rl1 = evaluate(RiemannLiouvilleDerivative(nu), np.ones_like(t), h)
    np.testing.assert_allclose(rl1[1:], tt**-nu / gamma(1 - nu), rtol=1e-12)
    # they differ by f(0) t^-nu / Gamma(1-nu): f = 3 + t^2
    f = 3.0 + t**2
    diff = evaluate(RiemannLiouvilleDerivative(nu), f, h) - evaluate(CaputoDerivative(nu), f, h)
    np.testing.assert_allclose(diff[1:], 3.0 * tt**-nu / gamma(1 - nu), rtol=1e-12)
    # t^2 and t^3 (L1 error O(h^(2-nu)))
    for k in (2, 3):
        exact = gamma(k + 1) / gamma(k + 1 - nu) * t ** (k - nu)
        err = np.max(np.abs(evaluate(CaputoDerivative(nu), t**k, h) - exact))
        assert err < 5 * h ** (2 - nu), f"t^{k}: max err {err:.3e}"


@pytest.mark.parametrize("nu", NUS)
def test_caputo_of_sine_through_mittag_leffler(nu):
    """D_C^nu sin t = t^(1-nu) E_{2,2-nu}(-t^2)."""
    h = 1e-3
    t = _grid(h)
    exact = t ** (1 - nu) * mittag_leffler(-(t**2), 2.0, 2.0 - nu)
    err = np.max(np.abs(evaluate(CaputoDerivative(nu), np.sin(t), h) - exact))
    assert err < 2 * h ** (2 - nu), f"max err {err:.3e}"


@pytest.mark.parametrize("mu", [0.3, 0.5, 1.0, 1.5, 1.9, 2.5])
def test_integrals_of_powers_and_sine(mu):
    h = 1e-3
    t = _grid(h)
    # product trapezoidal is exact for linear f (FFT round-off: relative to the largest value)
    exact_lin = 2 * t**mu / gamma(mu + 1) + t ** (mu + 1) / gamma(mu + 2)
    err = np.max(np.abs(evaluate(FractionalIntegral(mu), 2 + t, h) - exact_lin))
    assert err < 1e-13 * np.max(exact_lin), f"I^{mu} (2 + t): max err {err:.3e}"
    exact = t ** (mu + 1) * mittag_leffler(-(t**2), 2.0, 2.0 + mu)  # I^mu sin t
    err = np.max(np.abs(evaluate(FractionalIntegral(mu), np.sin(t), h) - exact))
    assert err < h**2, f"I^{mu} sin: max err {err:.3e}"


def _eoc(op, method, f, exact_at_1, hs):
    errs = []
    for h in hs:
        t = _grid(h)
        errs.append(abs(evaluate(op, f(t), h, method)[-1] - exact_at_1))
    return eoc(hs, errs), errs


HS = np.array([1 / 16, 1 / 32, 1 / 64, 1 / 128, 1 / 256])


def _cases():
    for nu in (0.2, 0.5, 0.8):
        caputo_sin = float(mittag_leffler(-1.0, 2.0, 2.0 - nu))
        rl = 1 / gamma(1 - nu) + caputo_sin  # D_RL (1 + sin t) at t = 1
        yield CaputoDerivative(nu), L1(), np.sin, caputo_sin
        yield RiemannLiouvilleDerivative(nu), L1(), lambda t: 1 + np.sin(t), rl
        yield CaputoDerivative(nu), GrunwaldLetnikov(), np.sin, caputo_sin
        yield RiemannLiouvilleDerivative(nu), GrunwaldLetnikov(), lambda t: 1 + np.sin(t), rl
    for mu in (0.5, 1.0, 1.5):
        ex = float(mittag_leffler(-1.0, 2.0, 2.0 + mu))
        yield FractionalIntegral(mu), ProductTrapezoidal(), np.sin, ex
        yield FractionalIntegral(mu), GrunwaldLetnikov(), np.sin, ex


@pytest.mark.parametrize(
    ("op", "method", "f", "exact"),
    list(_cases()),
    ids=lambda v: repr(v) if not callable(v) else None,
)
def test_estimated_order_of_convergence(op, method, f, exact):
    """Slope of log(error at t = 1) over 5 step sizes, within 0.2 of the declared order."""
    slope, errs = _eoc(op, method, f, exact, HS)
    declared = method.order(op)
    assert abs(slope - declared) < 0.2, (
        f"{method} {op}: EOC {slope:.3f}, declared {declared}, errors {errs}"
    )


def _gl_grid_eoc(op, exact, skip_first: bool) -> tuple[np.ndarray, np.ndarray]:
    """Relative 2-norm errors over the whole grid of [0, 1] of GL on f = 1 + t^3, f(0) = 1."""
    errs = []
    ns = np.array([64, 128, 256, 512, 1024])
    for n in ns:
        t = np.linspace(0.0, 1.0, n + 1)
        y = evaluate(op, 1.0 + t**3, 1.0 / n, GrunwaldLetnikov())
        k = slice(1, None) if skip_first else slice(None)
        errs.append(np.linalg.norm(y[k] - exact(t[k])) / np.linalg.norm(exact(t[k])))
    errs = np.asarray(errs)
    return errs, local_eoc(1.0 / ns, errs)


@pytest.mark.parametrize("nu", [0.1, 0.5, 0.9])
def test_gl_rl_derivative_is_first_order_on_the_grid_with_f0(nu):
    """D_RL^nu (1 + t^3) = t^-nu / G(1-nu) + 6 t^(3-nu) / G(4-nu): order 1 in the grid norm.

    The plain Podlubny sum on f (before the fix) was 11 % off at the first sample and of
    order 0.04-0.37 in this norm; f(0) is now treated exactly as L1 treats it.
    """

    def exact(t):
        return t**-nu / gamma(1 - nu) + 6 * t ** (3 - nu) / gamma(4 - nu)

    errs, eoc = _gl_grid_eoc(RiemannLiouvilleDerivative(nu), exact, skip_first=True)
    assert np.all(eoc > 0.95), f"nu={nu}: grid-norm EOC {eoc}, errors {errs}"
    h = 1 / 64
    t = np.linspace(0.0, 1.0, 65)
    y = evaluate(RiemannLiouvilleDerivative(nu), 1.0 + t**3, h, GrunwaldLetnikov())
    assert abs(y[1] - exact(h)) / exact(h) < 1e-3  # the first sample: the plain sum was 11 % off
    # the k = 0 value (the derivative is singular there) is L1's: the mean over the first step
    l1 = evaluate(RiemannLiouvilleDerivative(nu), 1.0 + t**3, h, L1())
    assert y[0] == pytest.approx(l1[0], rel=1e-14)


@pytest.mark.parametrize("mu", [0.3, 0.9, 1.5])
def test_gl_integral_is_first_order_on_the_grid_with_f0(mu):
    """I^mu (1 + t^3) = t^mu / G(1+mu) + 6 t^(3+mu) / G(4+mu), 0 at t = 0: order 1 on the grid."""

    def exact(t):
        return t**mu / gamma(1 + mu) + 6 * t ** (3 + mu) / gamma(4 + mu)

    errs, eoc = _gl_grid_eoc(FractionalIntegral(mu), exact, skip_first=False)
    assert np.all(eoc > 0.95), f"mu={mu}: grid-norm EOC {eoc}, errors {errs}"
    t = np.linspace(0.0, 1.0, 9)
    assert evaluate(FractionalIntegral(mu), 1.0 + t**3, 0.125, GrunwaldLetnikov())[0] == 0.0


def test_methods_refuse_wrong_operators():
    with pytest.raises(ConfigError, match="ProductTrapezoidal"):
        L1().order(FractionalIntegral(0.5))
    with pytest.raises(ConfigError, match="L1"):
        ProductTrapezoidal().order(CaputoDerivative(0.5))
    with pytest.raises(ConfigError, match="operator"):
        GrunwaldLetnikov().order("D")
    with pytest.raises(ConfigError, match="method"):
        evaluate(CaputoDerivative(0.5), np.ones(4), 0.1, method="L1")


def test_evaluate_bad_input():
    op = CaputoDerivative(0.5)
    with pytest.raises(ConfigError, match="n >= 1"):
        evaluate(op, np.array([]), 0.1)
    with pytest.raises(ConfigError, match="finite"):
        evaluate(op, np.array([0.0, math.nan, 1.0]), 0.1)
    with pytest.raises(ConfigError, match="h > 0"):
        evaluate(op, np.ones(3), 0.0)
    with pytest.raises(ConfigError, match="uniform"):
        evaluate(op, np.ones(4), np.array([0.0, 0.1, 0.3, 0.4]))
    with pytest.raises(ConfigError, match="uniform"):
        evaluate(op, np.ones(3), np.array([0.5, 0.6, 0.7]))
    with pytest.raises(ConfigError, match="shape"):
        evaluate(op, np.ones(3), np.array([0.0, 0.1]))
    # a uniform grid given as an array is accepted and equals the step form
    t = np.linspace(0, 1, 11)
    np.testing.assert_array_equal(evaluate(op, t**2, t), evaluate(op, t**2, 0.1))
    # 2-D input: channels are independent
    f = np.stack([t, t**2], axis=1)
    out = evaluate(op, f, 0.1)
    np.testing.assert_allclose(out[:, 1], evaluate(op, t**2, 0.1), rtol=1e-14)


# ---------------------------------------------------------------- pycaputo as oracle
def _pycaputo():
    pytest.importorskip("pycaputo", reason="pycaputo (the peer used as oracle) is not installed")
    from pycaputo.differentiation import caputo as pcc
    from pycaputo.differentiation import diff
    from pycaputo.differentiation import riemann_liouville as pcrl
    from pycaputo.differentiation.grunwald_letnikov import GrunwaldLetnikov as PGL
    from pycaputo.grid import make_uniform_points
    from pycaputo.quadrature import quad
    from pycaputo.quadrature.riemann_liouville import Trapezoidal as PTrap

    return pcc, pcrl, PGL, PTrap, diff, quad, make_uniform_points


@pytest.mark.parametrize("nu", [0.1, 0.5, 0.9])
def test_pycaputo_derivatives_agree_to_roundoff(nu):
    pcc, pcrl, PGL, _, diff, _, make_uniform_points = _pycaputo()
    n, h = 401, 0.01
    p = make_uniform_points(n, 0.0, (n - 1) * h)
    f = np.cos(2 * p.x) + 0.5 + np.sign(np.sin(9 * p.x))
    cases = [
        (diff(pcc.L1(nu), f, p), evaluate(CaputoDerivative(nu), f, h, L1())),
        (diff(pcrl.L1(nu), f, p), evaluate(RiemannLiouvilleDerivative(nu), f, h, L1())),
        # pycaputo's GL adds f(0) x^-nu / Gamma(1-nu) to the sum over f - f(0)
        (
            diff(PGL(nu), f, p) - f[0] * np.r_[np.nan, p.x[1:] ** -nu] / gamma(1 - nu),
            evaluate(CaputoDerivative(nu), f, h, GrunwaldLetnikov()),
        ),
        # ... which is the same definition as our GL Riemann-Liouville derivative (k >= 1;
        # pycaputo leaves k = 0 undefined, NaN)
        (diff(PGL(nu), f, p), evaluate(RiemannLiouvilleDerivative(nu), f, h, GrunwaldLetnikov())),
    ]
    for theirs, ours in cases:
        err = np.max(np.abs(theirs[1:] - ours[1:])) / np.max(np.abs(ours))
        assert err < 1e-13, f"nu={nu}: max rel diff {err:.3e}"


@pytest.mark.parametrize("mu", [0.5, 1.1, 1.9])
def test_pycaputo_trapezoidal_integral_agrees_to_roundoff(mu):
    _, _, _, PTrap, _, quad, make_uniform_points = _pycaputo()
    n, h = 401, 0.01
    p = make_uniform_points(n, 0.0, (n - 1) * h)
    f = np.cos(2 * p.x) + 0.5 + np.sign(np.sin(9 * p.x))
    theirs = quad(PTrap(-mu), f, p)
    ours = evaluate(FractionalIntegral(mu), f, h)
    err = np.max(np.abs(theirs[1:] - ours[1:])) / np.max(np.abs(ours))
    # pycaputo forms (m+1)^(mu+1) - 2 m^(mu+1) + (m-1)^(mu+1) directly and loses ~2 log10(m)
    # digits; ours avoids the cancellation (tests/fractional/test_weights.py)
    assert err < 1e-12, f"mu={mu}: max rel diff {err:.3e}"


@pytest.mark.parametrize("nu", [0.1, 0.2, 0.5])
def test_rl_derivative_is_left_inverse_of_integral(nu):
    """D_RL^nu I^nu f = f (the property the controller's outer operator relies on, spec 4),
    and D_C^nu I^nu f = f - (I^nu f)(0) = f as well, since I^nu f vanishes at 0.

    On the grid the composition converges to f; at t in [0.5, 1] the error falls like
    h^(1 + nu) (measured 1.12, 1.25, 1.50 for nu = 0.1, 0.2, 0.5): L1 is applied to
    I^nu f ~ t^nu, which is not smooth at 0, so its order 2 - nu is not reached.
    """
    errs, hs = [], [1 / 50, 1 / 100, 1 / 200, 1 / 400]
    for h in hs:
        t = _grid(h)
        f = np.cos(3 * t) + 0.5
        g = evaluate(RiemannLiouvilleDerivative(nu), evaluate(FractionalIntegral(nu), f, h), h)
        errs.append(np.max(np.abs(g - f)[t >= 0.5]))
    slope = eoc(hs, errs)
    assert errs[-1] < 1e-3 and abs(slope - (1 + nu)) < 0.2, (
        f"nu={nu}: errors {errs}, EOC {slope:.2f}"
    )


def test_linearity_to_roundoff():
    rng = np.random.default_rng(3)
    f, g = rng.standard_normal((2, 500))
    for op in (CaputoDerivative(0.4), RiemannLiouvilleDerivative(0.3), FractionalIntegral(1.3)):
        for method in (None, GrunwaldLetnikov()):
            lhs = evaluate(op, 2.0 * f - 3.0 * g, 0.01, method)
            rhs = 2.0 * evaluate(op, f, 0.01, method) - 3.0 * evaluate(op, g, 0.01, method)
            err = np.max(np.abs(lhs - rhs)) / np.max(np.abs(lhs))
            assert err < 1e-13, f"{op} {method}: {err:.2e}"
