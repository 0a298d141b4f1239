"""The `telecrane.simulation` package: the one Divergence enum, `prepare`, and the old paths.

`tc.simulate(scn)` must run whether the attribute is the function (nothing imported the old
module) or the deprecated, callable module `telecrane.simulate`; the import state is global,
so those checks run in a fresh interpreter.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from telecrane.scenario import DivergenceBounds, paper_scenario
from telecrane.simulation import Divergence, Prepared, prepare, simulate
from telecrane.simulation.divergence import (
    _TEXT,
    check_bounds,
    check_bounds_nb,
    episode_reason,
    run_message,
)


def test_divergence_codes_keep_their_integer_values():
    """Compiled kernels return these numbers; saved results and the C/FMU exports know them."""
    assert {d.name: int(d) for d in Divergence} == {
        "OK": 0,
        "NONFINITE_STATE": 1,
        "ROPE_LENGTH": 2,
        "SWING": 3,
        "LUFF_LOW": 4,
        "LUFF_HIGH": 5,
        "NONFINITE_U": 6,
        "MODEL_REJECTED": 7,
        "EXTENSION": 8,
    }
    assert set(_TEXT) == set(Divergence) - {Divergence.OK}  # one message per reason


def _states() -> dict[Divergence, np.ndarray]:
    x = np.array([0.0, 0.5, 0.7, 5.0, 0.0, 0, 0, 0, 0, 0])
    cases = {Divergence.OK: x}
    for code, i, v in (
        (Divergence.NONFINITE_STATE, 7, math.nan),
        (Divergence.ROPE_LENGTH, 3, 0.0),
        (Divergence.SWING, 4, -1.6),
        (Divergence.LUFF_LOW, 1, -1.6),
        (Divergence.LUFF_HIGH, 1, 1.6),
        (Divergence.EXTENSION, 2, 51.0),
    ):
        y = x.copy()
        y[i] = v
        cases[code] = y
    return cases


@pytest.mark.parametrize("code", [d for d in Divergence if d not in (6, 7)])
def test_compiled_and_numpy_checks_give_the_same_reason(code):
    b = DivergenceBounds()
    x = _states()[code]
    assert check_bounds(x, b) is code
    assert check_bounds_nb(x, b.packed) == code
    assert Divergence(int(check_bounds_nb(x, b.packed))) is code


def test_messages_name_the_value_and_the_bound():
    b = DivergenceBounds()
    s = _states()
    assert run_message(Divergence.OK, 1.0, s[Divergence.OK], b) == "ok"
    msg = run_message(Divergence.SWING, 8.432, s[Divergence.SWING], b)
    assert msg == (
        "diverged at t = 8.432 s: swing theta = -1.6 rad (-91.67 deg) beyond the bound "
        "|theta| <= 1.5708 rad"
    )
    assert "phi_dot" not in run_message(1, 0.0, s[Divergence.NONFINITE_STATE], b)
    assert "q_dot = nan" in run_message(1, 0.0, s[Divergence.NONFINITE_STATE], b).replace(
        "np.float64(nan)", "nan"
    )
    assert run_message(6, 2.0, s[Divergence.OK], b, u="non-finite").endswith(
        "non-finite input u = non-finite"
    )
    assert "(bad stage)" in run_message(7, 2.0, s[Divergence.OK], b, extra="bad stage")
    tight = DivergenceBounds(psi_min=0.0, psi_max=math.radians(85.0))
    assert episode_reason(Divergence.LUFF_HIGH, s[Divergence.LUFF_HIGH], tight) == (
        "luff psi = 91.67 deg > 85 deg"
    )


def test_a_diverged_run_reports_the_enum_message():
    scn = paper_scenario("pid", t_end=9.0)  # the printed PID diverges at 8.43 s (docs/model.md)
    res = simulate(scn, mismatch=False)
    assert res.status == "diverged"
    x = res.x[-1]
    assert res.message.startswith(f"diverged at t = {res.t_fail:.6g} s: swing theta")
    assert not check_bounds(x, scn.bounds)  # the last stored sample is still inside


def test_prepare_is_the_run_set_up_with_named_fields():
    scn = paper_scenario("smc", disturbance="wind+faults", t_end=0.5)
    st = prepare(scn)
    assert isinstance(st, Prepared)
    assert st.scn is scn and st.n == scn.n_steps and not st.use_noise
    np.testing.assert_array_equal(st.x0, scn.resolved_x0())
    np.testing.assert_array_equal(st.ref, scn.resolved_ref())
    assert st.plant.params == scn.plant and st.nominal.params == scn.nominal
    assert st.wind == scn.wind and st.noise.shape == (1, 10)
    cc = st.ctrl.compile(st.nominal, st.ref, st.x0, scn.Ts, st.n)  # what the benchmarks use
    u, info = np.zeros(3), np.zeros(6)
    cc.step_fn(cc.params, cc.state, 0, 0.0, st.x0, u, info)
    np.testing.assert_allclose(u, simulate(scn, mismatch=False).u[0], rtol=0, atol=0)


_OLD_PATHS = r"""
import warnings
import numpy as np
import telecrane as tc

scn = tc.paper_scenario("smc", t_end=0.2)
assert callable(tc.simulate) and type(tc.simulate).__name__ == "function", type(tc.simulate)
a = tc.simulate(scn, mismatch=False)
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    import telecrane.simulate
    from telecrane.simulate import run_case, simulate
    import telecrane.plant as plant
kinds = sorted({str(w.message).split(" moved")[0] for w in caught
                if issubclass(w.category, DeprecationWarning)})
assert kinds == ["telecrane.plant", "telecrane.simulate"], kinds
assert type(tc.simulate).__name__ == "_CallableModule"  # the submodule rebound the attribute
b = tc.simulate(scn, mismatch=False)
c = simulate(scn, mismatch=False)
assert np.array_equal(a.x, b.x) and np.array_equal(a.x, c.x)
assert run_case is tc.simulation.run_case and plant.THETA == 3 and plant.EXTENSION == 8
print("ok")
"""


def test_tc_simulate_runs_as_the_function_and_as_the_deprecated_module():
    out = subprocess.run(
        [sys.executable, "-c", _OLD_PATHS], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stdout + out.stderr


def test_the_new_paths_import_no_shim():
    code = (
        "import warnings\n"
        "warnings.simplefilter('error', DeprecationWarning)\n"
        "import sys, telecrane.simulation, telecrane.simulation.plant\n"
        "from telecrane.simulation import simulate, run_case, prepare, Divergence\n"
        "assert 'telecrane.simulate' not in sys.modules and 'telecrane.plant' not in sys.modules\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
