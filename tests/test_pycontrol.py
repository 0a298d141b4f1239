"""python-control both ways: controllers as nlsys blocks, the closed loop against simulate()."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import telecrane as tc
from telecrane.crane import INPUT_NAMES, STATE_NAMES, CraneModel
from telecrane.crane import operating_point as sc
from telecrane.errors import ConfigError, ModelError
from telecrane.simulation import simulate

control = pytest.importorskip("control")
from telecrane.pycontrol import closed_loop, rope_event  # noqa: E402


def _scenario(name: str, t_end: float, **kw) -> tc.Scenario:
    scn = tc.paper_scenario(controller=name, disturbance="none", **kw)
    return dataclasses.replace(scn, t_end=t_end, Ts=1e-3, mode="continuous")


@pytest.mark.parametrize(
    ("name", "kw", "t_end"),
    [("nfoc", {"alpha": 1.0}, 0.4), ("smc", {}, 0.5), ("pid-stabilised", {}, 0.5)],
)
def test_closed_loop_matches_the_continuous_simulator(name, kw, t_end):
    """input_output_response (LSODA, adaptive) against simulate(mode='continuous') (RK4, h = 1
    ms): two integrators of the same equations; the RK4 error at h = 1 ms is ~1e-7."""
    scn = _scenario(name, t_end, **kw)
    sys, X0 = closed_loop(scn)
    assert sys.ninputs == 0 and list(sys.output_labels) == [*STATE_NAMES, *INPUT_NAMES]
    n = round(t_end / 0.01) + 1
    T = np.linspace(0.0, t_end, n)
    resp = control.input_output_response(
        sys, T, 0, X0, solve_ivp_method="LSODA", solve_ivp_kwargs={"rtol": 1e-8, "atol": 1e-8}
    )
    res = simulate(scn)
    assert res.status == "ok"
    x_sim = res.x[::10][:n]
    span = np.ptp(x_sim, axis=0)
    assert np.max(span) > 0.05  # the crane moves: the comparison is not of two constants
    err = np.max(np.abs(resp.outputs[:10].T - x_sim), axis=0)
    assert np.all(err < 1e-5), f"largest difference {err.max():.3g} (state {err.argmax()})"
    u_sim = res.u[::10][:n]
    u_err = np.max(np.abs(resp.outputs[10:].T - u_sim)) / np.max(np.abs(u_sim))
    assert u_err < 1e-4, f"largest relative input difference {u_err:.3g}"


def test_controller_block_survives_the_all_zero_trial_state():
    """python-control evaluates each block at zero inputs first; s = 0 there."""
    scn = _scenario("pid", 1.0)
    model = CraneModel(params=scn.nominal)
    ctrl = tc.make_controller("pid")
    with pytest.raises(ModelError):  # the law itself refuses s = 0 ...
        ctrl.continuous_form(model, scn.resolved_ref(), scn.resolved_x0()).u_fn(
            0.0, np.zeros(10), np.zeros(2)
        )
    blk = ctrl.to_nlsys(model, scn.resolved_ref(), scn.resolved_x0())  # ... the block does not
    z0 = blk.z0
    np.testing.assert_array_equal(blk.output(0.0, z0, np.zeros(10)), np.zeros(3))
    assert np.all(np.isnan(blk.dynamics(0.0, z0, np.zeros(10))))
    x0 = scn.resolved_x0()
    u = blk.output(0.0, z0, x0)
    form = ctrl.continuous_form(model, scn.resolved_ref(), x0)
    np.testing.assert_array_equal(u, form.u_fn(0.0, x0, z0))


def test_fractional_order_has_no_nlsys():
    scn = tc.paper_scenario(controller="nfoc", alpha=0.9)
    with pytest.raises(ConfigError, match="alpha = 1 only"):
        tc.make_controller("nfoc", alpha=0.9).to_nlsys(
            CraneModel(), scn.resolved_ref(), scn.resolved_x0()
        )


def test_disturbed_scenario_is_refused_with_a_hint():
    scn = tc.paper_scenario(controller="smc", disturbance="wind")
    with pytest.raises(ConfigError, match=r"telecrane\.simulation"):
        closed_loop(scn)


def test_plant_block_rejects_trial_states_with_s_below_zero():
    """A hard hoist drives s to ~7 mm; the adaptive integrator tries states with s <= 0 on the
    way. The old adapter raised there and lost the response; the block returns NaN, the step
    is rejected and the whole response comes back."""
    model = CraneModel()
    x0 = sc.initial_state(model.params)
    u0 = sc.holding_inputs(model, x0)
    sys = model.to_nlsys()
    x_bad = x0.copy()
    x_bad[3] = -0.1
    assert np.all(np.isnan(sys.dynamics(0.0, x_bad, u0)))
    with pytest.raises(ModelError):
        model.rhs_compiled(0.0, x_bad, u0)

    trials = {"bad": 0}

    def counted(t, x, u, params):
        trials["bad"] += int(x[3] <= 0)
        return sys.updfcn(t, x, u, params)

    probe = control.nlsys(counted, None, inputs=3, states=10, outputs=10)
    T = np.linspace(0.0, 5.0, 51)
    U = np.tile(u0 + np.array([5e5, 0.0, 0.0]), (51, 1)).T
    resp = control.input_output_response(probe, T, U, x0)
    assert trials["bad"] > 0  # the integrator did try s <= 0 ...
    assert resp.time[-1] == 5.0 and np.all(resp.states[3] > 0)  # ... and the response survived
    old = control.nlsys(
        lambda t, x, u, p: model.rhs_compiled(t, x, u), None, inputs=3, states=10, outputs=10
    )
    with pytest.raises(ModelError):
        control.input_output_response(old, T, U, x0)

    ev = control.input_output_response(sys, T, U, x0, solve_ivp_kwargs={"events": rope_event(0.5)})
    assert ev.time[-1] < 5.0 and ev.states[3, -1] >= 0.5
