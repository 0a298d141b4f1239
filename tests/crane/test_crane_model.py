"""Invariants of the model: M symmetric positive definite, closed-form Meq, the reduced
dynamics (9)-(14) against the full solve, and energy conservation (RK4, 1 ms, 10 s)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from telecrane.crane import CraneModel, CraneParams, ModelOptions
from telecrane.crane import kernels as K
from telecrane.crane import operating_point as sc
from telecrane.disturbances import WindPulse


def test_mass_matrix_symmetric_positive_definite(states):
    model = CraneModel()
    lo = np.inf
    for x in states:
        M = model.mass_matrix(x[:5])
        assert np.array_equal(M, M.T)
        ev = np.linalg.eigvalsh(M)
        lo = min(lo, ev[0] / ev[-1])
        assert ev[0] > 0.0, f"M not positive definite at {x[:5]}: eigenvalues {ev}"
    assert lo > 1e-6, f"smallest eigenvalue ratio {lo:.3e}"


def test_meq_closed_form(states):
    """Spec 1.5: Meq = diag(Jh, Jt + Jb + mb lb^2/4 + mt Lt^2, mt), the payload drops out."""
    model = CraneModel()
    p = model.params
    err = 0.0
    for x in states:
        Lt = 0.5 * p.lb + x[2]
        closed = np.diag([p.Jh, p.Jt + p.Jb + 0.25 * p.mb * p.lb**2 + p.mt * Lt**2, p.mt])
        Meq = model.reduced(x[:5], x[5:]).Meq
        err = max(err, np.max(np.abs(Meq - closed)) / np.max(closed))
    assert err < 1e-12, f"Meq vs closed form: largest relative difference {err:.3e}"


def test_reduced_dynamics_reproduce_the_full_accelerations(states):
    """Meq qdd_a + L_nom = Jua Ua + Weq + fault (9) gives the qdd_a of the full model."""
    model = CraneModel(options=ModelOptions(wind_map="geometric"))
    rng = np.random.default_rng(11)
    wind = WindPulse().amplitudes
    err = 0.0
    for x in states[:80]:
        q, dq = x[:5], x[5:]
        u = rng.normal(size=3) * [300.0, 2e5, 1e4]
        fault = rng.normal(size=3) * 50.0
        Q = model.generalized_force(q, dq, u, wind=wind, fault=fault)
        qdd = model.accelerations(q, dq, Q)
        red = model.reduced(q, dq)
        rhs = red.Jua * u + model.weq(q, wind) + fault - red.L_nom
        qdd_a = np.linalg.solve(red.Meq, rhs)
        err = max(err, np.max(np.abs(qdd_a - qdd[:3]) / np.maximum(np.abs(qdd[:3]), 1e-3)))
        # the L_nom pieces add up as stated in the contract
        np.testing.assert_allclose(
            red.L_nom, red.Ba * dq[:3] + red.Beq @ dq[3:] + red.Geq + red.Feq, rtol=1e-13
        )
    assert err < 1e-9, f"reduced vs full actuated accelerations: largest rel. diff {err:.3e}"


def test_beq_closed_form(states):
    model = CraneModel()
    p = model.params
    for x in states[:40]:
        _, psi, qq, _, th = x[:5]
        ds = x[8]
        L = 0.5 * (p.lt + p.lb) + qq
        S, C = math.sin(th - psi), math.cos(th - psi)
        closed = -np.array(
            [
                [0, 0],
                [(p.k * S - L * C) * p.bp * p.a**2, 2 * p.mp * ds * (p.k * C + L * S)],
                [S * p.bp * p.a**2, 2 * p.mp * ds * C],
            ]
        )
        np.testing.assert_allclose(model.reduced(x[:5], x[5:]).Beq, closed, rtol=1e-12, atol=1e-9)


def _rk4_energy(model: CraneModel, x0: np.ndarray, h: float, n: int, every: int) -> np.ndarray:
    """Energies along a classical RK4 run (compiled rhs, u = 0, no disturbance)."""
    p = model.packed
    Q = np.zeros(5)
    x = x0.copy()
    k1, k2, k3, k4 = (np.empty(10) for _ in range(4))
    energies = [model.energy(x)]
    for i in range(1, n + 1):
        K.rhs_nb(p, x, Q, k1)
        K.rhs_nb(p, x + 0.5 * h * k1, Q, k2)
        K.rhs_nb(p, x + 0.5 * h * k2, Q, k3)
        K.rhs_nb(p, x + h * k3, Q, k4)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        if i % every == 0:
            energies.append(model.energy(x))
    return np.array(energies)


def _undamped(b2_corrected: bool, spring_ref: str = "initial") -> CraneModel:
    params = dataclasses.replace(CraneParams(), bp=0.0, bl=0.0, be=0.0)
    opts = ModelOptions(b2_corrected=b2_corrected, spring_ref=spring_ref)
    return CraneModel(params=params, options=opts)


X_MOVING = np.array([0.0, math.pi / 6, 0.7, 5.0, 0.15, 0.4, 0.15, 0.3, -0.3, 0.2])


@pytest.mark.parametrize("spring_ref", ["initial", "nominal"])
def test_energy_conserved_without_damping_and_inputs(spring_ref):
    """bp = bl = be = 0, u = 0: E(t) constant to 1e-6 relative over 10 s of RK4 at 1 ms.

    b2's first part and b5 are Coriolis-type terms (parts of M_dot qdot), not damping, so they
    stay on. The drift is measured against |E(0)| and against the largest kinetic energy.
    """
    model = _undamped(True, spring_ref)
    E = _rk4_energy(model, X_MOVING, 1e-3, 10_000, 50)
    drift = np.max(np.abs(E - E[0]))
    print(f"{spring_ref}: drift/|E0| = {drift / abs(E[0]):.3e}")
    assert drift / abs(E[0]) < 1e-6, f"relative energy drift {drift / abs(E[0]):.3e}"
    kin0 = 0.5 * X_MOVING[5:] @ model.mass_matrix(X_MOVING[:5]) @ X_MOVING[5:]
    assert drift / kin0 < 1e-6, f"drift / initial kinetic energy {drift / kin0:.3e}"


def test_printed_b2_leaks_energy():
    """Item 1 (documented, not hidden): with the printed b2 the same run drifts far more."""
    E_ok = _rk4_energy(_undamped(True), X_MOVING, 1e-3, 10_000, 50)
    E_bad = _rk4_energy(_undamped(False), X_MOVING, 1e-3, 10_000, 50)
    drift_ok = np.max(np.abs(E_ok - E_ok[0])) / abs(E_ok[0])
    drift_bad = np.max(np.abs(E_bad - E_bad[0])) / abs(E_bad[0])
    # measured: 2.2e-5 (printed) against 7e-10 (corrected) relative to |E(0)|
    assert drift_bad > 1e-5, f"printed b2 drift only {drift_bad:.3e}"
    assert drift_bad > 1e3 * drift_ok, (drift_bad, drift_ok)


def test_damping_dissipates_energy():
    model = CraneModel()
    E = _rk4_energy(model, X_MOVING, 1e-3, 3_000, 100)
    # with u = 0 there is no input power, so E must not increase (to RK4 round-off)
    assert np.all(np.diff(E) <= 1e-9 * abs(E[0])), f"largest increase {np.max(np.diff(E)):.3e} J"
    assert E[-1] < E[0]


def test_energy_gradient_is_the_conservative_force(states):
    """dE/dq at qdot = 0 equals G + the spring part of F (finite differences, h = 1e-6)."""
    model = CraneModel()
    for x in states[:20]:
        q = x[:5]
        _, G, F = model.terms(q, np.zeros(5))
        grad = np.empty(5)
        for i in range(5):
            e = np.zeros(10)
            e[i] = 1e-6
            xq = np.concatenate([q, np.zeros(5)])
            grad[i] = (model.energy(xq + e) - model.energy(xq - e)) / 2e-6
        np.testing.assert_allclose(grad, G + F, rtol=1e-6, atol=1e-4)


def test_power_balance_with_damping_inputs_and_wind():
    """dE/dt = Q . qdot - D with D = bp xidot^2 + bl (ll' psidot)^2 + be qdot^2 (= 2 R).

    Constant inputs (10 % off the holding values), a constant wind with the geometric map and all
    dampers on; the work W is integrated with the state by the same RK4 (1 ms, 3 s), so
    E(t) - E(0) - W(t) must vanish to the integrator's accuracy (< 1e-6 of max |W|).
    """
    model = CraneModel(options=ModelOptions(wind_map="geometric", luff_input="geometric"))
    p = model.params
    pk = model.packed
    x0 = sc.initial_state(p)
    u = np.array([1.1, 0.9, 1.1]) * np.array([294.3, 250000.0, 8093.25])
    wind = np.array([312.075, 99.0, 4.921875])
    zero3 = np.zeros(3)
    Q = np.empty(5)
    dx = np.empty(10)

    def f(z):
        x = z[:10]
        K.generalized_force_nb(pk, x[:5], x[5:], u, wind, zero3, Q)
        K.rhs_nb(pk, x, Q, dx)
        dq = x[5:]
        xidot = p.Rh * dq[0] + p.a * dq[3] + dq[2]
        D = p.bp * xidot**2 + p.bl * (model.cylinder_arm(x[1]) * dq[1]) ** 2 + p.be * dq[2] ** 2
        return np.concatenate([dx, [Q @ dq - D]])

    h = 1e-3
    z = np.concatenate([x0, [0.0]])
    E0 = model.energy(x0)
    worst, w_max = 0.0, 0.0
    for i in range(3000):
        k1 = f(z)
        k2 = f(z + 0.5 * h * k1)
        k3 = f(z + 0.5 * h * k2)
        k4 = f(z + h * k3)
        z = z + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        if i % 50 == 49:
            worst = max(worst, abs(model.energy(z[:10]) - E0 - z[10]))
            w_max = max(w_max, abs(z[10]))
    assert w_max > 1e2, f"the inputs did too little work ({w_max:.3g} J)"
    print(f"power balance: max|E - E0 - W| / max|W| = {worst / w_max:.3e}, max|W| = {w_max:.4g} J")
    assert worst / w_max < 1e-6, f"|E - E0 - W| / max|W| = {worst / w_max:.3e}"
