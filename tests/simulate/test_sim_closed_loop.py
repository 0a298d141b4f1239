"""Closed-loop claims of the issue, measured on the Section 4.1 scenario (sampled mode, RK4).

Every number here is produced by a run in the test; tolerances are stated beside each assert.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane.controllers import make_config, rbf
from telecrane.crane.model import CraneModel
from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate

from ..support.convergence import eoc
from .sim_helpers import run_paper

LAM = np.array([0.9, 0.35, 0.6])  # Table 2, NFOC
ETA = np.array([12e-3, 15e-3, 14e-3])
RHO = np.array([[1.0, 0.0], [0.0, 1.1], [0.0, 0.0]])


def _ml(z, a, b=1.0):
    """Mittag-Leffler E_{a,b}(z) on a real array (the package's if present, else Garrappa's)."""
    try:
        from telecrane.fractional.mittag_leffler import mittag_leffler
    except ImportError:
        mittag_leffler = None
    if callable(mittag_leffler):
        return np.real(np.asarray(mittag_leffler(np.asarray(z, float), a, b)))
    import pymittagleffler

    return np.real(pymittagleffler.mittag_leffler(np.asarray(z, float), a, b))


# --------------------------------------------------------------------------- alpha = 1 cross-path
def _integer_law_run(t_end: float, Ts: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """The integer-order neural law of spec section 3, written here independently, in a plain
    sampled-data loop (ZOH, one RK4 step per sample) on the nominal plant."""
    scn = paper_scenario("nfoc", alpha=1.0)
    cfg = make_config("nfoc", alpha=1.0)
    model = CraneModel()
    x = scn.resolved_x0()
    qd = scn.resolved_ref()
    beta = np.array(cfg.beta)
    c, b = np.array(cfg.centres), np.array(cfg.widths)
    n = round(t_end / Ts) + 1
    xs, us = np.zeros((n, 10)), np.zeros((n, 3))
    S = np.zeros((5, 3))  # running trapezoid of Y = g (Meq^-1 e)^T
    Y_prev = None
    for k in range(n):
        q, dq = x[:5], x[5:]
        ea, eu = q[:3] - qd[:3], q[3:] - qd[3:]
        red = model.reduced(q, dq)
        e = dq[:3] + LAM * ea + RHO @ eu
        v = 2 * LAM * dq[:3] + LAM**2 * ea + RHO @ dq[3:] + LAM * (RHO @ eu) + ETA * np.sign(e)
        g = rbf(q - qd, c, b)
        Y = np.outer(g, np.linalg.solve(red.Meq, e))
        if Y_prev is not None:
            S = S + 0.5 * Ts * (Y + Y_prev)
        Y_prev = Y
        W = -beta[:, None] * S
        u = (red.L_nom + W.T @ g - red.Meq @ v) / red.Jua
        xs[k], us[k] = x, u

        def f(xx, u=u):
            qq, dqq = xx[:5], xx[5:]
            Q = model.generalized_force(qq, dqq, u)
            return np.concatenate([dqq, model.accelerations(qq, dqq, Q)])

        k1 = f(x)
        k2 = f(x + 0.5 * Ts * k1)
        k3 = f(x + 0.5 * Ts * k2)
        k4 = f(x + Ts * k3)
        x = x + Ts / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return xs, us


def test_nfoc_at_alpha_1_equals_the_integer_order_law_in_closed_loop():
    """The fractional NFOC at alpha = 1 (compiled engine) against an independent integer-order
    implementation: the same closed-loop trajectory to round-off (1e-9 in SI units)."""
    t_end = 2.0
    res = simulate(paper_scenario("nfoc", alpha=1.0, t_end=t_end))
    xs, us = _integer_law_run(t_end)
    dx = np.max(np.abs(res.x - xs))
    du = np.max(np.abs(res.u - us) / np.max(np.abs(us), axis=0))
    print(f"alpha = 1 cross-path: max|dx| = {dx:.3e}, max|du| / max|u| = {du:.3e}")
    assert dx <= 1e-9, dx
    assert du <= 1e-9, du


# --------------------------------------------------------------------------- fast vs exact history
def test_fast_and_exact_histories_agree_in_closed_loop():
    """alpha = 0.9, 10 s with the wind pulse moved to 2-6 s: trajectories within 1e-8."""
    from telecrane.disturbances import WindPulse

    wind = WindPulse(t_on=2.0, t_off=6.0, scale=10.0)
    fast = simulate(paper_scenario("nfoc", alpha=0.9, t_end=10.0, wind=wind))
    exact = simulate(paper_scenario("nfoc", alpha=0.9, t_end=10.0, wind=wind, history="exact"))
    d = np.max(np.abs(fast.x - exact.x), axis=0)
    print("fast vs exact history, max |dx| per state:", np.array2string(d, precision=2))
    assert np.all(d <= 1e-8), d.max()


# --------------------------------------------------------------------------- convergence
@pytest.mark.parametrize("controller", ["nfoc-1", "smc"])
def test_nominal_runs_reach_the_target(controller):
    """Nominal model, no disturbance, 45 s: every coordinate within 1e-4 (rad or m)."""
    res = (
        run_paper(controller="nfoc", alpha=1.0)
        if controller == "nfoc-1"
        else run_paper("compiled", controller="smc")
    )
    assert res.ok, res.message
    err = np.abs(res.x[-1, :5] - res.ref)
    print(controller, "final |q - qd| =", np.array2string(err, precision=2))
    assert np.all(err < 1e-4), err


@pytest.mark.parametrize("alpha", [0.95, 0.9])
def test_fractional_sliding_variables_follow_mittag_leffler(alpha):
    """Under exact cancellation D^a e + lam e = -eta sgn(e); while e keeps its sign
    e(t) = e0 E_a(-lam t^a) + (eta/lam)(E_a(-lam t^a) - 1) sgn(e0) (spec section 4).

    Measured at Ts = 1 ms: the drum channel follows it within 2e-3 |e0| over the whole run;
    the luff and extension channels (small e0) within 3e-2 |e0|, a difference that halves with
    Ts (see the slow test below). The same closed form, fed through
    D^a ea + lam ea = e - rho eu, predicts the errors that remain at 45 s within 1 %.
    """
    res = run_paper(controller="nfoc", alpha=alpha)
    assert res.ok, res.message
    t = res.t
    ea = res.x[:, :3] - res.ref[:3]
    eu = res.x[:, 3:5] - res.ref[3:5]
    T = t[-1]
    for i, name in enumerate(("phi", "psi", "q")):
        e0 = res.e[0, i]
        E = _ml(-LAM[i] * t**alpha, alpha)
        pred = e0 * E + (ETA[i] / LAM[i]) * (E - 1.0) * np.sign(e0)
        flips = np.flatnonzero(np.sign(pred) != np.sign(e0))
        end = int(flips[0]) if flips.size else t.size
        rel = np.max(np.abs(res.e[:end, i] - pred[:end])) / abs(e0)
        # predicted error at T: ea(T) = ea0 E_a(-lam T^a) + int (T-s)^(a-1) E_aa(..) g(s) ds,
        # g = e_pred (0 once it has reached zero: sliding) - rho eu (measured swing/rope)
        g = np.where(np.arange(t.size) < end, pred, 0.0) - (RHO @ eu.T)[i]
        s = t[:-1]
        ker = (T - s) ** (alpha - 1) * _ml(-LAM[i] * (T - s) ** alpha, alpha, alpha)
        y = ker * g[:-1]
        ea_T = ea[0, i] * float(_ml(np.array([-LAM[i] * T**alpha]), alpha)[0]) + float(
            np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(s))
        )
        unit = 180 / math.pi if name in ("phi", "psi") else 1.0
        print(
            f"alpha {alpha} {name}: e0 = {e0:.4g}, sign kept until {t[end - 1]:.2f} s, "
            f"max|e - e_ML|/|e0| = {rel:.2e}; error at 45 s: measured {ea[-1, i] * unit:.5g}, "
            f"predicted {ea_T * unit:.5g} {'deg' if unit != 1 else 'm'}"
        )
        assert rel <= (2e-3 if i == 0 else 3e-2), (name, rel)
        assert ea_T == pytest.approx(ea[-1, i], rel=1e-2), (name, ea_T, ea[-1, i])
    # what remains is not small: Table 3's ess = 0 is not reproduced at alpha < 1
    assert math.degrees(abs(ea[-1, 1])) > 0.1


@pytest.mark.slow
def test_mittag_leffler_discrepancy_is_first_order_in_Ts():
    """The luff channel's distance from the closed form halves with Ts (discretisation)."""
    alpha = 0.9
    errs = []
    for Ts in (1e-3, 5e-4):
        res = simulate(paper_scenario("nfoc", alpha=alpha, Ts=Ts))
        t, e0 = res.t, res.e[0, 1]
        E = _ml(-LAM[1] * t**alpha, alpha)
        pred = e0 * E + (ETA[1] / LAM[1]) * (E - 1.0) * np.sign(e0)
        end = int(np.flatnonzero(np.sign(pred) != np.sign(e0))[0])
        errs.append(np.max(np.abs(res.e[:end, 1] - pred[:end])) / abs(e0))
    print("luff max|e - e_ML|/|e0| at Ts = 1e-3, 5e-4:", errs)
    assert 1.6 <= errs[0] / errs[1] <= 2.5, errs


# --------------------------------------------------------------------------- RL vs Caputo
def test_caputo_outer_operator_leaves_the_crane_at_its_start():
    """Spec item 17: with a Caputo D^{2(1-alpha)} the bracket's initial value is removed and the
    crane, which starts in equilibrium, never moves; the Riemann-Liouville reading moves it."""
    cap = run_paper(controller="nfoc", alpha=0.9, outer="caputo")
    rl = run_paper(controller="nfoc", alpha=0.9)
    assert cap.ok and rl.ok
    still = np.max(np.abs(cap.x - cap.x[0]))
    moved = np.max(np.abs(rl.x[:, 1] - rl.x[0, 1]))
    print(f"Caputo outer: max|x - x0| = {still:.3e}; RL: luff moved {math.degrees(moved):.2f} deg")
    assert still <= 1e-12, still
    assert moved > math.radians(25.0)


# --------------------------------------------------------------------------- estimator effect
def test_estimator_effect_is_measured_not_assumed():
    """Spec section 5: with the Table-2 beta the RBF estimate stays below 1e-3 N and changes
    the trajectory by very little. Both numbers are printed; the asserts bound what we measure."""
    from telecrane import metrics

    with_l = run_paper(controller="nfoc", alpha=0.9, disturbance="wind+faults")
    without = run_paper(
        controller="nfoc", alpha=0.9, disturbance="wind+faults", use_estimator=False
    )
    assert with_l.ok and without.ok
    lhat = float(np.max(np.abs(with_l.Lhat)))
    assert np.all(without.Lhat == 0.0)
    dq = np.max(np.abs(with_l.x[:, :5] - without.x[:, :5]), axis=0)
    m1 = metrics.output_metrics(with_l)
    m0 = metrics.output_metrics(without)
    print(f"max|Lhat| = {lhat:.3e} N (N m); max|q_with - q_without| = {dq}")
    print("ess with / without the estimator:", m1.loc["ess"].to_dict(), m0.loc["ess"].to_dict())
    assert 0.0 < lhat < 1e-3
    assert 0.0 < dq.max() < 1e-4
    assert np.allclose(m1.loc["ess"].to_numpy(), m0.loc["ess"].to_numpy(), rtol=1e-2, atol=1e-4)


# --------------------------------------------------------------------------- sampled vs continuous
def test_sampled_mode_converges_to_the_continuous_mode_with_order_one():
    """alpha = 1 NFOC over 1 s: the ZOH loop differs from the continuous loop by O(Ts)."""
    t_end = 1.0
    cont = simulate(paper_scenario("nfoc", alpha=1.0, t_end=t_end, Ts=2.5e-4, mode="continuous"))
    assert cont.mode == "continuous" and cont.engine == "numpy" and cont.ok
    grid = 4e-3
    Tss = [4e-3, 2e-3, 1e-3, 5e-4]
    errs = []
    for Ts in Tss:
        samp = simulate(paper_scenario("nfoc", alpha=1.0, t_end=t_end, Ts=Ts))
        a = samp.x[:: round(grid / Ts), :5]
        b = cont.x[:: round(grid / 2.5e-4), :5]
        errs.append(float(np.max(np.abs(a - b))))
    slope = eoc(Tss, errs)
    print("sampled vs continuous, max|dq| at Ts =", Tss, ":", errs, "fitted order", slope)
    assert abs(slope - 1.0) <= 0.2, slope


def test_wind_and_fault_deviations_aw_af():
    """Aw and Af (spec section 6) from three real runs of NFOC alpha = 0.9. Measured: the
    wind pulse moves the boom by a few tenths of a degree, while the printed faults
    (Delta = 1e-5) are rejected almost entirely (spec section 5)."""
    from telecrane import metrics

    nominal = run_paper(controller="nfoc", alpha=0.9)
    wind = run_paper(controller="nfoc", alpha=0.9, disturbance="wind")
    both = run_paper(controller="nfoc", alpha=0.9, disturbance="wind+faults")
    aw = metrics.disturbance_deviation(wind, nominal, 20.0, "Aw")
    af = metrics.disturbance_deviation(both, wind, 25.0, "Af")
    print("Aw:", aw.to_dict(), "\nAf:", af.to_dict())
    # before the pulse the runs are identical: the deviation really comes from the wind
    assert np.array_equal(wind.x[: round(20.0 / 1e-3)], nominal.x[: round(20.0 / 1e-3)])
    assert 0.1 < aw["psi"] < 1.0  # deg
    assert np.all(af.to_numpy() < 0.1 * aw.to_numpy())
    assert af["psi"] < 1e-2  # deg
