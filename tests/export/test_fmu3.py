"""FMI 3.0 co-simulation FMUs (``build_fmu(..., fmi_version=3)``) against the FMI 2.0 ones.

The two versions share the variable table and every C source but the FMI layer
(``csrc/fmi3_cs.c`` instead of ``fmi2_cs.c``), so fmpy must accept the FMI 3.0 archives and
their trajectories must equal the FMI 2.0 FMUs' to 1e-12 (measured: bit for bit).
"""

from __future__ import annotations

import subprocess
import zipfile

import numpy as np
import pytest

from telecrane.scenario import paper_scenario

from .c_helpers import require_cc
from .fmu_helpers import STATES, build, max_rel, require_fmpy


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("fmu3")


@pytest.fixture(scope="module")
def scn():
    return paper_scenario(alpha=0.9, disturbance="wind+faults", t_end=2.0)


@pytest.mark.parametrize("what", ["plant", "controller", "closed-loop"])
def test_fmi3_fmus_validate_and_are_source_fmus(folder, scn, what):
    fmpy = require_fmpy()
    from fmpy.validation import validate_fmu

    from telecrane.export.fmu import platform_dir

    fmu = build(scn, what, folder, fmi_version=3)
    assert validate_fmu(str(fmu)) == []
    md = fmpy.read_model_description(str(fmu))
    assert md.fmiVersion == "3.0"
    assert [v.name for v in md.modelVariables if v.causality == "independent"] == ["time"]
    vrs = [v.valueReference for v in md.modelVariables]
    assert len(set(vrs)) == len(vrs), "FMI 3.0 value references must be unique"
    names = zipfile.ZipFile(fmu).namelist()
    plat, suffix = platform_dir(3)
    ident = md.coSimulation.modelIdentifier
    assert f"binaries/{plat}/{ident}{suffix}" in names
    listed = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    assert "fmi3_cs.c" in listed and "fmi2_cs.c" not in listed
    assert {f"sources/{f}" for f in listed} <= set(names)


def _both(folder, scn, what, **kw):
    fmpy = require_fmpy()
    out = []
    for version in (2, 3):
        out.append(fmpy.simulate_fmu(str(build(scn, what, folder, version)), **kw))
    return out


def test_fmi3_plant_input_step_equals_fmi2(folder, scn):
    fmpy = require_fmpy()
    md = fmpy.read_model_description(str(build(scn, "plant", folder)))
    hold = {v.name: float(v.start) for v in md.modelVariables if v.causality == "input"}
    start = {"Mh": 1.01 * hold["Mh"], "Fl": 1.02 * hold["Fl"], "wind_on": True, "h": 5e-4}
    r2, r3 = _both(folder, scn, "plant", stop_time=1.5, output_interval=1e-3, start_values=start)
    assert len(r3) == len(r2) == 1501
    assert abs(r3["psi"][-1] - r3["psi"][0]) > 1e-4, "the input step should move the boom"
    err = max(max_rel(r3[n], r2[n]) for n in STATES)
    print(f"FMI 3.0 vs FMI 2.0 plant, 1.5 s input step: largest relative difference {err:.1e}")
    assert err <= 1e-12


def test_fmi3_closed_loop_equals_fmi2(folder, scn):
    r2, r3 = _both(folder, scn, "closed-loop", stop_time=2.0, output_interval=0.1)
    err = max(max_rel(r3[n], r2[n]) for n in (*STATES, "Mh", "Fl", "Fe"))
    print(f"FMI 3.0 vs FMI 2.0 closed loop (NFOC 0.9, wind + faults), 2 s: {err:.1e}")
    assert err <= 1e-12


def _slave(fmu, log: list[str]):
    fmpy = require_fmpy()
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    md = fmpy.read_model_description(str(fmu))
    s = FMU3Slave(
        guid=md.guid,
        unzipDirectory=extract(str(fmu), str(fmu.parent / f"x{len(log)}{fmu.stem}")),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="inst",
    )
    s.instantiate(logMessage=lambda env, status, cat, msg: log.append(msg.decode()))
    return s, {v.name: v.valueReference for v in md.modelVariables}


def test_fmi3_state_round_trip_time_and_refusals(folder, scn):
    require_fmpy()
    from fmpy.fmi1 import FMICallException

    log: list[str] = []
    s, vr = _slave(build(scn, "plant", folder, 3), log)
    s.enterInitializationMode(startTime=0.0)
    hold = s.getFloat64([vr["Mh_hold"], vr["Fl_hold"], vr["Fe_hold"]])
    s.exitInitializationMode()
    s.setFloat64([vr["Mh"], vr["Fl"], vr["Fe"]], [1.03 * v for v in hold])
    for k in range(50):
        s.doStep(k * 1e-3, 1e-3)
    state = s.getFMUState()
    blob = s.serializeFMUState(state)
    for k in range(50, 100):
        s.doStep(k * 1e-3, 1e-3)
    first = s.getFloat64([vr[n] for n in STATES])
    assert s.getFloat64([vr["time"]]) == pytest.approx([0.1], abs=1e-15)
    s.setFMUState(s.deserializeFMUState(blob))
    for k in range(50, 100):
        s.doStep(k * 1e-3, 1e-3)
    np.testing.assert_array_equal(s.getFloat64([vr[n] for n in STATES]), first)
    with pytest.raises(FMICallException):
        s.setFloat64([vr["mp"]], [400.0])  # fixed after initialization
    assert any("set them before fmi3ExitInitializationMode" in m for m in log), log
    with pytest.raises(FMICallException):
        s.fmi3EnterEventMode(s.component)  # no event mode
    assert any("fmi3EnterEventMode (hasEventMode=false): not provided" in m for m in log), log
    s.terminate()
    s.freeInstance()


def test_fmi3_bad_parameter_is_refused_with_a_message(folder, scn):
    require_fmpy()
    from fmpy.fmi1 import FMICallException

    log: list[str] = []
    s, vr = _slave(build(scn, "plant", folder, 3), log)
    s.enterInitializationMode(startTime=0.0)
    s.setFloat64([vr["mp"]], [-1.0])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert any("parameter mp: expected a value > 0" in m for m in log), log
    s.freeInstance()


def test_fmi3_declarations_are_compatible_with_the_standard_headers(tmp_path):
    """tc_fmi3.h is written from the standard; after the standard's own headers (as fmpy ships
    them) every declaration must agree, or the compiler stops with conflicting types."""
    require_cc()
    fmpy = require_fmpy()
    from pathlib import Path

    from telecrane.export.build import STRICT_FLAGS, c_compiler, csrc_dir

    std = Path(fmpy.__file__).parent / "c-code"
    if not (std / "fmi3Functions.h").exists():
        pytest.skip(f"fmpy ships no FMI 3.0 headers in {std}")
    tu = tmp_path / "check.c"
    tu.write_text('#include "fmi3Functions.h"\n#include "tc_fmi3.h"\n')
    cmd = [*c_compiler().split(), *STRICT_FLAGS, "-c", str(tu), f"-I{std}", f"-I{csrc_dir()}",
           "-o", str(tmp_path / "check.o")]  # fmt: skip
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr


def test_fmi3_source_fmu_builds_on_its_own(folder, scn, tmp_path):
    """The files sources/buildDescription.xml lists compile alone (strict C99) into a binary
    that fmpy runs to the trajectory of the shipped one."""
    fmpy = require_fmpy()
    from telecrane.export.build import STRICT_FLAGS, build_shared
    from telecrane.export.fmu import platform_dir

    fmu = build(scn, "plant", folder, 3)
    d = tmp_path / "unzipped"
    zipfile.ZipFile(fmu).extractall(d)
    md = fmpy.read_model_description(str(d))
    listed = md.buildConfigurations[0].sourceFileSets[0].sourceFiles
    plat, suffix = platform_dir(3)
    lib = d / "binaries" / plat / f"{md.coSimulation.modelIdentifier}{suffix}"
    lib.unlink()
    build_shared([d / "sources" / f for f in listed], lib, flags=STRICT_FLAGS)
    signal = [("time", float), ("Mh", float), ("Fl", float), ("Fe", float)]
    kw = {
        "stop_time": 0.5,
        "output_interval": 1e-3,
        "input": np.array([(0.0, 300.0, 2.25e5, 8000.0)], dtype=signal),
    }
    own, shipped = fmpy.simulate_fmu(str(d), **kw), fmpy.simulate_fmu(str(fmu), **kw)
    assert abs(own["q"][-1] - own["q"][0]) > 1e-4, "the inputs should move the crane"
    for n in STATES:
        np.testing.assert_array_equal(own[n], shipped[n])
