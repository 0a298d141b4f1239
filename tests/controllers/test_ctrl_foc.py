"""The FOC oracle (24): with full knowledge the true plant obeys qa_ddot = -w exactly."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.controllers import make_controller
from telecrane.crane import CraneModel, CraneParams
from telecrane.disturbances import ActuatorFaults, WindPulse


def _accel(plant, x, u, t, wind, faults):
    """Accelerations of the full 5-DOF true plant (not the reduced form the law uses)."""
    q, dq = x[:5], x[5:]
    w = wind.forces(t) if wind is not None else np.zeros(3)
    f = faults.force(t, q, dq, u) if faults is not None else np.zeros(3)
    Q = plant.generalized_force(q, dq, u, wind=w, fault=f)
    return plant.accelerations(q, dq, Q)


@pytest.mark.parametrize("mode", ["literal", "efficiency80"])
def test_oracle_cancels_everything(model, ref, x0, h, mode):
    """alpha = 1, uncertain plant, wind on, all three faults on: qa_ddot = -v to 1e-9."""
    plant = CraneModel(CraneParams(mp=600.0, bp=96.0, kp=30000.0))
    wind = WindPulse(t_on=0.0, t_off=10.0)
    faults = ActuatorFaults(
        delta=(0.3, 0.2, 0.4),
        t_on=(0.0, 0.0, 0.0),
        t_off=(np.inf, np.inf, np.inf),
        luff_fault_mode=mode,
    ).for_model(plant)
    ctrl = make_controller("foc", alpha=1.0).with_truth(plant, wind, faults)
    X = h.smooth_trajectory(ref, 200)
    st = ctrl.init(model, ref, x0, h.TS, 200)
    lam = np.array(ctrl.config.lam)
    rho = np.array(ctrl.config.rho)
    eta = np.array(ctrl.config.eta)
    worst = 0.0
    for k in range(200):
        t = 1.0 + k * h.TS  # inside every window, faults grown (beta_i(t) > 0.6)
        x = X[k]
        st, u, info = ctrl.step(st, k, t, x)
        f = x[:5] - ref
        e = x[5:8] + lam * f[:3] + rho @ f[3:]
        v = 2 * lam * x[5:8] + lam**2 * f[:3] + rho @ x[8:] + lam * (rho @ f[3:]) + eta * np.sign(e)
        qdd = _accel(plant, x, u, t, wind, faults)
        worst = max(worst, np.max(np.abs(qdd[:3] + v) / np.maximum(np.abs(v), 1e-3)))
        assert np.any(np.abs(info[3:]) > 0.1), "H should be non-zero here"
    assert worst < 1e-9, f"largest relative |qa_ddot + v|: {worst:.3e}"


def test_oracle_without_truth_is_nfoc_without_estimator(model, ref, x0, h):
    """No truth given: the oracle uses the init model and no disturbance, i.e. the NFOC with
    Lhat = 0 (same law, same streams)."""
    X = h.smooth_trajectory(ref, 300)
    _, U1, I1 = h.run_numpy(make_controller("foc", alpha=0.9), model, ref, x0, X)
    _, U2, I2 = h.run_numpy(
        make_controller("nfoc", alpha=0.9, use_estimator=False), model, ref, x0, X
    )
    assert h.rel_err(U1, U2) < 1e-12 and h.rel_err(I1[:, :3], I2[:, :3]) < 1e-12
    assert np.all(I1[:, 3:] == 0.0)


def test_oracle_continuous_form(model, ref, x0, h):
    plant = CraneModel(CraneParams(mp=450.0))
    wind = WindPulse(t_on=0.0, t_off=1.0)
    ctrl = make_controller("foc", alpha=1.0).with_truth(plant, wind, None)
    form = ctrl.continuous_form(model, ref, x0)
    X = h.smooth_trajectory(ref, 20)
    st = ctrl.init(model, ref, x0, h.TS, 20)
    for k in range(20):
        st, u, _ = ctrl.step(st, k, 0.5, X[k])
        np.testing.assert_allclose(form.u_fn(0.5, X[k], form.z0), u, rtol=1e-13)
