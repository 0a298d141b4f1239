"""nfoc-robust: the kernel against an independent NumPy oracle, the estimator's behaviour,
and what each of its ingredients buys (measured on the paper scenario)."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.controllers import NFOCRobustConfig, make_controller
from telecrane.errors import ConfigError
from telecrane.fractional import (
    L1,
    FractionalIntegral,
    ProductTrapezoidal,
    RiemannLiouvilleDerivative,
    evaluate,
)

TS = 1e-3  # the sample period of the conftest trajectories

# ---------------------------------------------------------------------------------------------
# an independent NumPy oracle of the law (module docstring of nfoc_robust), test-only
# ---------------------------------------------------------------------------------------------


def _oracle(cfg: NFOCRobustConfig, model, ref, x0, X: np.ndarray) -> tuple[np.ndarray, ...]:
    n = X.shape[0]
    F = X[:, :5] - ref
    if cfg.alpha == 1.0:
        DA = X[:, 5:].copy()
    else:
        DA = evaluate(FractionalIntegral(1.0 - cfg.alpha), X[:, 5:], TS, ProductTrapezoidal())
    lam, rho, eta = np.array(cfg.lam), np.array(cfg.rho), np.array(cfg.eta)
    phi = np.array(cfg.boundary)
    E = DA[:, :3] + lam * F[:, :3] + F[:, 3:] @ rho.T
    V = (
        2 * lam * DA[:, :3]
        + lam**2 * F[:, :3]
        + DA[:, 3:] @ rho.T
        + lam * (F[:, 3:] @ rho.T)
        + eta * np.clip(E / phi, -1.0, 1.0)
    )
    if cfg.alpha == 1.0:
        Wc = V
    else:
        Wc = evaluate(RiemannLiouvilleDerivative(2 * (1 - cfg.alpha)), V, TS, L1())
    # envelope and nodes, written out for the default layout (bias + 3x3 grid)
    lo_p, hi_p = sorted((x0[1], ref[1]))
    lo_q, hi_q = sorted((x0[2], ref[2]))
    pp, pq = max(0.25 * (hi_p - lo_p), 0.05), max(0.25 * (hi_q - lo_q), 0.5)
    cpsi, hpsi = 0.5 * (lo_p + hi_p), 0.5 * (hi_p - lo_p) + pp
    cq, hq = 0.5 * (lo_q + hi_q), 0.5 * (hi_q - lo_q) + pq
    grid = [(a, b) for a in (-1.0, 0.0, 1.0) for b in (-1.0, 0.0, 1.0)]
    omega = np.array(cfg.observer_bandwidth)
    theta = np.zeros((10, 3))
    vhat, eps = np.zeros(3), np.zeros(3)
    U, LH = np.zeros((n, 3)), np.zeros((n, 3))
    for k in range(n):
        q, dq = X[k, :5], X[k, 5:]
        red = model.reduced(q, dq)
        Meq = np.asarray(red.Meq)
        z = np.array([(q[1] - cpsi) / hpsi, (q[2] - cq) / hq])
        g = np.array([1.0] + [np.exp(-np.sum((z - np.array(c)) ** 2) / 2.0) for c in grid])
        if k == 0:
            vhat, eps = dq[:3].copy(), np.zeros(3)
        else:
            vhat = vhat + TS * (-Wc[k - 1] + 2 * omega * eps)
            eps = dq[:3] - vhat
        gains = np.array([1.0] + [cfg.rbf_gain] * 9)
        theta = theta - TS * (gains * g)[:, None] * (omega**2 * eps)[None, :]
        theta = np.clip(theta, -np.array(cfg.theta_max), np.array(cfg.theta_max))
        LH[k] = Meq @ (theta.T @ g)
        U[k] = (np.asarray(red.L_nom) + LH[k] - Meq @ Wc[k]) / np.asarray(red.Jua)
    return U, LH


def _run_kernel(ctrl, model, ref, x0, X):
    cc = ctrl.compile(model, ref, x0, TS, X.shape[0])
    U, INFO = np.zeros((X.shape[0], 3)), np.zeros((X.shape[0], 6))
    u, info = np.zeros(3), np.zeros(6)
    for k in range(X.shape[0]):
        cc.step_fn(cc.params, cc.state, k, k * TS, X[k], u, info)
        U[k], INFO[k] = u, info
    return U, INFO


@pytest.mark.parametrize("alpha", [1.0, 0.9])
def test_kernel_equals_numpy_oracle(model, ref, x0, h, alpha):
    """The compiled law equals the written-out NumPy oracle (exact history at alpha < 1)."""
    X = h.smooth_trajectory(ref, 1500)
    ctrl = make_controller("nfoc-robust", alpha=alpha, history="exact")
    U, INFO = _run_kernel(ctrl, model, ref, x0, X)
    U_ref, LH_ref = _oracle(ctrl.config, model, ref, x0, X)
    scale = np.abs(U_ref).max(axis=0)
    err = np.abs(U - U_ref).max(axis=0) / scale
    assert np.all(err < 1e-11), f"largest relative difference {err}"
    assert np.abs(INFO[:, 3:] - LH_ref).max() <= 1e-9 * np.abs(LH_ref).max()
    assert np.abs(LH_ref).max() > 1.0  # the estimator acted on this trajectory


def test_fast_history_matches_exact(model, ref, x0, h):
    X = h.smooth_trajectory(ref, 1500)
    fast = _run_kernel(make_controller("nfoc-robust", alpha=0.9), model, ref, x0, X)[0]
    exact = _run_kernel(make_controller("nfoc-robust", alpha=0.9, history="exact"), model, ref,
                        x0, X)[0]  # fmt: skip
    assert np.abs(fast - exact).max() <= 1e-9 * np.abs(exact).max()


def test_step_is_pure_and_equals_kernel(model, ref, x0, h):
    ctrl = make_controller("nfoc-robust", alpha=0.95)
    X = h.smooth_trajectory(ref, 50)
    st = ctrl.init(model, ref, x0, TS, 50)
    U_kernel = _run_kernel(ctrl, model, ref, x0, X)[0]
    for k in range(50):
        before = st.state.theta.copy()
        st2, u, _ = ctrl.step(st, k, k * TS, X[k])
        assert np.array_equal(st.state.theta, before)  # input state untouched
        assert np.array_equal(u, U_kernel[k])
        st = st2
    with pytest.raises(ConfigError):
        ctrl.step(st, 3, 0.0, X[0])  # k must follow the state


def test_without_estimator_lhat_is_zero_and_law_is_nominal(model, ref, x0, h):
    X = h.smooth_trajectory(ref, 300)
    on = make_controller("nfoc-robust", alpha=1.0)
    off = make_controller("nfoc-robust", alpha=1.0, use_estimator=False)
    U_off, I_off = _run_kernel(off, model, ref, x0, X)
    assert np.all(I_off[:, 3:] == 0.0)
    U_on, I_on = _run_kernel(on, model, ref, x0, X)
    # the difference of the two laws is exactly Lhat / Jua
    Jua = np.array([np.asarray(model.reduced(x[:5], x[5:]).Jua) for x in X])
    assert np.allclose(U_on - U_off, I_on[:, 3:] / Jua, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"rbf_grid": (3,)}, "rbf_grid"),
        ({"rbf_grid": (0, 2)}, "both counts"),
        ({"rbf_grid": (9, 9)}, "at most"),
        ({"bias": False, "rbf_grid": (0, 0)}, "no node"),
        ({"observer_bandwidth": (1.0, -1.0, 1.0)}, "positive"),
        ({"observer_bandwidth": (500.0,) * 3}, "200"),
        ({"envelope": [[1.0, 0.5], [0.0, 1.0]]}, "lo < hi"),
        ({"leakage": -1.0}, ">= 0"),
        ({"derivative_from": "accelerations"}, "expected one of"),
        ({"theta_max": (0.0, 1.0, 1.0)}, "positive"),
    ],
)
def test_bad_configs_are_refused(kw, match):
    with pytest.raises(ConfigError, match=match):
        make_controller("nfoc-robust", **kw)


# ---------------------------------------------------------------------------------------------
# closed loop on the paper scenario (45 s, wind + faults)
# ---------------------------------------------------------------------------------------------


def _sim(controller="nfoc-robust", alpha=1.0, unc=None, **kw):
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    return simulate(
        paper_scenario(controller, alpha=alpha, disturbance="wind+faults", uncertainty=unc, **kw)
    )


CASE1 = {"mp": 1.0, "bp": -0.2, "bl": 0.1, "be": -0.1}
CASE2 = {"mp": -0.5, "bp": 0.2, "bl": -0.2, "be": 0.05}


def test_section_43_cases_end_at_the_target():
    """Section 4.3's cases at alpha = 1 (printed nfoc: metres of extension error).

    Final errors below 1 cm / 0.05 deg. Against the nominal plant started from the same state
    (the true plant starts in its own equilibrium), every output moves at most 1 cm / 0.1 deg,
    or no more than the FOC oracle (which knows the mismatch exactly) moves it: during the gust
    a lighter payload swings more and the luff follows it through rho, and a heavier one
    stretches the rope, whatever the estimator does (docs/controllers.md).
    """
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    limit = np.array([np.radians(0.1), 0.01, 0.01, np.radians(0.1)])  # psi, q, s, theta
    for unc in (CASE1, CASE2):
        dev = {}
        for ctrl in ("nfoc-robust", "foc"):
            scn = paper_scenario(ctrl, alpha=1.0, disturbance="wind+faults", uncertainty=unc)
            r = simulate(scn)
            r0 = simulate(
                paper_scenario(ctrl, alpha=1.0, disturbance="wind+faults",
                               x0=tuple(scn.resolved_x0()))
            )  # fmt: skip
            assert r.ok and r0.ok
            if ctrl == "nfoc-robust":
                err = np.abs(r.x[-1, :5] - r.ref)
                assert err[1] < np.radians(0.05) and err[2] < 0.01 and err[3] < 0.01
            dev[ctrl] = np.abs(r.x[:, 1:5] - r0.x[:, 1:5]).max(axis=0)
        allowed = np.maximum(limit, 1.05 * dev["foc"])
        assert np.all(dev["nfoc-robust"] <= allowed), (dev, allowed)


def test_estimator_tracks_the_lumped_mismatch():
    """Lhat follows H = L_true - L_nom - Weq - f (telecrane.mismatch) within 10 % after the
    transient on Section 4.3 case 1, away from the switching instants of wind and faults."""
    from telecrane.mismatch import lumped_mismatch

    r = _sim(unc=CASE1)
    H = lumped_mismatch(r)
    quiet = ((r.t >= 2.0) & (r.t < 20.0)) | (r.t >= 35.0)
    err = np.abs(r.Lhat[quiet] - H[quiet]).max(axis=0)
    size = np.abs(H[quiet]).max(axis=0)
    assert np.all(size[1:] > 1e3)  # there is a mismatch to learn (luff, extension)
    assert np.all(err[1:] <= 0.1 * size[1:]), (err, size)


def test_estimator_earns_its_place():
    """With the same switching gains, removing the estimator loses the boom for kl -5 %."""
    on = _sim(unc={"kl": -0.05})
    off = _sim(unc={"kl": -0.05}, use_estimator=False)
    assert on.ok and abs(on.x[-1, 1] - on.ref[1]) < np.radians(0.05)
    assert not off.ok and "luff" in off.message


def test_gaussian_nodes_reduce_the_fractional_tail_sensitivity():
    """At alpha = 0.9 the memory of the estimator's transient moves ess_psi; the Gaussian grid
    over the envelope learns the state dependence of the stiffness error and halves it."""
    errs = {}
    for grid in ((3, 3), (0, 0)):
        kw = dict(observer_bandwidth=(20.0,) * 3, rbf_grid=grid)
        base = _sim(alpha=0.9, **kw)
        kl = _sim(alpha=0.9, unc={"kl": 0.05}, **kw)
        errs[grid] = abs(kl.x[-1, 1] - kl.ref[1]) / abs(base.x[-1, 1] - base.ref[1]) - 1.0
    assert 0 < errs[(3, 3)] < 0.6 * errs[(0, 0)], errs


@pytest.mark.parametrize("alpha", [0.95, 0.9])
def test_fractional_tail_is_the_laws_not_the_uncertaintys(alpha):
    """At alpha < 1 the final errors are the Mittag-Leffler tail of the law; with the plant's
    stiffness or payload wrong they stay within 10 % of the nominal plant's from the same
    start (the true plant starts in its own equilibrium, docs/controllers.md)."""
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    for unc in ({"kl": 0.05}, {"kl": -0.05}, CASE1):
        scn = paper_scenario("nfoc-robust", alpha=alpha, disturbance="wind+faults", uncertainty=unc)
        r = simulate(scn)
        r0 = simulate(
            paper_scenario("nfoc-robust", alpha=alpha, disturbance="wind+faults",
                           x0=tuple(scn.resolved_x0()))
        )  # fmt: skip
        ess = np.abs(r.x[-1, 1:4] - r.ref[1:4])
        ess0 = np.abs(r0.x[-1, 1:4] - r0.ref[1:4])
        assert np.all(np.abs(ess / ess0 - 1.0) <= 0.10), (unc, ess / ess0 - 1.0)
