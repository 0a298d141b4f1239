"""python-control adapter and linearisation at the initial equilibrium."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.crane import CraneModel
from telecrane.crane import operating_point as sc

control = pytest.importorskip("control")


@pytest.fixture(scope="module")
def setup():
    model = CraneModel()
    x0 = sc.initial_state(model.params)
    u0 = sc.holding_inputs(model, x0)
    return model, x0, u0


def test_nlsys_dynamics_equal_rhs(setup, states):
    model, _, u0 = setup
    for compiled in (True, False):
        sys = model.to_nlsys(compiled=compiled)
        assert sys.ninputs == 3 and sys.nstates == 10 and sys.noutputs == 10
        for x in states[:10]:
            np.testing.assert_allclose(
                sys.dynamics(0.0, x, u0), model.rhs(0.0, x, u0), rtol=1e-12, atol=1e-12
            )


def test_nlsys_stays_at_rest_under_holding_inputs(setup):
    model, x0, u0 = setup
    sys = model.to_nlsys()
    t = np.linspace(0.0, 1.0, 11)
    resp = control.input_output_response(sys, t, np.tile(u0, (11, 1)).T, x0)
    assert np.max(np.abs(resp.states - x0[:, None])) < 1e-9


def test_linearisation_closed_form_entries_and_cross_path(setup):
    model, x0, u0 = setup
    p = model.params
    A, B = model.linearize(x0, u0)
    # drum row: phi_dd = (Mh - bp Rh^2 phid - bp Rh (a sd + qd) - kp Rh xi - Rh T0) / Jh
    assert A[5, 0] == pytest.approx(-p.kp * p.Rh**2 / p.Jh, rel=1e-7)
    assert A[5, 3] == pytest.approx(-p.kp * p.Rh * p.a / p.Jh, rel=1e-7)
    assert A[5, 5] == pytest.approx(-p.bp * p.Rh**2 / p.Jh, rel=1e-7)
    assert B[5, 0] == pytest.approx(1.0 / p.Jh, rel=1e-7)
    np.testing.assert_array_equal(A[:5, 5:], np.eye(5))
    # python-control's own linearisation of the adapter (an independent finite difference)
    lin = control.linearize(model.to_nlsys(), x0, u0)
    np.testing.assert_allclose(lin.A, A, rtol=1e-4, atol=1e-6 * np.max(np.abs(A)))
    np.testing.assert_allclose(lin.B, B, rtol=1e-4, atol=1e-6 * np.max(np.abs(B)))
    ss = model.to_statespace(x0, u0)
    np.testing.assert_array_equal(ss.A, A)


def test_open_loop_modes_stable_except_the_neutral_hoist(setup):
    """Every mode decays except one: hoisting at constant rope stretch under constant torque.

    With Mh = Rh T0 held, turning the drum by d phi and paying out a d s = -Rh d phi leaves xi,
    the cylinder springs and (at theta = 0) the potential unchanged (a T0 = mp g), so
    v = [a, 0, 0, -Rh, 0, 0...] spans a double zero eigenvalue; all other modes are damped.
    """
    model, x0, u0 = setup
    p = model.params
    A, _ = model.linearize(x0, u0)
    v = np.zeros(10)
    v[0], v[3] = p.a, -p.Rh
    assert np.max(np.abs(A @ v)) < 1e-7 * np.max(np.abs(A)), np.max(np.abs(A @ v))
    ev = np.linalg.eigvals(A)
    order = np.argsort(np.abs(ev))
    neutral, rest = ev[order[:2]], ev[order[2:]]
    assert np.max(np.abs(neutral)) < 1e-6, neutral
    assert np.max(rest.real) < -1e-5, f"largest real part of the other modes {rest.real.max()}"
