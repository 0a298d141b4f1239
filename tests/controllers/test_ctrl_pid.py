"""PID (59) as printed is linearly unstable; the stabilised PID (ours) is stable."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.controllers import StabilisedPID, make_controller, reduced_linearization


def closed_loop_jacobian(model, ref, x0, ctrl, eps=1e-6):
    """Jacobian of [x; z]' = [rhs(x, u_fn(x, z)); dz_fn(x, z)] at the target, by central
    differences of the full 5-DOF plant (model.rhs) and the controller's continuous form."""
    form = ctrl.continuous_form(model, ref, x0)
    y0 = np.concatenate([ref, np.zeros(5), form.z0])

    def F(y):
        x, z = y[:10], y[10:]
        return np.concatenate([model.rhs(0.0, x, form.u_fn(0.0, x, z)), form.dz_fn(0.0, x, z)])

    assert np.max(np.abs(F(y0))) < 1e-9, "the target is not an equilibrium"
    n = y0.size
    J = np.empty((n, n))
    for i in range(n):
        hstep = eps * max(1.0, abs(y0[i]))
        yp, ym = y0.copy(), y0.copy()
        yp[i] += hstep
        ym[i] -= hstep
        J[:, i] = (F(yp) - F(ym)) / (2 * hstep)
    return J


def test_printed_pid_is_linearly_unstable(model, ref, x0):
    ev = np.linalg.eigvals(closed_loop_jacobian(model, ref, x0, make_controller("pid")))
    mx = ev.real.max()
    print(f"printed PID (59): max Re(eig) = {mx:+.4f}")
    assert 0.1 < mx < 0.3, f"spec: about +0.2, measured {mx:+.4f}"


def test_stabilised_pid_is_linearly_stable(model, ref, x0):
    ctrl = make_controller("pid-stabilised")
    ev = np.linalg.eigvals(closed_loop_jacobian(model, ref, x0, ctrl))
    mx = ev.real.max()
    print(f"stabilised PID: max Re(eig) = {mx:+.4f}")
    assert mx < -0.05, f"max Re(eig) = {mx:+.4f}"
    # the design model (reduced, feedback-linearised) predicts the same spectrum
    A, B = reduced_linearization(model, ref)
    K = ctrl.gains(model, ref)
    ev_design = np.sort_complex(np.linalg.eigvals(A - B @ K))
    ev_full = np.sort_complex(ev)
    err = np.max(np.abs(ev_full - ev_design) / np.abs(ev_design))
    assert err < 1e-4, f"design vs full-plant eigenvalues differ by {err:.2e} (relative)"


def test_stabilised_pid_integrates_ea_but_not_eu(model, ref):
    """Held at the target with a constant swing offset, the input stays constant (no integral
    of eu winds up); with a constant luff offset it drifts (the integral of ea acts)."""
    K = StabilisedPID().gains(model, ref)
    assert K.shape == (3, 13)  # [ea, eu, dqa, dqu, int ea]

    def inputs(dx):
        ctrl = StabilisedPID()
        x = np.concatenate([ref, np.zeros(5)]) + dx
        st = ctrl.init(model, ref, x, 1e-3, 200)
        us = []
        for k in range(200):
            st, u, _ = ctrl.step(st, k, k * 1e-3, x)
            us.append(u)
        return np.array(us)

    swing = np.zeros(10)
    swing[4] = 0.01
    u_sw = inputs(swing)
    drift_sw = np.max(np.abs(u_sw - u_sw[0]) / np.maximum(np.abs(u_sw[0]), 1.0))
    luff = np.zeros(10)
    luff[1] = 0.01
    u_lf = inputs(luff)
    drift_lf = np.max(np.abs(u_lf[-1] - u_lf[0]) / np.maximum(np.abs(u_lf[0]), 1.0))
    print(
        f"relative input drift over 0.2 s: swing offset {drift_sw:.2e}, luff offset {drift_lf:.2e}"
    )
    assert drift_sw < 1e-12, drift_sw
    assert drift_lf > 1e3 * max(drift_sw, 1e-15), (drift_lf, drift_sw)


@pytest.mark.parametrize("name", ["pid", "pid-stabilised"])
def test_pid_continuous_form_matches_sampled_law(model, ref, x0, h, name):
    ctrl = make_controller(name)
    form = ctrl.continuous_form(model, ref, x0)
    X = h.smooth_trajectory(ref, 50)
    st = ctrl.init(model, ref, x0, h.TS, 50)
    for k in range(50):
        prev = st.state.integral.copy()
        st, u, _ = ctrl.step(st, k, k * h.TS, X[k])
        np.testing.assert_allclose(form.u_fn(0.0, X[k], st.state.integral), u, rtol=1e-13)
        if k > 0:  # trapezoid of dz_fn
            trap = prev + 0.5 * h.TS * (form.dz_fn(0, X[k - 1], prev) + form.dz_fn(0, X[k], prev))
            np.testing.assert_allclose(st.state.integral, trap, rtol=1e-13, atol=1e-18)


@pytest.mark.parametrize(
    ("name", "kw", "expected"),
    [
        ("nfoc", {"alpha": 1.0, "eta": (0.0,) * 3, "use_estimator": False}, -0.350),
        ("smc", {"K": (0.0,) * 3}, -0.397),
    ],
)
def test_nfoc_and_smc_are_locally_stable(model, ref, x0, name, kw, expected):
    """Spec item 21: local stability at the target, checked numerically (the switching terms
    are off: sgn has no linearisation). Spec values: neural -0.350, SMC -0.397."""
    J = closed_loop_jacobian(model, ref, x0, make_controller(name, **kw))
    # without the estimator the 15 weights neither move nor act (dz = 0, u independent of z):
    # their block only adds exact zero eigenvalues
    assert not np.any(J[:10, 10:]) and not np.any(J[10:, :])
    ev = np.linalg.eigvals(J[:10, :10])
    mx = ev.real.max()
    print(f"{name}: max Re(eig) = {mx:+.4f}")
    assert abs(mx - expected) < 2e-3, f"max Re(eig) = {mx:+.5f}, spec {expected}"
