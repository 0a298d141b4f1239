"""Wind (62), faults (8) and parameter uncertainty (Section 4.3) against hand values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane.crane import CraneModel, CraneParams, ModelOptions
from telecrane.crane import operating_point as sc
from telecrane.disturbances import (
    PAPER_UNCERTAINTY_CASES,
    ActuatorFaults,
    ParameterUncertainty,
    WindPulse,
    fault_force_nb,
    wind_force_nb,
)
from telecrane.errors import ConfigError


def test_wind_amplitudes_hand_values():
    # w_i = A k c n chi qw: 4.5*0.4*0.73*1*0.95*250, 2.5*0.3*0.6*1.1*0.8*250, 0.25*0.25*0.3*1.05*250
    np.testing.assert_allclose(WindPulse().amplitudes, [312.075, 99.0, 4.921875], rtol=1e-14)


@pytest.mark.parametrize(
    ("t", "on"), [(0.0, False), (19.999, False), (20.0, True), (24.999, True), (25.0, False)]
)
def test_wind_window_numpy_and_kernel(t, on):
    w = WindPulse()
    expect = w.amplitudes if on else np.zeros(3)
    np.testing.assert_array_equal(w.forces(t), expect)
    out = np.full(3, np.nan)
    wind_force_nb(w.packed, t, out)
    np.testing.assert_array_equal(out, expect)


def test_absent_wind_is_zero_packed():
    out = np.full(3, np.nan)
    wind_force_nb(WindPulse.none().packed, 22.0, out)
    assert np.all(out == 0.0)


def test_wind_generalised_forces_printed_map():
    model = CraneModel()
    q = sc.initial_state(model.params)[:5]
    wB, wC, wp = WindPulse().amplitudes
    psi, s = q[1], q[3]
    Q = model.generalized_force(q, np.zeros(5), np.zeros(3), wind=[wB, wC, wp])
    np.testing.assert_allclose(
        Q, [0, -wB * math.sin(psi), wC * math.cos(psi), 0, wp * s], rtol=1e-14
    )
    # Weq of eq. (14) closed form (spec 1.5) at theta = 0: C = cos(psi), S = -sin(psi)
    p = model.params
    L = 0.5 * (p.lt + p.lb) + q[2]
    S, C = math.sin(-psi), math.cos(-psi)
    weq = [0, -wB * math.sin(psi) - (p.k * C + L * S) * wp, wC * math.cos(psi) - C * wp]
    np.testing.assert_allclose(model.weq(q, [wB, wC, wp]), weq, rtol=1e-13)


def test_fault_onsets_and_windows():
    f = ActuatorFaults()
    np.testing.assert_array_equal(f.beta(24.9), [0, 0, 0])
    np.testing.assert_allclose(f.beta(26.0), [0, 1 - math.exp(-1.0), 0], rtol=1e-15)
    np.testing.assert_allclose(f.beta(30.0), [0, 1 - math.exp(-5.0), 0], rtol=1e-15)
    np.testing.assert_allclose(f.beta(30.5), [1 - math.exp(-0.5), 0, 0], rtol=1e-15)
    np.testing.assert_allclose(
        f.beta(34.0), [1 - math.exp(-4.0), 0, 1 - math.exp(-2.0)], rtol=1e-15
    )
    assert f.beta(1e6)[0] == 1.0 and f.beta(1e6)[1] == 0.0


def test_fault_forces_hand_values():
    f = ActuatorFaults()
    q = np.array([0.7, 0.6, 1.2, 4.0, 0.1])
    dq = np.array([0.3, 0.1, -0.2, 0.5, 0.0])
    u = np.array([300.0, 2.0e5, 8.0e3])
    t = 33.0
    b1, b3 = 1 - math.exp(-3.0), 1 - math.exp(-1.0)
    phi1 = 45 * math.sin(0.7) * 4 + 15 * math.cos(0.3) * 4 + 20 * math.cos(0.3) * 0.5
    phi3 = 50 * math.cos(1.2) * 4 + 30 * math.sin(-0.2) * 4 + 15 * math.cos(-0.2) * 0.5
    np.testing.assert_allclose(
        f.force(t, q, dq, u), [1.5e-5 * b1 * phi1, 0.0, 1.4e-5 * b3 * phi3], rtol=1e-13
    )
    # luffing fault inside its window: literal Delta2 beta2 (-0.8 Fl)
    b2 = 1 - math.exp(-2.0)
    assert f.force(27.0, q, dq, u)[1] == pytest.approx(1.2e-5 * b2 * (-0.8 * 2.0e5), rel=1e-14)
    eff = ActuatorFaults(luff_fault_mode="efficiency80")
    assert eff.force(27.0, q, dq, u)[1] == pytest.approx(
        -0.8 * b2 * 2.0e5 * math.cos(0.6), rel=1e-14
    )


def test_efficiency_fault_scales_the_luff_input_for_both_maps():
    q = np.array([0.0, 0.6, 1.0, 5.0, 0.0])
    dq = np.zeros(5)
    u = np.array([0.0, 2.0e5, 0.0])
    for luff in ("printed", "geometric"):
        model = CraneModel(options=ModelOptions(luff_input=luff))
        f = ActuatorFaults(luff_fault_mode="efficiency80").for_model(model)
        t = 30.0
        beta2 = 1 - math.exp(-5.0)
        Q_fault = model.generalized_force(q, dq, u, fault=f.force(t, q, dq, u))
        Q_scaled = model.generalized_force(q, dq, (1 - 0.8 * beta2) * u)
        np.testing.assert_allclose(Q_fault, Q_scaled, rtol=1e-13)
        out = np.empty(3)
        fault_force_nb(f.packed, t, q, dq, u, out)
        np.testing.assert_allclose(out, f.force(t, q, dq, u), rtol=1e-13)


def test_fault_validation():
    with pytest.raises(ConfigError, match="luff_fault_mode"):
        ActuatorFaults(luff_fault_mode="80%")
    with pytest.raises(ConfigError, match="t_on <= t_off"):
        ActuatorFaults(t_on=(30.0, 31.0, 32.0), t_off=(40.0, 30.0, 50.0))
    with pytest.raises(ConfigError, match="rate"):
        ActuatorFaults(rate=(1.0, 0.0, 1.0))
    with pytest.raises(ConfigError, match="t_on <= t_off"):
        WindPulse(t_on=25.0, t_off=20.0)


def test_parameter_uncertainty_cases_of_section_4_3():
    p = CraneParams()
    a, b = (c.apply(p) for c in PAPER_UNCERTAINTY_CASES)
    assert (a.mp, a.bp, a.bl, a.be) == pytest.approx((600.0, 96.0, 495.0, 162.0), rel=1e-14)
    assert (b.mp, b.bp, b.bl, b.be) == pytest.approx((150.0, 144.0, 360.0, 189.0), rel=1e-14)
    assert a.kp == p.kp and b.Jh == p.Jh
    with pytest.raises(ConfigError, match="valid names"):
        ParameterUncertainty({"payload": 0.1})
    with pytest.raises(ConfigError, match="mp"):
        ParameterUncertainty({"mp": -1.0}).apply(p)
    assert hash(PAPER_UNCERTAINTY_CASES[0]) == hash(
        ParameterUncertainty({"be": -0.1, "bl": 0.1, "bp": -0.2, "mp": 1.0})
    )


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"scale": math.inf}, "scale: expected a finite number"),
        ({"t_off": math.inf}, "t_off: expected a finite number"),
        ({"qw": 1e308, "A": (1e308, 1.0, 1.0)}, "overflow"),
    ],
)
def test_wind_with_infinite_or_overflowing_forces_is_refused(kw, match):
    with pytest.raises(ConfigError, match=match):
        WindPulse(**kw)
