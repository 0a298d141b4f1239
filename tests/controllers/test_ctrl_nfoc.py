"""NFOC (43), (46)-(48): cross-paths against independent implementations of the law."""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane.controllers import NFOC, NFOCConfig, make_controller
from telecrane.crane.kernels import reduced_nb
from telecrane.crane.operating_point import holding_inputs
from telecrane.fractional import (
    CaputoDerivative,
    FractionalIntegral,
    RiemannLiouvilleDerivative,
)

from ..support.convergence import eoc

try:  # the contract's names (docs/architecture.md)
    from telecrane.fractional import L1, ProductTrapezoidal, evaluate
except ImportError:  # pragma: no cover - until the package re-exports them
    from telecrane.fractional.methods import L1, ProductTrapezoidal, evaluate

LAM = np.array([0.9, 0.35, 0.6])
RHO = np.array([[1.0, 0.0], [0.0, 1.1], [0.0, 0.0]])
ETA = 1e-3 * np.array([12.0, 15.0, 14.0])
BETA = np.array([2.2, 2.9, 3.1, 2.4, 3.05])
C = np.array([-0.4, -0.2, 0.0, 0.4, 0.25])
B = np.array([0.15, 0.2, 0.2, 0.15, 0.15])


def _g(z):
    return np.array([np.exp(-np.sum((z - C[j]) ** 2) / (2 * B[j] ** 2)) for j in range(5)])


def integer_order_law(model, ref, X, Ts, beta):
    """Spec section 3's neural controller, written independently (Wdot by the trapezoid)."""
    n = X.shape[0]
    U, E, LH = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    W = np.zeros((5, 3))
    Wdot_prev = None
    for k in range(n):
        q, dq = X[k, :5], X[k, 5:]
        red = model.reduced(q, dq)
        ea, eu = q[:3] - ref[:3], q[3:] - ref[3:]
        e = dq[:3] + LAM * ea + RHO @ eu
        g = _g(q - ref)
        Wdot = -beta[:, None] * np.outer(g, np.linalg.solve(red.Meq, e))
        if k > 0:
            W = W + 0.5 * Ts * (Wdot_prev + Wdot)
        Wdot_prev = Wdot
        Lhat = W.T @ g
        bracket = (
            2 * LAM * dq[:3] + LAM**2 * ea + RHO @ dq[3:] + LAM * (RHO @ eu) + ETA * np.sign(e)
        )
        U[k] = (red.L_nom + Lhat - red.Meq @ bracket) / red.Jua
        E[k], LH[k] = e, Lhat
    return U, E, LH


@pytest.mark.parametrize("beta_scale", [1.0, 1e7])
def test_alpha1_equals_integer_order_law(model, ref, x0, h, beta_scale):
    """alpha = 1: the fractional NFOC is the integer-order law to round-off (both paths).

    beta_scale = 1e7 makes Lhat comparable to the inputs, so the estimator term is tested too.
    """
    n = 3000
    X = h.smooth_trajectory(ref, n)
    beta = BETA * beta_scale
    U0, E0, L0 = integer_order_law(model, ref, X, h.TS, beta)
    ctrl = NFOC(NFOCConfig(alpha=1.0, beta=tuple(beta)))
    _, U1, I1 = h.run_numpy(ctrl, model, ref, x0, X)
    cc = ctrl.compile(model, ref, x0, h.TS, n)
    U2, I2 = h.run_compiled(cc, X)
    assert np.max(np.abs(L0)) > (1e-6 if beta_scale == 1 else 1e2), "estimator inactive"
    for name, a, b, tol in (
        ("u numpy", U1, U0, 1e-12),
        ("u compiled", U2, U0, 1e-12),
        ("e numpy", I1[:, :3], E0, 1e-12),
        ("e compiled", I2[:, :3], E0, 1e-12),
        ("Lhat numpy", I1[:, 3:], L0, 1e-10),
        ("Lhat compiled", I2[:, 3:], L0, 1e-10),
    ):
        err = h.rel_err(a, b)
        assert err <= tol, f"{name}: largest relative difference {err:.3e} > {tol:g}"


@pytest.mark.parametrize("alpha", [0.9, 0.95, 0.4])
def test_fractional_law_against_whole_signal_operators(model, ref, x0, h, alpha):
    """alpha < 1 (exact history): the streaming law equals the law rebuilt from whole-signal
    operators (fractional.evaluate: L1 Caputo, L1 Riemann-Liouville, product trapezoid; for
    alpha < 0.5 the outer D^nu, nu > 1, is the backward difference of D^{nu-1})."""
    n = 600
    X = h.smooth_trajectory(ref, n)
    beta = BETA * 1e7
    ctrl = NFOC(NFOCConfig(alpha=alpha, history="exact", beta=tuple(beta)))
    _, U1, I1 = h.run_numpy(ctrl, model, ref, x0, X)

    f = X[:, :5] - ref
    da = evaluate(CaputoDerivative(alpha), f, h.TS, method=L1())
    ea, eu = f[:, :3], f[:, 3:]
    e = da[:, :3] + LAM * ea + eu @ RHO.T
    v = (
        2 * LAM * da[:, :3]
        + LAM**2 * ea
        + da[:, 3:] @ RHO.T
        + LAM * (eu @ RHO.T)
        + ETA * np.sign(e)
    )
    nu = 2 * (1 - alpha)
    if nu <= 1:
        w = evaluate(RiemannLiouvilleDerivative(nu), v, h.TS, method=L1())
    else:
        y = evaluate(RiemannLiouvilleDerivative(nu - 1), v, h.TS, method=L1())
        w = np.diff(y, axis=0, prepend=0.0) / h.TS
    Y = np.empty((n, 15))
    G = np.empty((n, 5))
    reds = [model.reduced(X[k, :5], X[k, 5:]) for k in range(n)]
    for k in range(n):
        G[k] = _g(f[k])
        Y[k] = np.outer(G[k], np.linalg.solve(reds[k].Meq, e[k])).ravel()
    Iy = evaluate(FractionalIntegral(2 - alpha), Y, h.TS, method=ProductTrapezoidal())
    U0 = np.empty((n, 3))
    L0 = np.empty((n, 3))
    for k in range(n):
        W = -beta[:, None] * Iy[k].reshape(5, 3)
        L0[k] = W.T @ G[k]
        U0[k] = (reds[k].L_nom + L0[k] - reds[k].Meq @ w[k]) / reds[k].Jua
    for name, a, b, tol in (
        ("u", U1, U0, 1e-12),
        ("e", I1[:, :3], e, 1e-12),
        ("Lhat", I1[:, 3:], L0, 1e-12),
    ):
        err = h.rel_err(a, b)
        print(f"alpha={alpha} {name}: largest relative difference {err:.2e}")
        assert err <= tol, f"alpha={alpha} {name}: largest relative difference {err:.3e}"


@pytest.mark.parametrize(
    ("name", "kw"), [("nfoc", {"alpha": 1.0}), ("nfoc", {"alpha": 0.9}), ("smc", {})]
)
def test_at_target_output_is_static_holding_input(model, ref, x0, h, name, kw):
    """At the target with zero rates (whole history there), e = 0, sgn(0) = 0, and the output
    is exactly the nominal model's static holding input L_nom / Jua (of the compiled nominal
    model, reduced_nb, that the law runs on; model.reduced equals it to round-off)."""
    ctrl = make_controller(name, **kw)
    xt = np.concatenate([ref, np.zeros(5)])
    X = np.tile(xt, (5, 1))
    _, U, INFO = h.run_numpy(ctrl, model, ref, x0, X)
    Meq, Lnom, Jua = np.zeros((3, 3)), np.zeros(3), np.zeros(3)
    reduced_nb(model.packed, np.ascontiguousarray(ref), np.zeros(5), Meq, Lnom, Jua)
    exact = Lnom / Jua
    assert np.all(INFO == 0.0), f"e or Lhat not exactly 0: {INFO}"
    assert np.all(U == exact[None, :]), f"u - L_nom/Jua = {U - exact}"
    hold = np.asarray(holding_inputs(model, xt))
    np.testing.assert_allclose(U[0], hold, rtol=1e-10, err_msg="vs holding_inputs")
    cc = ctrl.compile(model, ref, x0, h.TS, 5)
    U2, _ = h.run_compiled(cc, X)
    assert np.array_equal(U2, U), "compiled vs NumPy: one kernel, bit-identical"
    # the crane kernels (reduced_nb) equal model.reduced to round-off
    red = model.reduced(ref, np.zeros(5))
    np.testing.assert_allclose(U, np.tile(red.L_nom / red.Jua, (5, 1)), rtol=1e-14, atol=0)


def test_caputo_outer_starts_at_holding_input_rl_does_not(model, ref, x0):
    """Spec item 17: with a Caputo outer D^{2(1-alpha)}, w_0 = 0 and the first input is the
    holding input (the crane, at rest in equilibrium, is never pushed); the RL reading gives
    the start-up peak, about 2x (alpha = 0.95) and 4x (alpha = 0.9) the alpha = 1 torque."""
    hold = np.asarray(holding_inputs(model, x0))

    def first_u(**kw):
        c = make_controller("nfoc", **kw)
        return c.step(c.init(model, ref, x0, 1e-3, 10), 0, 0.0, x0)[1]

    u_cap = first_u(alpha=0.9, outer="caputo")
    np.testing.assert_allclose(u_cap, hold, rtol=1e-12, err_msg="Caputo outer")
    d1 = first_u(alpha=1.0)[0] - hold[0]
    r95 = (first_u(alpha=0.95)[0] - hold[0]) / d1
    r90 = (first_u(alpha=0.9)[0] - hold[0]) / d1
    print(f"first drum-torque step ratios to alpha=1: 0.95 -> {r95:.5f}, 0.9 -> {r90:.5f}")
    # At k = 0 the Caputo D^alpha of the errors is 0 (and the rates are 0 at alpha = 1), so the
    # bracket v_0 is the same at every alpha; the RL first value is v_0 h^-nu / Gamma(2 - nu)
    # (telecrane.fractional), nu = 2 (1 - alpha): the ratio is that factor exactly.
    for alpha, r in ((0.95, r95), (0.9, r90)):
        nu = 2.0 * (1.0 - alpha)
        expected = 1e-3**-nu / math.gamma(2.0 - nu)
        assert r == pytest.approx(expected, rel=1e-9), (alpha, r, expected)


def test_use_model_false_removes_exactly_the_nominal_term(model, ref, x0, h):
    X = h.smooth_trajectory(ref, 50)
    _, U1, _ = h.run_numpy(make_controller("nfoc", alpha=0.95), model, ref, x0, X)
    _, U2, _ = h.run_numpy(make_controller("nfoc", alpha=0.95, use_model=False), model, ref, x0, X)
    Ln = np.array([model.reduced(x[:5], x[5:]).L_nom / model.reduced(x[:5], x[5:]).Jua for x in X])
    err = h.rel_err(U1 - U2, Ln)
    assert err < 1e-12, f"u(model) - u(literal) vs L_nom/Jua: {err:.3e}"


def test_use_estimator_false_is_beta_zero(model, ref, x0, h):
    """Without the estimator Lhat = 0 and W is not adapted: the same as beta = 0."""
    X = h.smooth_trajectory(ref, 200)
    _, U1, I1 = h.run_numpy(
        make_controller("nfoc", alpha=0.9, use_estimator=False), model, ref, x0, X
    )
    _, U2, _ = h.run_numpy(make_controller("nfoc", alpha=0.9, beta=(0.0,) * 5), model, ref, x0, X)
    assert np.all(I1[:, 3:] == 0.0)
    assert h.rel_err(U1, U2) < 1e-14


def test_continuous_form_matches_sampled_law(model, ref, x0, h):
    """alpha = 1: u_fn(t_k, x_k, W_k) is the sampled u_k, and W advances by the trapezoid of
    dz_fn (the continuous and sampled forms are one law)."""
    ctrl = make_controller("nfoc", alpha=1.0, beta=tuple(BETA * 1e7))
    form = ctrl.continuous_form(model, ref, x0)
    assert form.z0.shape == (15,) and np.all(form.z0 == 0)
    X = h.smooth_trajectory(ref, 100)
    st = ctrl.init(model, ref, x0, h.TS, 100)
    W_prev = None
    for k in range(100):
        st, u, _ = ctrl.step(st, k, k * h.TS, X[k])
        u_c = form.u_fn(k * h.TS, X[k], st.state.W.ravel())
        np.testing.assert_allclose(u_c, u, rtol=1e-12, atol=0)
        if k > 0:
            trap = W_prev + 0.5 * h.TS * (
                form.dz_fn(0, X[k - 1], W_prev) + form.dz_fn(0, X[k], W_prev)
            )
            np.testing.assert_allclose(st.state.W.ravel(), trap, rtol=1e-10, atol=1e-300)
        W_prev = st.state.W.ravel().copy()
    with pytest.raises(ValueError, match="alpha = 1 only"):
        make_controller("nfoc", alpha=0.9).continuous_form(model, ref, x0)


def test_numpy_step_is_pure_and_checks_k(model, ref, x0, h):
    from telecrane.errors import ConfigError

    ctrl = make_controller("nfoc", alpha=0.9)
    st = ctrl.init(model, ref, x0, h.TS, 10)
    st1, _, _ = ctrl.step(st, 0, 0.0, x0 + 0.01)
    snap = st1.copy()
    ctrl.step(st1, 1, h.TS, x0 + 0.02)

    def arrays(obj):
        """Every array of a (nested) state."""
        if isinstance(obj, np.ndarray):
            return [obj]
        if isinstance(obj, tuple):
            return [a for v in obj for a in arrays(v)]
        return []

    assert len(arrays(st1.state)) > 10
    for a, b in zip(arrays(st1.state), arrays(snap.state), strict=True):
        assert np.array_equal(a, b), "step modified its input state"
    with pytest.raises(ConfigError, match="expected sample index k = 1"):
        ctrl.step(st1, 5, 5 * h.TS, x0)


def test_outer_operator_above_order_one_converges():
    """alpha < 0.5: D_RL^nu (1 < nu < 2) of v = t^2 against 2 t^(2-nu) / Gamma(3-nu) at t = 1;
    the backward difference makes it first order (fitted over 4 step sizes)."""
    from math import gamma

    from telecrane.controllers.nfoc import OuterOperator

    cfg = NFOCConfig(alpha=0.35, history="exact")  # nu = 1.3
    nu = 2 * (1 - cfg.alpha)
    errs, hs = [], [1 / 50, 1 / 100, 1 / 200, 1 / 400]
    for step in hs:
        n = round(1 / step) + 1
        op = OuterOperator(cfg, step, n)
        assert op.split
        st = op.init()
        for k in range(n):
            tk = k * step
            st, w = op.step(st, np.full(3, tk**2))
        errs.append(abs(w[0] - 2 / gamma(3 - nu)))
    order = eoc(hs, errs)
    print(f"outer D^{nu:.1f}: errors {errs}, fitted order {order:.3f}")
    assert 0.8 < order < 1.3, f"fitted order {order:.3f}, errors {errs}"
    assert errs[-1] < 1e-2


def test_caputo_outer_needs_alpha_at_least_half():
    from telecrane.errors import ConfigError

    with pytest.raises(ConfigError, match=r"alpha >= 0\.5"):
        NFOCConfig(alpha=0.4, outer="caputo")


@pytest.mark.parametrize("alpha", [0.9, 0.95])
def test_fast_history_matches_exact_history(model, ref, x0, h, alpha):
    """Open loop over 5000 samples: the fast (sum-of-exponentials) histories give the same
    law as the exact ones to 1e-9 relative (compiled paths)."""
    n = 5000
    X = h.smooth_trajectory(ref, n)
    out = {}
    for hist in ("fast", "exact"):
        ctrl = make_controller("nfoc", alpha=alpha, history=hist, beta=tuple(BETA * 1e7))
        out[hist] = h.run_compiled(ctrl.compile(model, ref, x0, h.TS, n), X)
    eu = h.rel_err(out["fast"][0], out["exact"][0])
    ei = h.rel_err(out["fast"][1], out["exact"][1])
    print(f"alpha={alpha}: fast vs exact, u {eu:.2e}, [e, Lhat] {ei:.2e}")
    assert max(eu, ei) < 1e-9, (eu, ei)
