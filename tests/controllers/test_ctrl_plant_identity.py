"""Each law, applied to the full 5-DOF nominal plant, produces the actuated acceleration its
derivation promises (checked with CraneModel.accelerations, not the reduced form the laws use).

- NFOC:   qa_ddot = -w + Meq^-1 Lhat           (43) with L_nom: exact model cancellation
- SMC:    qa_ddot = -bracket - Meq^-1 Jua K sgn(s), i.e. s_dot + lam s = -Meq^-1 Jua K sgn(s)
- PID:    qa_ddot = -(Kp ea + Kd dqa + Ki int eu)                                       (59)
- StabilisedPID: qa_ddot = -K [ea, eu, dqa, dqu, int ea]
"""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.controllers import make_controller


def _qa_ddot(model, x, u):
    q, dq = x[:5], x[5:]
    return model.accelerations(q, dq, model.generalized_force(q, dq, u))[:3]


def _check(model, ref, x0, h, ctrl, expected_fn, n=100):
    X = h.smooth_trajectory(ref, n)
    st = ctrl.init(model, ref, x0, h.TS, n)
    worst = 0.0
    for k in range(n):
        st, u, info = ctrl.step(st, k, k * h.TS, X[k])
        got = _qa_ddot(model, X[k], u)
        want = expected_fn(st, X[k], info)
        worst = max(worst, np.max(np.abs(got - want)) / max(np.max(np.abs(want)), 1e-6))
    return worst


def test_nfoc_cancels_the_nominal_model(model, ref, x0, h):
    """alpha = 1 with a large beta (so Lhat matters): qa_ddot = -v + Meq^-1 Lhat."""
    ctrl = make_controller("nfoc", alpha=1.0, beta=(2e7,) * 5)
    cfg = ctrl.config
    lam, rho, eta = np.array(cfg.lam), np.array(cfg.rho), np.array(cfg.eta)

    def want(st, x, info):
        f = x[:5] - ref
        e = info[:3]
        v = 2 * lam * x[5:8] + lam**2 * f[:3] + rho @ x[8:] + lam * (rho @ f[3:]) + eta * np.sign(e)
        Meq = model.reduced(x[:5], x[5:]).Meq
        return -v + np.linalg.solve(Meq, info[3:])

    worst = _check(model, ref, x0, h, ctrl, want)
    assert worst < 1e-9, f"largest relative deviation {worst:.2e}"


@pytest.mark.parametrize("sign", ["-", "+"])
def test_smc_reaching_law(model, ref, x0, h, sign):
    ctrl = make_controller("smc", sign=sign)
    cfg = ctrl.config
    lam, rho, K = np.array(cfg.lam), np.array(cfg.rho), np.array(cfg.K)
    sg = -1.0 if sign == "-" else 1.0

    def want(st, x, info):
        f = x[:5] - ref
        s = x[5:8] + lam * f[:3] + rho @ f[3:]
        np.testing.assert_allclose(info[:3], s, rtol=1e-13)
        bracket = 2 * lam * x[5:8] + lam**2 * f[:3] + rho @ x[8:] + lam * (rho @ f[3:])
        red = model.reduced(x[:5], x[5:])
        return -bracket + np.linalg.solve(red.Meq, red.Jua * sg * K * np.sign(s))

    worst = _check(model, ref, x0, h, ctrl, want)
    assert worst < 1e-9, f"largest relative deviation {worst:.2e}"


def test_pid_law(model, ref, x0, h):
    ctrl = make_controller("pid")
    cfg = ctrl.config
    Kp, Kd, Ki = np.array(cfg.Kp), np.array(cfg.Kd), np.array(cfg.Ki)

    def want(st, x, info):
        f = x[:5] - ref
        return -(Kp * f[:3] + Kd * x[5:8] + Ki @ st.state.integral)

    worst = _check(model, ref, x0, h, ctrl, want)
    assert worst < 1e-9, f"largest relative deviation {worst:.2e}"


def test_stabilised_pid_law(model, ref, x0, h):
    ctrl = make_controller("pid-stabilised")
    K = ctrl.gains(model, ref)

    def want(st, x, info):
        xi = np.concatenate([x[:5] - ref, x[5:], st.state.integral])
        return -K @ xi

    worst = _check(model, ref, x0, h, ctrl, want)
    assert worst < 1e-9, f"largest relative deviation {worst:.2e}"
