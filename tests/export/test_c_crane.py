"""The crane model and plant in C (``csrc/tc_crane.c``, ``tc_plant.c``) against numba, 1e-12."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from telecrane.crane import CraneModel, ModelOptions
from telecrane.crane import kernels as K
from telecrane.disturbances import ActuatorFaults, WindPulse, fault_force_nb, wind_force_nb
from telecrane.export.build import STRICT_FLAGS, plant_sources
from telecrane.simulation import plant as P

from .c_helpers import load_crane, ptr, require_cc

OPTIONS = [
    ModelOptions(),
    ModelOptions(b2_corrected=False),
    ModelOptions(spring_ref="nominal"),
    ModelOptions(luff_input="geometric", wind_map="geometric"),
]
RTOL = 1e-12


def _states(n: int, seed: int) -> np.ndarray:
    """Random states over the operating range (as tests/crane/conftest.py, and wider rates)."""
    rng = np.random.default_rng(seed)
    lo = np.array([-5.0, 0.1, 0.1, 0.5, -0.6, -2, -2, -2, -2, -2])
    hi = np.array([25.0, 1.35, 2.5, 8.0, 0.6, 2, 2, 2, 2, 2])
    return lo + (hi - lo) * rng.random((n, 10))


def _close(name: str, got: np.ndarray, ref: np.ndarray) -> None:
    """|got - ref| <= RTOL * max(|ref|_inf, 1e-300) over the whole array."""
    scale = max(float(np.max(np.abs(ref))), 1e-300)
    err = float(np.max(np.abs(np.asarray(got) - ref))) / scale
    assert err <= RTOL, f"{name}: largest relative difference {err:.3e} > {RTOL:g}"


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    require_cc()
    return load_crane(tmp_path_factory.mktemp("crane"))


@pytest.mark.parametrize("float_build", [False, True], ids=["double", "float"])
def test_crane_compiles_strict(tmp_path, float_build):
    cc = require_cc()
    extra = ["-DTC_FLOAT", "-Wdouble-promotion"] if float_build else []
    for src in [p for p in plant_sources() if p.suffix == ".c"]:
        cmd = [cc, *STRICT_FLAGS, *extra, "-c", str(src), "-o", str(tmp_path / "c.o")]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("opts", OPTIONS, ids=lambda o: f"{o}")
def test_crane_c_matches_numba(lib, opts):
    model = CraneModel(options=opts)
    p = model.packed
    assert p.shape == (K.N_PACKED,)
    rng = np.random.default_rng(7)
    outs = {
        "M": (np.empty((5, 5)), np.empty((5, 5))),
        "b": (np.empty(5), np.empty(5)),
        "G": (np.empty(5), np.empty(5)),
        "F": (np.empty(5), np.empty(5)),
        "Q": (np.empty(5), np.empty(5)),
        "dx": (np.empty(10), np.empty(10)),
        "Meq": (np.empty((3, 3)), np.empty((3, 3))),
        "Lnom": (np.empty(3), np.empty(3)),
        "Jua": (np.empty(3), np.empty(3)),
        "weq": (np.empty(3), np.empty(3)),
    }
    c = {k: v[0] for k, v in outs.items()}
    n = {k: v[1] for k, v in outs.items()}
    for x in _states(100, seed=11):
        q, dq = x[:5].copy(), x[5:].copy()
        u = rng.normal(size=3) * [3e4, 2e5, 1e4]
        wind = rng.normal(size=3) * [500.0, 500.0, 100.0]
        fault = rng.normal(size=3) * [10.0, 100.0, 10.0]
        K.mass_matrix_nb(p, q, n["M"])
        lib.tc_crane_mass_matrix(ptr(p), ptr(q), ptr(c["M"]))
        K.terms_nb(p, q, dq, n["b"], n["G"], n["F"])
        lib.tc_crane_terms(ptr(p), ptr(q), ptr(dq), ptr(c["b"]), ptr(c["G"]), ptr(c["F"]))
        K.generalized_force_nb(p, q, dq, u, wind, fault, n["Q"])
        lib.tc_crane_generalized_force(
            ptr(p), ptr(q), ptr(dq), ptr(u), ptr(wind), ptr(fault), ptr(c["Q"])
        )
        K.rhs_nb(p, x, n["Q"], n["dx"])
        lib.tc_crane_rhs(ptr(p), ptr(x), ptr(n["Q"]), ptr(c["dx"]))
        K.reduced_nb(p, q, dq, n["Meq"], n["Lnom"], n["Jua"])
        lib.tc_crane_reduced(ptr(p), ptr(q), ptr(dq), ptr(c["Meq"]), ptr(c["Lnom"]), ptr(c["Jua"]))
        K.weq_nb(p, q, wind, n["weq"])
        lib.tc_crane_weq(ptr(p), ptr(q), ptr(wind), ptr(c["weq"]))
        for key in outs:
            _close(key, c[key], n[key])


FAULTS = [
    ActuatorFaults(),
    ActuatorFaults(luff_fault_mode="efficiency80"),
    ActuatorFaults(luff_fault_mode="efficiency80", luff_input="geometric"),
]


@pytest.mark.parametrize("faults", FAULTS, ids=["literal", "eff80", "eff80-geo"])
def test_plant_c_matches_numba(lib, faults):
    opts = ModelOptions(luff_input=faults.luff_input, wind_map="geometric")
    model = CraneModel(options=opts)
    faults = faults.for_model(model)
    p, pw, pf = model.packed, WindPulse().packed, faults.packed
    rng = np.random.default_rng(5)
    out_c, out_n = np.empty(3), np.empty(3)
    dx_c, dx_n = np.empty(10), np.empty(10)
    work = P.work_array()
    for x in _states(40, seed=3):
        t = float(rng.uniform(0.0, 45.0))
        u = rng.normal(size=3) * [3e4, 2e5, 1e4]
        q, dq = x[:5].copy(), x[5:].copy()
        for tt in (t, 20.0, 25.0, 30.0):  # window edges included
            wind_force_nb(pw, tt, out_n)
            lib.tc_wind_force(ptr(pw), tt, ptr(out_c))
            _close("wind", out_c, out_n)
            fault_force_nb(pf, tt, q, dq, u, out_n)
            lib.tc_fault_force(ptr(pf), tt, ptr(q), ptr(dq), ptr(u), ptr(out_c))
            _close("fault", out_c, out_n)
        P.plant_f_nb(p, pw, pf, t, x, u, np.empty(3), np.empty(3), np.empty(5), dx_n)
        lib.tc_plant_f(ptr(p), ptr(pw), ptr(pf), t, ptr(x), ptr(u), ptr(dx_c))
        _close("plant_f", dx_c, dx_n)
        xc, xn = x.copy(), x.copy()
        for _ in range(5):
            P.rk4_step_nb(p, pw, pf, t, xn, u, 1e-3, work)
            lib.tc_plant_rk4_step(ptr(p), ptr(pw), ptr(pf), t, ptr(xc), ptr(u), 1e-3)
        _close("rk4", xc, xn)
