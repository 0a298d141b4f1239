"""The plant FMU (``telecrane export fmu --what plant``) in fmpy against telecrane's own RK4.

Built once per module from the paper's crane (no wind, no faults by default); checked with
fmpy's model-description validation, fmpy's simulate_fmu and its low-level FMU2Slave API.
"""

from __future__ import annotations

import zipfile
from dataclasses import fields, replace

import numpy as np
import pytest

from telecrane.crane import CraneModel, CraneParams, ModelOptions
from telecrane.crane.operating_point import holding_inputs, initial_state
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.export.fmu import platform_dir
from telecrane.scenario import paper_scenario
from telecrane.simulation.plant import rk4_step_nb, work_array

from .fmu_helpers import INPUTS, STATES, Slave, build, max_rel, require_fmpy


@pytest.fixture(scope="module")
def scn():
    return paper_scenario()


@pytest.fixture(scope="module")
def fmu(scn, tmp_path_factory):
    return build(scn, "plant", tmp_path_factory.mktemp("plant"))


@pytest.fixture
def slave(fmu):
    s = Slave(fmu)
    yield s
    s.close()


def _python_run(model, wind, faults, x0, u_of_t, Ts, n, substeps=1):
    """telecrane's plant: n samples of Ts, u held, `substeps` rk4_step_nb steps per sample."""
    p, pw, pf = model.packed, wind.packed, faults.for_model(model).packed
    x, w, h = x0.copy(), work_array(), Ts / substeps
    out = [x.copy()]
    for k in range(n):
        u = np.asarray(u_of_t(k * Ts), dtype=float)
        for j in range(substeps):
            rk4_step_nb(p, pw, pf, k * Ts + j * h, x, u, h, w)
        out.append(x.copy())
    return np.array(out)


def _fmu_run(slave, u_of_t, Ts, n):
    out = [slave.get(STATES)]
    for k in range(n):
        slave.set(INPUTS, u_of_t(k * Ts))
        slave.fmu.doStep(k * Ts, Ts)
        out.append(slave.get(STATES))
    return np.array(out)


def test_model_description_validates_and_archive_is_a_source_fmu(fmu):
    fmpy = require_fmpy()
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu)) == []
    md = fmpy.read_model_description(str(fmu))
    ident = md.coSimulation.modelIdentifier
    names = zipfile.ZipFile(fmu).namelist()
    plat, suffix = platform_dir()
    assert f"binaries/{plat}/{ident}{suffix}" in names
    sources = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert sources and all(f"sources/{s}" in names for s in sources)
    assert {"sources/tc_fmi2.h", "sources/tc_fmu_vars.h", "resources/scenario.toml"} <= set(names)
    by = {v.name: v for v in md.modelVariables}
    assert [v.name for v in md.modelVariables if v.causality == "input"] == list(INPUTS)
    assert [v.name for v in md.modelVariables if v.causality == "output"] == list(STATES)
    assert (by["Mh"].unit, by["Fl"].unit, by["psi"].unit, by["q_dot"].unit) == (
        "N.m",
        "N",
        "rad",
        "m/s",
    )
    for f in fields(CraneParams):  # every Table 1 value is a parameter with its start value
        v = by[f.name]
        assert v.causality == "parameter" and v.description.startswith("Table 1:")
        assert float(v.start) == getattr(CraneParams(), f.name)
    assert by["wind_on"].start in ("false", False) and by["faults_on"].start in ("false", False)
    assert float(by["h"].start) == 1e-3


def test_simulates_in_fmpy_and_holds_the_equilibrium(fmu, scn):
    fmpy = require_fmpy()
    res = fmpy.simulate_fmu(str(fmu), stop_time=2.0, output_interval=1e-3)
    x0 = scn.resolved_x0()
    assert res["time"][-1] == pytest.approx(2.0)
    X = np.column_stack([res[n] for n in STATES])
    err = np.max(np.abs(X - x0))
    assert err <= 1e-12, f"holding inputs: the crane moved by {err:.3e} from x(0)"


def test_calculated_parameters_equal_python(slave, scn):
    slave.start()
    model = CraneModel(params=scn.plant, options=scn.model_options)
    x0 = scn.resolved_x0()
    np.testing.assert_allclose(slave.get(STATES), x0, rtol=0, atol=0)
    hold = slave.get(["Mh_hold", "Fl_hold", "Fe_hold"])
    np.testing.assert_allclose(hold, holding_inputs(model, x0), rtol=1e-13)
    np.testing.assert_allclose(slave.get(INPUTS), hold, rtol=1e-15)  # input starts: holding


def test_input_step_matches_telecrane_rk4(slave, scn):
    slave.start()
    model = CraneModel(params=scn.plant, options=scn.model_options)
    hold = holding_inputs(model, scn.resolved_x0())

    def u(t):
        return hold * (np.array([1.05, 1.02, 0.97]) if t >= 0.1 else 1.0)

    ref = _python_run(
        model, WindPulse.none(), ActuatorFaults.none(), scn.resolved_x0(), u, 1e-3, 1500
    )
    got = _fmu_run(slave, u, 1e-3, 1500)
    assert np.max(np.abs(ref[-1] - ref[0])) > 1e-3, "the step should move the crane"
    err = max_rel(got, ref)
    assert err <= 1e-9, f"plant FMU vs rk4_step_nb: largest relative difference {err:.3e}"


def test_parameters_disturbances_and_substeps_match_python(slave):
    """Changed Table 1 values and readings, wind and faults on (windows shifted into the run),
    communication step 10 ms with h = 1 ms inside, explicit initial state."""
    params = replace(CraneParams(), mp=450.0, Jh=15000.0, psi0=0.6)
    options = ModelOptions(spring_ref="nominal", luff_input="geometric", wind_map="geometric")
    model = CraneModel(params=params, options=options)
    wind = WindPulse(t_on=0.2, t_off=0.45, scale=3.0)
    faults = ActuatorFaults(
        t_on=(0.3, 0.25, 0.35),
        t_off=(1e9, 0.5, 1e9),
        delta=(1e-2, 1e-2, 1e-2),
        luff_fault_mode="efficiency80",
    )
    x0 = initial_state(params) + np.array([0.01, 0.02, -0.01, 0.05, 0.03, 0, 0.1, 0, 0, -0.1])
    reals = {f.name: getattr(params, f.name) for f in fields(CraneParams)}
    reals |= {f"x0_{n}": v for n, v in zip(STATES, x0)}
    reals |= {"wind_t_on": 0.2, "wind_t_off": 0.45, "wind_scale": 3.0}
    for i, ax in enumerate(("phi", "psi", "q")):
        reals |= {
            f"fault_t_on_{ax}": faults.t_on[i],
            f"fault_t_off_{ax}": faults.t_off[i],
            f"fault_delta_{ax}": faults.delta[i],
        }
    bools = {
        "equilibrium_start": False,
        "spring_ref_nominal": True,
        "wind_on": True,
        "luff_input_geometric": True,
        "wind_map_geometric": True,
        "faults_on": True,
        "fault_efficiency80": True,
    }
    slave.start(reals, bools)
    hold = holding_inputs(model, x0)

    def u(t):
        return hold * np.array([1.0, 1.01, 1.0])

    ref = _python_run(model, wind, faults, x0, u, 1e-2, 80, substeps=10)
    got = _fmu_run(slave, u, 1e-2, 80)
    err = max_rel(got, ref)
    assert err <= 1e-9, f"plant FMU vs rk4_step_nb: largest relative difference {err:.3e}"


def test_fmu_state_round_trip(slave, scn):
    slave.start()
    hold = slave.get(["Mh_hold", "Fl_hold", "Fe_hold"])
    slave.set(INPUTS, hold * 1.03)
    for k in range(100):
        slave.fmu.doStep(k * 1e-3, 1e-3)
    state = slave.fmu.getFMUstate()
    blob = slave.fmu.serializeFMUstate(state)
    for k in range(100, 200):
        slave.fmu.doStep(k * 1e-3, 1e-3)
    first = slave.get(STATES)
    restored = slave.fmu.deSerializeFMUstate(blob)
    slave.fmu.setFMUstate(restored)
    for k in range(100, 200):
        slave.fmu.doStep(k * 1e-3, 1e-3)
    np.testing.assert_array_equal(slave.get(STATES), first)
    slave.fmu.freeFMUstate(state)
    slave.fmu.freeFMUstate(restored)


def test_two_instances_in_one_process_are_independent(fmu, scn):
    a, b = Slave(fmu, "a"), Slave(fmu, "b")
    a.start()
    b.start({"mp": 350.0})
    hold = ["Mh_hold", "Fl_hold", "Fe_hold"]
    a.set(INPUTS, a.get(hold) * 1.03)
    b.set(INPUTS, b.get(hold))  # the input start values are the holding inputs of mp = 300 kg
    for k in range(200):  # interleaved steps: a moves, b (own parameters) holds its equilibrium
        a.fmu.doStep(k * 1e-3, 1e-3)
        b.fmu.doStep(k * 1e-3, 1e-3)
    xb = b.get(STATES)
    np.testing.assert_array_equal(xb, initial_state(replace(CraneParams(), mp=350.0)))
    assert np.max(np.abs(a.get(STATES) - scn.resolved_x0())) > 1e-4
    a.close()
    b.close()


def test_bad_parameter_and_misuse_are_refused_with_a_message(fmu):
    require_fmpy()
    from fmpy.fmi1 import FMICallException

    s = Slave(fmu)
    with pytest.raises(FMICallException):
        s.start({"mp": -1.0})
    assert any("parameter mp: expected a value > 0" in m for m in s.log), s.log
    s.fmu.freeInstance()
    s = Slave(fmu)
    s.start()
    with pytest.raises(FMICallException):
        s.set(["mp"], [400.0])  # fixed after initialization
    assert any("set them before fmi2ExitInitializationMode" in m for m in s.log), s.log
    with pytest.raises(FMICallException):
        s.set(["phi"], [1.0])  # an output
    with pytest.raises(FMICallException):
        s.fmu.doStep(0.5, 1e-3)  # not the current communication point
    assert any("expected the communication point 0" in m for m in s.log), s.log
    s.fmu.doStep(0.0, 1e-3)  # the instance is still usable after refused calls
    s.close()


def test_source_fmu_builds_on_its_own(fmu, tmp_path):
    """The sources inside the FMU compile alone (strict C99) into a binary that fmpy runs to
    the same trajectory as the shipped one."""
    fmpy = require_fmpy()
    from telecrane.export.build import STRICT_FLAGS, build_shared

    d = tmp_path / "unzipped"
    zipfile.ZipFile(fmu).extractall(d)
    md = fmpy.read_model_description(str(d))
    ident = md.coSimulation.modelIdentifier
    listed = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    plat, suffix = platform_dir()
    lib = d / "binaries" / plat / f"{ident}{suffix}"
    lib.unlink()
    build_shared([d / "sources" / f for f in listed], lib, flags=STRICT_FLAGS)
    signal = [("time", float), ("Mh", float), ("Fl", float), ("Fe", float)]
    inputs = np.array([(0.0, 300.0, 2.25e5, 8000.0)], dtype=signal)
    kw = {"stop_time": 0.5, "output_interval": 1e-3, "input": inputs}
    own = fmpy.simulate_fmu(str(d), **kw)
    shipped = fmpy.simulate_fmu(str(fmu), **kw)
    assert abs(own["q"][-1] - own["q"][0]) > 1e-4, "the inputs should move the crane"
    for n in STATES:
        np.testing.assert_array_equal(own[n], shipped[n])


def test_fmi2_declarations_are_compatible_with_the_standard_headers(tmp_path):
    """tc_fmi2.h is written from the standard; compiled after the standard's own headers (as
    fmpy ships them) every prototype must agree, or the compiler stops with conflicting types."""
    import subprocess
    from pathlib import Path

    from telecrane.export.build import STRICT_FLAGS, c_compiler, csrc_dir

    from .c_helpers import require_cc

    require_cc()
    fmpy = require_fmpy()
    std = Path(fmpy.__file__).parent / "c-code"
    if not (std / "fmi2Functions.h").exists():
        pytest.skip(f"fmpy ships no FMI 2.0 headers in {std}")
    tu = tmp_path / "check.c"
    tu.write_text('#include "fmi2Functions.h"\n#include "tc_fmi2.h"\n')
    cmd = [*c_compiler().split(), *STRICT_FLAGS, "-c", str(tu), f"-I{std}", f"-I{csrc_dir()}",
           "-o", str(tmp_path / "check.o")]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
