"""Compiled steps agree with the NumPy reference steps; states copy and restore exactly."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.controllers import ActuatorLimits, make_controller
from telecrane.crane import CraneModel, CraneParams
from telecrane.disturbances import ActuatorFaults, WindPulse

N = 400
TOL = 1e-12


def _cases():
    out = []
    for alpha in (1.0, 0.95, 0.9):
        for hist in ("fast", "exact"):
            out.append(("nfoc", {"alpha": alpha, "history": hist, "beta": (2.2e7,) * 5}))
            out.append(("foc", {"alpha": alpha, "history": hist}))
    out += [
        ("nfoc", {"alpha": 0.4, "beta": (2.2e7,) * 5}),
        ("foc", {"alpha": 0.3, "history": "exact"}),
        ("nfoc", {"alpha": 0.9, "switching": "tanh", "boundary": 0.05, "use_model": False}),
        ("nfoc", {"alpha": 0.9, "outer": "caputo"}),
        ("nfoc", {"alpha": 1.0, "use_estimator": False, "switching": "sat"}),
        ("smc", {}),
        ("smc", {"sign": "+", "switching": "sigmoid", "boundary": (0.1, 0.2, 0.3)}),
        ("pid", {}),
        ("pid-stabilised", {}),
    ]
    return out


def _ids(case):
    name, kw = case
    return name + "-" + "-".join(f"{k}={v}" for k, v in kw.items() if k != "beta")


@pytest.fixture(scope="module")
def truth():
    """A plant differing from the nominal one, plus wind and faults active inside the run."""
    plant = CraneModel(CraneParams(mp=450.0, bp=100.0))
    wind = WindPulse(t_on=0.1, t_off=0.25)
    faults = ActuatorFaults(
        delta=(0.5, 0.4, 0.6), t_on=(0.05, 0.1, 0.15), t_off=(np.inf, 0.3, np.inf)
    ).for_model(plant)
    return plant, wind, faults


@pytest.mark.parametrize("case", _cases(), ids=_ids)
def test_compiled_equals_numpy(model, ref, x0, h, truth, case):
    name, kw = case
    ctrl = make_controller(name, **kw)
    if name == "foc":
        ctrl = ctrl.with_truth(*truth)
    X = h.smooth_trajectory(ref, N)
    _, U0, I0 = h.run_numpy(ctrl, model, ref, x0, X)
    cc = ctrl.compile(model, ref, x0, h.TS, N)
    U1, I1 = h.run_compiled(cc, X)
    eu = h.rel_err(U1, U0)
    ee = h.rel_err(I1[:, :3], I0[:, :3])
    el = h.rel_err(I1[:, 3:], I0[:, 3:])
    assert max(eu, ee, el) <= TOL, (
        f"{name} {kw}: largest relative differences u {eu:.2e}, e {ee:.2e}, Lhat {el:.2e}"
    )


def test_foc_efficiency80_compiled_equals_numpy(model, ref, x0, h, truth):
    plant, wind, _ = truth
    faults = ActuatorFaults(luff_fault_mode="efficiency80", t_on=(0.05, 0.1, 0.15)).for_model(plant)
    ctrl = make_controller("foc", alpha=0.9).with_truth(plant, wind, faults)
    X = h.smooth_trajectory(ref, N)
    _, U0, I0 = h.run_numpy(ctrl, model, ref, x0, X)
    U1, I1 = h.run_compiled(ctrl.compile(model, ref, x0, h.TS, N), X)
    assert h.rel_err(U1, U0) <= TOL and h.rel_err(I1, I0) <= TOL


@pytest.mark.parametrize(
    ("name", "kw"),
    [
        ("nfoc", {"alpha": 0.9}),
        ("nfoc", {"alpha": 0.95, "history": "exact"}),
        ("nfoc", {"alpha": 1.0}),
        ("foc", {"alpha": 0.9}),
        ("smc", {}),
        ("pid", {}),
        ("pid-stabilised", {}),
    ],
)
def test_copy_restore_gives_bit_identical_continuation(model, ref, x0, h, name, kw):
    ctrl = make_controller(name, **kw)
    X = h.smooth_trajectory(ref, 300)
    # NumPy path
    st = ctrl.init(model, ref, x0, h.TS, 300)
    st, _, _ = h.run_numpy(ctrl, model, ref, x0, X[:150], state=st)
    saved = st.copy()
    _, Ua, Ia = h.run_numpy(ctrl, model, ref, x0, X[150:], state=st, k0=150)
    _, Ub, Ib = h.run_numpy(ctrl, model, ref, x0, X[150:], state=saved, k0=150)
    assert np.array_equal(Ua, Ub) and np.array_equal(Ia, Ib), "NumPy restart differs"
    # compiled path
    cc = ctrl.compile(model, ref, x0, h.TS, 300)
    h.run_compiled(cc, X[:150])
    saved_c = cc.copy()
    Uc, Ic = h.run_compiled(cc, X[150:], k0=150)
    Ud, Id = h.run_compiled(saved_c, X[150:], k0=150)
    assert np.array_equal(Uc, Ud) and np.array_equal(Ic, Id), "compiled restart differs"
    # and the full compiled run equals the NumPy one
    assert h.rel_err(Uc, Ua) <= TOL


def test_compiled_checks_sample_index(model, ref, x0, h):
    cc = make_controller("nfoc", alpha=0.9).compile(model, ref, x0, h.TS, 10)
    u, info = np.zeros(3), np.zeros(6)
    cc.step_fn(cc.params, cc.state, 0, 0.0, x0, u, info)
    with pytest.raises(ValueError, match="sample index"):
        cc.step_fn(cc.params, cc.state, 3, 0.0, x0, u, info)


def test_limited_compiled_equals_numpy(model, ref, x0, h):
    lim = ActuatorLimits(u_max=(3e5, 3e5, 1e4), du_max=(2e6, 1e7, 5e5), u_min=(0.0, 1e5, 0.0))
    ctrl = lim.wrap(make_controller("nfoc", alpha=0.9))
    X = h.smooth_trajectory(ref, N)
    _, U0, I0 = h.run_numpy(ctrl, model, ref, x0, X)
    U1, I1 = h.run_compiled(ctrl.compile(model, ref, x0, h.TS, N), X)
    assert h.rel_err(U1, U0) <= TOL and h.rel_err(I1, I0) <= TOL


@pytest.mark.parametrize(
    ("name", "kw"),
    [
        ("nfoc", {"alpha": 0.9}),
        ("nfoc", {"alpha": 1.0, "beta": (2.2e7,) * 5}),
        ("nfoc-robust", {"alpha": 0.95}),
        ("foc", {"alpha": 0.9}),
        ("smc", {"switching": "tanh"}),
        ("pid", {}),
        ("pid-stabilised", {}),
    ],
)
def test_one_source_numpy_step_and_continuous_form_run_the_kernel(model, ref, x0, h, name, kw):
    """One source per law: the NumPy step is the compiled kernel (bit-identical), and at
    alpha = 1 the continuous form's u_fn at the sampled internal state is the sampled u."""
    ctrl = make_controller(name, **kw)
    X = h.smooth_trajectory(ref, 120)
    _, U0, I0 = h.run_numpy(ctrl, model, ref, x0, X)
    U1, I1 = h.run_compiled(ctrl.compile(model, ref, x0, h.TS, 120), X)
    assert np.array_equal(U0, U1) and np.array_equal(I0, I1)
    if kw.get("alpha", 1.0) != 1.0 or name == "nfoc-robust":
        return
    form = ctrl.continuous_form(model, ref, x0)
    st = ctrl.init(model, ref, x0, h.TS, 120)
    for k in range(120):
        st, u, _ = ctrl.step(st, k, k * h.TS, X[k])
        z = {"nfoc": lambda s: s.W.ravel(), "pid": lambda s: s.integral}.get(
            name.split("-")[0], lambda s: np.zeros(0)
        )(st.state)
        assert np.array_equal(form.u_fn(k * h.TS, X[k], z), u), k
