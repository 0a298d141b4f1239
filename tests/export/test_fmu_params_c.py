"""``csrc/tc_fmu_params.c`` (FMU parameters -> packed vectors) against the Python that it twins.

CraneModel.packed, WindPulse.packed, ActuatorFaults.for_model(model).packed, the static
deformations, the initial state, the holding inputs and the CraneParams validation, for the
paper's values and for changed ones, through ctypes on the C compiled alone.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import fields, replace

import numpy as np
import pytest

from telecrane.crane import CraneModel, CraneParams, ModelOptions
from telecrane.crane.operating_point import holding_inputs, initial_state, static_deformations
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.export.build import build_shared, crane_sources, csrc_dir

from .c_helpers import ptr, require_cc

IP = ctypes.POINTER(ctypes.c_int)

PARAMS = [
    CraneParams(),
    CraneParams(mp=612.5, psi0=0.41, q0=1.7, s0=6.2, kp=31000.0, eta=0.9, gamma=0.9, lam=0.1),
]
OPTIONS = [
    ModelOptions(),
    ModelOptions(b2_corrected=False, spring_ref="nominal"),
    ModelOptions(luff_input="geometric", wind_map="geometric"),
]


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    require_cc()
    srcs = [*crane_sources(), csrc_dir() / "tc_fmu_params.c"]
    so = build_shared(srcs, tmp_path_factory.mktemp("params") / "libtc_fmu_params.so")
    lib = ctypes.CDLL(str(so))
    lib.tc_fmu_check_crane.restype = ctypes.c_int
    lib.tc_fmu_check_disturbances.restype = ctypes.c_int
    return lib


def _crane(p: CraneParams) -> np.ndarray:
    return np.array([getattr(p, f.name) for f in fields(CraneParams)], dtype=float)


def _opts(o: ModelOptions) -> np.ndarray:
    flags = [
        o.b2_corrected,
        o.spring_ref == "nominal",
        o.luff_input == "geometric",
        o.wind_map == "geometric",
    ]
    return np.array(flags, dtype=np.intc)


def _wind(w: WindPulse) -> np.ndarray:
    return np.array([w.qw, *w.A, *w.k, *w.c, *w.n, *w.chi, w.t_on, w.t_off, w.scale])


def _fault(f: ActuatorFaults) -> np.ndarray:
    return np.array([*f.delta, *f.rate, *f.t_on, *f.t_off, f.luff_loss, *f.phi1_coef, *f.phi3_coef])


@pytest.mark.parametrize("params", PARAMS, ids=["table1", "changed"])
@pytest.mark.parametrize("options", OPTIONS, ids=["default", "printed-nominal", "geometric"])
def test_pack_crane_equals_crane_model_packed(lib, params, options):
    cr, op = _crane(params), _opts(options)
    p = np.zeros(33)
    lib.tc_fmu_pack_crane(ptr(cr), op.ctypes.data_as(IP), ptr(p))
    ref = CraneModel(params=params, options=options).packed
    assert p.shape == ref.shape
    err = np.max(np.abs(p - ref) / (1 + np.abs(ref)))
    assert err <= 1e-15, f"packed vector: largest difference {err:.3e} at {np.argmax(p != ref)}"


@pytest.mark.parametrize("params", PARAMS, ids=["table1", "changed"])
def test_initial_state_deformations_and_holding_inputs(lib, params):
    cr = _crane(params)
    x0 = np.zeros(10)
    lib.tc_fmu_initial_state(ptr(cr), ptr(x0))
    np.testing.assert_allclose(x0, initial_state(params), rtol=1e-15, atol=0)
    qb, sb = ctypes.c_double(), ctypes.c_double()
    lib.tc_fmu_static_deformations(ptr(cr), ctypes.byref(qb), ctypes.byref(sb))
    assert (qb.value, sb.value) == pytest.approx(static_deformations(params), rel=1e-15)
    for options in OPTIONS:
        model = CraneModel(params=params, options=options)
        p = model.packed
        u = np.zeros(3)
        lib.tc_fmu_holding_inputs(ptr(p), ptr(x0), ptr(u))
        np.testing.assert_allclose(u, holding_inputs(model, x0), rtol=1e-13, atol=0)


def test_pack_wind_equals_windpulse_packed(lib):
    for w in (
        WindPulse(),
        WindPulse(qw=310.0, A=(4.0, 2.0, 0.5), t_on=1.5, t_off=2.25, scale=-0.7),
    ):
        pw = np.zeros(5)
        lib.tc_fmu_pack_wind(ptr(_wind(w)), 1, ptr(pw))
        np.testing.assert_allclose(pw, w.packed, rtol=1e-15, atol=0)
        lib.tc_fmu_pack_wind(ptr(_wind(w)), 0, ptr(pw))
        assert np.all(pw[:3] == 0.0), "wind off: expected zero amplitudes"


@pytest.mark.parametrize("options", OPTIONS, ids=["default", "printed-nominal", "geometric"])
def test_pack_faults_equals_for_model_packed(lib, options):
    params = PARAMS[1]
    model = CraneModel(params=params, options=options)
    cases = [
        ActuatorFaults(),
        ActuatorFaults(
            delta=(1e-4, 2e-4, 3e-4),
            rate=(2.0, 0.5, 3.0),
            t_on=(0.1, 0.2, 0.3),
            t_off=(0.4, math.inf, 0.9),
            luff_loss=0.6,
            luff_fault_mode="efficiency80",
            phi1_coef=(1.0, 2.0, 3.0),
            phi3_coef=(4.0, 5.0, 6.0),
        ),
    ]
    for f in cases:
        pf = np.zeros(24)
        eff = int(f.luff_fault_mode == "efficiency80")
        lib.tc_fmu_pack_faults(
            ptr(_fault(f)), eff, 1, ptr(_crane(params)), _opts(options).ctypes.data_as(IP), ptr(pf)
        )
        np.testing.assert_allclose(pf, f.for_model(model).packed, rtol=1e-15, atol=0)
    off = np.zeros(24)
    lib.tc_fmu_pack_faults(
        ptr(_fault(cases[1])),
        0,
        0,
        ptr(_crane(params)),
        _opts(options).ctypes.data_as(IP),
        ptr(off),
    )
    none = ActuatorFaults.none().packed
    assert np.all(off[:3] == none[:3]) and off[12] == none[12] == 0.0


def _check(lib, cr) -> str:
    buf = ctypes.create_string_buffer(512)
    rc = lib.tc_fmu_check_crane(ptr(cr), buf, 512)
    return buf.value.decode() if rc else ""


@pytest.mark.parametrize(
    ("name", "value", "words"),
    [
        ("mp", 0.0, "expected a value > 0"),
        ("bp", -1.0, "damping coefficient >= 0"),
        ("eta", 1.5, "efficiency in (0, 1]"),
        ("psi0", 30.0, "radians, not degrees"),
        ("lam", 1.0, "0 <= lam < gamma"),
        ("Jh", math.nan, "a finite number"),
        ("q0", -6.0, "q0 > -lb/2"),
    ],
)
def test_check_crane_matches_craneparams_constraints(lib, name, value, words):
    assert _check(lib, _crane(CraneParams())) == ""
    with pytest.raises(ValueError):
        replace(CraneParams(), **{name: value})  # Python refuses it too
    cr = _crane(CraneParams())
    cr[[f.name for f in fields(CraneParams)].index(name)] = value
    msg = _check(lib, cr)
    assert name in msg and words in msg, msg


def test_check_disturbances(lib):
    buf = ctypes.create_string_buffer(512)
    w, f = _wind(WindPulse()), _fault(ActuatorFaults())
    assert lib.tc_fmu_check_disturbances(ptr(w), ptr(f), buf, 512) == 0
    bad = f.copy()
    bad[3] = 0.0  # rate of fault 1
    assert lib.tc_fmu_check_disturbances(ptr(w), ptr(bad), buf, 512) == 1
    assert "rate > 0" in buf.value.decode()
    bad = w.copy()
    bad[16], bad[17] = 5.0, 4.0  # t_on > t_off
    assert lib.tc_fmu_check_disturbances(ptr(bad), ptr(f), buf, 512) == 1
    assert "wind_t_on <= wind_t_off" in buf.value.decode()
