"""Controller and closed-loop FMUs against telecrane's closed loop (NFOC alpha = 0.9, 45 s).

The reference is :func:`telecrane.simulation.simulate` of the paper scenario with wind and faults
(compiled engine: numba plant RK4 and numba control law). The FMU paths are C throughout: the
plant FMU and the controller FMU (the C law of ``telecrane export c``) connected in a loop in
Python through fmpy's FMU2Slave (1 ms communication step), and the closed-loop FMU alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate

from .fmu_helpers import INPUTS, STATES, Slave, build, max_rel, require_fmpy

TOL = 1e-6


@pytest.fixture(scope="module")
def scn():
    return paper_scenario("nfoc", 0.9, "wind+faults")


@pytest.fixture(scope="module")
def fmus(scn, tmp_path_factory):
    d = tmp_path_factory.mktemp("loop")
    return {
        "plant": build(paper_scenario(), "plant", d),  # disturbances off by default
        "controller": build(scn, "controller", d),
        "closed-loop": build(scn, "closed-loop", d),
    }


@pytest.fixture(scope="module")
def ref(scn):
    res = simulate(scn)
    assert res.status == "ok"
    return res


def test_controller_and_closed_loop_validate(fmus):
    fmpy = require_fmpy()
    from fmpy.validation import validate_fmu

    for what in ("controller", "closed-loop"):
        assert validate_fmu(str(fmus[what])) == [], what
    md = fmpy.read_model_description(str(fmus["controller"]))
    assert [v.name for v in md.modelVariables if v.causality == "input"] == list(STATES)
    assert [v.name for v in md.modelVariables if v.causality == "output"] == list(INPUTS)
    md = fmpy.read_model_description(str(fmus["closed-loop"]))
    assert not [v for v in md.modelVariables if v.causality == "input"]
    outs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert outs == [*STATES, *INPUTS]


@pytest.mark.slow
def test_plant_and_controller_fmus_in_a_loop_reproduce_simulate(fmus, scn, ref):
    plant, ctrl = Slave(fmus["plant"], "plant"), Slave(fmus["controller"], "ctrl")
    plant.start(bools={"wind_on": True, "faults_on": True})
    ctrl.start()
    n, Ts = scn.n_steps, scn.Ts
    X, U = np.empty((n, 10)), np.empty((n, 3))
    for k in range(n):
        x = plant.get(STATES)
        ctrl.set(STATES, x)
        u = ctrl.get(INPUTS)
        X[k], U[k] = x, u
        if k == n - 1:
            break
        plant.set(INPUTS, u)
        plant.fmu.doStep(k * Ts, Ts)
        ctrl.fmu.doStep(k * Ts, Ts)
    plant.close()
    ctrl.close()
    err_x = max_rel(X, ref.x)
    err_u = float(np.max(np.abs(U - ref.u)) / np.max(np.abs(ref.u)))
    assert err_x <= TOL, f"states: largest relative difference {err_x:.3e} > {TOL:g}"
    assert err_u <= TOL, f"inputs: largest difference {err_u:.3e} of max |u| > {TOL:g}"


def test_closed_loop_fmu_reproduces_simulate(fmus, scn, ref):
    s = Slave(fmus["closed-loop"])
    s.start()
    every = 100  # communication step 0.1 s = 100 samples inside the FMU
    rows = list(range(0, scn.n_steps, every))
    X, U = [], []
    for j, k in enumerate(rows):
        X.append(s.get(STATES))
        U.append(s.get(INPUTS))
        if j < len(rows) - 1:
            s.fmu.doStep(k * scn.Ts, every * scn.Ts)
    s.close()
    X, U = np.array(X), np.array(U)
    err_x = max_rel(X, ref.x[rows])
    err_u = float(np.max(np.abs(U - ref.u[rows])) / np.max(np.abs(ref.u)))
    assert err_x <= TOL, f"states: largest relative difference {err_x:.3e} > {TOL:g}"
    assert err_u <= TOL, f"inputs: largest difference {err_u:.3e} of max |u| > {TOL:g}"


def test_controller_fmu_step_is_idempotent_and_sampled_at_ts(fmus, scn):
    from fmpy.fmi1 import FMICallException

    x0 = scn.resolved_x0()
    x1 = x0 + np.array([0.1, 0.01, 0.02, -0.05, 0.01, 0, 0, 0, 0, 0])
    a, b = Slave(fmus["controller"], "a"), Slave(fmus["controller"], "b")
    a.start()
    b.start()
    a.set(STATES, x1)
    a.get(INPUTS)  # evaluated once at x1 ...
    a.set(STATES, x0)  # ... then the input corrected before the step
    b.set(STATES, x0)
    np.testing.assert_array_equal(a.get(INPUTS), b.get(INPUTS))
    for s in (a, b):
        s.fmu.doStep(0.0, scn.Ts)
        s.set(STATES, x0)
    np.testing.assert_array_equal(a.get(INPUTS), b.get(INPUTS))
    with pytest.raises(FMICallException):
        a.fmu.doStep(scn.Ts, 2 * scn.Ts)
    assert any("use a step of Ts" in m for m in a.log), a.log
    b.close()
    a.fmu.freeInstance()


def test_closed_loop_fmu_stops_where_the_law_tables_end(scn, tmp_path):
    from dataclasses import replace

    from fmpy.fmi1 import FMICallException

    short = replace(scn, t_end=0.05)  # the fractional law's tables end just after t_end
    s = Slave(build(short, "closed-loop", tmp_path))
    s.start()
    s.fmu.doStep(0.0, 0.05)
    with pytest.raises(FMICallException):
        s.fmu.doStep(0.05, 0.01)
    assert any("tables end after" in m for m in s.log), s.log
    s.fmu.freeInstance()
