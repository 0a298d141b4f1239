"""An independent SymPy Lagrange derivation from the kinematics (spec 1.2) against the model.

The derivation builds T, V and the Rayleigh function R from the positions of the masses only,
then forms ``d/dt dT/dqdot - dT/dq + dV/dq + dR/dqdot = M qdd + h``; M and h are lambdified and
compared with the hand-coded ``mass_matrix`` and ``b .* qdot + G + F`` at many random states
(tolerance 1e-9 relative to each component's scale over the samples). It also derives the
generalised forces of the geometric luffing-input and wind maps by virtual work.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from telecrane.crane import CraneModel, ModelOptions
from telecrane.crane.params import CraneParams

PARAM_NAMES = "mp lt lb mt mb Jt Jb kp bp kl bl ke be Rh Jh a d n k gamma lam g".split()
REF_NAMES = "phi0 psi0 q0 s0 lls les T0".split()


def derive_lagrange() -> dict:
    """Derive M and h = M_dot qdot - dT/dq + dV/dq + dR/dqdot symbolically; lambdify them."""
    P = {nm: sp.Symbol(nm, real=True) for nm in PARAM_NAMES + REF_NAMES}
    q = sp.symbols("phi psi q s theta", real=True)
    dq = sp.symbols("dphi dpsi dq ds dtheta", real=True)
    phi, psi, qq, s, th = q
    mp, lt, lb, mt, mb = (P[k] for k in ("mp", "lt", "lb", "mt", "mb"))
    k, g, a, Rh = P["k"], P["g"], P["a"], P["Rh"]

    e_r = sp.Matrix([sp.cos(psi), sp.sin(psi)])
    e_t = sp.Matrix([-sp.sin(psi), sp.cos(psi)])
    L = (lt + lb) / 2 + qq
    Lt = lb / 2 + qq
    r_B = lb / 2 * e_r
    r_C = Lt * e_r
    r_p = L * e_r - k * e_t + s * sp.Matrix([sp.sin(th), -sp.cos(th)])

    def vel(r):
        return r.jacobian(q) * sp.Matrix(dq)

    def sq(v):
        return (v.T * v)[0, 0]

    T = (
        P["Jh"] * dq[0] ** 2 / 2
        + (P["Jb"] + P["Jt"]) * dq[1] ** 2 / 2
        + mb * sq(vel(r_B)) / 2
        + mt * sq(vel(r_C)) / 2
        + mp * sq(vel(r_p)) / 2
    )
    xi = Rh * (phi - P["phi0"]) + a * (s - P["s0"]) + (qq - P["q0"])
    beta = P["gamma"] - P["lam"] + psi
    ll = sp.sqrt(P["n"] ** 2 + P["d"] ** 2 - 2 * P["n"] * P["d"] * sp.cos(beta))
    ll0 = ll.subs(psi, P["psi0"])
    V = (
        g * (mb * r_B[1] + mt * r_C[1] + mp * r_p[1])
        + P["T0"] * xi
        + P["kp"] * xi**2 / 2
        + P["ke"] * (P["les"] + qq - P["q0"]) ** 2 / 2
        + P["kl"] * (P["lls"] + ll - ll0) ** 2 / 2
    )
    dxi = sum(sp.diff(xi, q[i]) * dq[i] for i in range(5))
    dll = sp.diff(ll, psi) * dq[1]
    R = P["bp"] * dxi**2 / 2 + P["be"] * dq[2] ** 2 / 2 + P["bl"] * dll**2 / 2

    p_mom = [sp.diff(T, dq[i]) for i in range(5)]
    M = sp.Matrix(5, 5, lambda i, j: sp.diff(p_mom[i], dq[j]))
    h = [
        sum(sp.diff(p_mom[i], q[j]) * dq[j] for j in range(5))
        - sp.diff(T, q[i])
        + sp.diff(V, q[i])
        + sp.diff(R, dq[i])
        for i in range(5)
    ]
    # virtual work of the geometric maps: a force Fl along the cylinder, horizontal winds
    Fl, wB, wC, wp = sp.symbols("Fl wB wC wp", real=True)
    work = Fl * ll + wB * r_B[0] + wC * r_C[0] + wp * r_p[0]
    Qgeo = [sp.diff(work, q[i]) for i in range(5)]

    args = [*(P[nm] for nm in PARAM_NAMES + REF_NAMES), *q, *dq]
    out = {
        "M": sp.lambdify(args, M, "numpy"),
        "h": sp.lambdify(args, h, "numpy"),
        "Q": sp.lambdify([*args, Fl, wB, wC, wp], Qgeo, "numpy"),
    }
    return out


@pytest.fixture(scope="module")
def lagrange():
    return derive_lagrange()


def _args(model: CraneModel, x: np.ndarray) -> list[float]:
    p = model.params
    return [getattr(p, nm) for nm in PARAM_NAMES] + list(model.references) + list(x)


OPTION_SETS = [ModelOptions(), ModelOptions(spring_ref="nominal")]


@pytest.mark.parametrize("opts", OPTION_SETS, ids=["initial", "nominal"])
def test_mass_matrix_and_terms_match_lagrange(lagrange, states, opts):
    model = CraneModel(options=opts)
    M_err = 0.0
    h_ref, h_got = [], []
    for x in states:
        M_ref = np.array(lagrange["M"](*_args(model, x)), dtype=float)
        M = model.mass_matrix(x[:5])
        M_err = max(M_err, np.max(np.abs(M - M_ref)) / np.max(np.abs(M_ref)))
        b, G, F = model.terms(x[:5], x[5:])
        h_ref.append(np.array(lagrange["h"](*_args(model, x)), dtype=float))
        h_got.append(b * x[5:] + G + F)
    assert M_err < 1e-9, f"M vs Lagrange: largest relative difference {M_err:.3e}"
    h_ref, h_got = np.array(h_ref), np.array(h_got)
    scale = np.max(np.abs(h_ref), axis=0)
    err = np.max(np.abs(h_got - h_ref) / scale, axis=0)
    assert np.all(err < 1e-9), f"b*qdot+G+F vs Lagrange, relative difference per row: {err}"


def test_printed_b2_differs_from_lagrange_by_mp_q_qdot_psidot(lagrange, states):
    """Item 1: the printed (2 mt + mp) q misses exactly mp q qdot psidot in row 2."""
    model = CraneModel(options=ModelOptions(b2_corrected=False))
    for x in states[:50]:
        b, G, F = model.terms(x[:5], x[5:])
        h_ref = np.array(lagrange["h"](*_args(model, x)), dtype=float)
        diff = (b * x[5:] + G + F) - h_ref
        expect = -model.params.mp * x[2] * x[7] * x[6]
        assert abs(diff[1] - expect) < 1e-9 * max(1.0, abs(h_ref[1]))
        assert np.max(np.abs(np.delete(diff, 1))) < 1e-9 * np.max(np.abs(h_ref))


def test_geometric_maps_are_virtual_work(lagrange, states):
    model = CraneModel(options=ModelOptions(luff_input="geometric", wind_map="geometric"))
    rng = np.random.default_rng(7)
    for x in states[:50]:
        Fl = rng.normal() * 2e5
        w = rng.normal(size=3) * [300.0, 100.0, 5.0]
        Q_ref = np.array(lagrange["Q"](*_args(model, x), Fl, *w), dtype=float)
        Q = model.generalized_force(x[:5], x[5:], [0.0, Fl, 0.0], wind=w)
        np.testing.assert_allclose(Q, Q_ref, rtol=1e-10, atol=1e-9 * np.max(np.abs(Q_ref)))


def test_printed_maps_keep_only_the_printed_terms(states):
    model = CraneModel()
    x = states[0]
    Q = model.generalized_force(x[:5], x[5:], [0.0, 1.0, 0.0])
    assert Q[1] == pytest.approx(np.cos(x[1]), rel=1e-15)
    assert CraneParams().n == 9.0
