"""Metrics on hand-made signals whose Mp, ts, ess and IAE are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from telecrane import metrics
from telecrane.results import SimulationResult

DEG = math.pi / 180.0


def _result(t, columns: dict, ref, u=None) -> SimulationResult:
    n = t.size
    x = np.zeros((n, 10))
    names = ("phi", "psi", "q", "s", "theta")
    for i, name in enumerate(names):
        if name in columns:
            x[:, i] = columns[name]
        else:
            x[:, i] = ref[i]
    return SimulationResult(
        t=t,
        x=x,
        u=np.zeros((n, 3)) if u is None else u,
        ref=np.asarray(ref, float),
        e=np.zeros((n, 3)),
        Lhat=np.zeros((n, 3)),
    )


def test_first_order_step_closed_forms():
    """y = y0 + dy (1 - exp(-t/tau)): Mp = 0, ts = tau ln 50, ess = |dy| e^{-T/tau},
    IAE = |dy| tau (1 - e^{-T/tau}) (trapezoid error O(h^2))."""
    h, T, tau = 1e-3, 10.0, 0.7
    t = np.arange(round(T / h) + 1) * h
    y0, yd = 30 * DEG, 60 * DEG
    y = y0 + (yd - y0) * (1 - np.exp(-t / tau))
    assert metrics.overshoot(y, yd) == 0.0
    ts = metrics.settling_time(t, y, yd, 0.02 * abs(yd - y0))
    assert abs(ts - tau * math.log(50.0)) <= h, (ts, tau * math.log(50.0))
    ess = metrics.steady_state_error(y, yd)
    assert ess == pytest.approx(abs(yd - y0) * math.exp(-T / tau), rel=1e-9)
    iae_exact = abs(yd - y0) * tau * (1 - math.exp(-T / tau))
    assert metrics.iae(t, y, yd) == pytest.approx(iae_exact, rel=1e-6)


def test_overshoot_is_relative_to_the_step_not_the_final_value():
    """A 30 -> 60 deg luff that peaks at 66 deg overshoots by 20 % of the step; python-control's
    step_info would say 10 % (it divides by the final value and ignores the start)."""
    t = np.linspace(0, 10, 1001)
    y = np.interp(t, [0, 4, 6, 10], [30, 66, 60, 60]) * DEG
    assert metrics.overshoot(y, 60 * DEG) == pytest.approx(20.0, rel=1e-12)
    control = pytest.importorskip("control")
    info = control.step_info(y, t, yfinal=60 * DEG)
    assert info["Overshoot"] == pytest.approx(10.0, rel=1e-9)


def test_metrics_agree_with_step_info_for_a_step_from_zero():
    """From y0 = 0 both definitions coincide: cross-check Mp and ts against python-control."""
    control = pytest.importorskip("control")
    t = np.linspace(0, 20, 4001)
    wn, zeta = 1.3, 0.3
    wd = wn * math.sqrt(1 - zeta**2)
    y = 2.0 * (
        1
        - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    )
    info = control.step_info(y, t, yfinal=2.0)
    mp = metrics.overshoot(y, 2.0)
    ts = metrics.settling_time(t, y, 2.0, 0.02 * 2.0)
    assert mp == pytest.approx(info["Overshoot"], rel=1e-12)
    assert ts == pytest.approx(info["SettlingTime"], rel=1e-12)
    # and the closed form of the second-order overshoot, exp(-pi zeta / sqrt(1 - zeta^2))
    mp_exact = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert mp == pytest.approx(mp_exact, rel=1e-4)


def test_downward_step_undershoot_counts_as_overshoot():
    """Hoisting s: 5 -> 3 m with a dip to 2.9 m: Mp = 0.1 / 2 = 5 %."""
    t = np.linspace(0, 10, 1001)
    s = np.interp(t, [0, 5, 7, 10], [5.0, 2.9, 3.0, 3.0])
    assert metrics.overshoot(s, 3.0) == pytest.approx(5.0, rel=1e-9)
    # an approach from above that never passes the target has no overshoot
    s2 = np.interp(t, [0, 5, 10], [5.0, 3.05, 3.0])
    assert metrics.overshoot(s2, 3.0) == 0.0


def test_settling_time_edge_cases():
    t = np.arange(11, dtype=float)
    assert metrics.settling_time(t, np.ones(11), 1.0, 0.1) == 0.0
    y = np.ones(11)
    y[-1] = 2.0
    assert metrics.settling_time(t, y, 1.0, 0.1) == math.inf
    y = np.ones(11)
    y[3] = 1.5  # last excursion at t = 3: settled from t = 4
    assert metrics.settling_time(t, y, 1.0, 0.1) == 4.0
    with pytest.raises(ValueError, match="band"):
        metrics.settling_time(t, y, 1.0, 0.0)
    with pytest.raises(ValueError, match="zero"):
        metrics.overshoot(np.ones(3), 1.0)


def test_output_metrics_frame_on_a_hand_made_run():
    """All four outputs at once; units and definitions come with the frame."""
    h = 1e-2
    t = np.arange(0, 30 + h / 2, h)
    psi = np.interp(t, [0, 5, 8, 30], [30, 63, 60, 60]) * DEG  # Mp = 10 %
    q = np.interp(t, [0, 10, 30], [0.7, 1.5, 1.5])  # no overshoot, reaches at 10 s
    s = np.interp(t, [0, 10, 30], [5.0, 3.0, 3.001])  # ess = 1e-3 m
    theta = np.interp(t, [0, 2, 4, 30], [0, 0.5, 0, 0]) * DEG  # peak 0.5 deg
    ref = [0.0, 60 * DEG, 1.5, 3.0, 0.0]
    res = _result(t, {"psi": psi, "q": q, "s": s, "theta": theta}, ref)
    frame = metrics.output_metrics(res)
    assert list(frame.index) == ["Mp", "ts", "ess", "IAE"]
    assert list(frame.columns) == ["psi", "q", "s", "theta"]
    assert frame.loc["Mp", "psi"] == pytest.approx(10.0, rel=1e-9)
    assert frame.loc["Mp", "q"] == 0.0
    assert frame.loc["Mp", "theta"] == pytest.approx(0.5, rel=1e-9)
    assert frame.loc["ess", "s"] == pytest.approx(1e-3, rel=1e-6)
    assert frame.loc["ess", "psi"] == pytest.approx(0.0, abs=1e-9)
    # q enters the band 0.02 * 0.8 m = 0.016 m before the target, at t = 10 (1 - 0.02) = 9.8 s
    assert abs(frame.loc["ts", "q"] - 9.8) <= h + 1e-12
    # theta: band = 2 % of its 0.5 deg peak; back inside at t = 4 - 0.04 s
    assert abs(frame.loc["ts", "theta"] - (4 - 0.04)) <= h + 1e-12
    # IAE of the swing triangle: area = 0.5 * 4 s * 0.5 deg = 1 deg s
    assert frame.loc["IAE", "theta"] == pytest.approx(1.0, rel=1e-9)
    assert frame.attrs["units"]["Mp"]["psi"] == "%"
    assert frame.attrs["units"]["ess"]["psi"] == "deg"
    assert frame.attrs["units"]["ess"]["q"] == "m"
    assert set(frame.attrs["definitions"]) == {"Mp", "ts", "ess", "IAE"}
    flat = metrics.summary(res)
    assert flat["Mp_psi"] == pytest.approx(10.0, rel=1e-9)
    assert flat["IAE_theta"] == frame.loc["IAE", "theta"]
    assert "chattering_Fl" in flat
    # one set of metric names: no lower-case alias of IAE
    assert not [k for k in flat if k.startswith("iae_")]
    assert set(flat) == set(metrics.summary(_result(t[:1], {}, ref)))  # diverged/short: NaNs


def test_input_metrics_and_chattering():
    """A square wave of amplitude A switching f times per second has total variation
    2 A f per second; a constant input has none; effort is the RMS departure from u(0)."""
    T, n = 2.0, 2001
    t = np.linspace(0, T, n)
    A, f = 3.0, 5.0  # 5 full periods per second: 10 switches of size 2A per second
    sq = A * np.sign(np.sin(2 * math.pi * f * t + 1e-9))
    u = np.column_stack([sq, np.full(n, 7.0), np.linspace(0, 1, n)])
    ref = [0.0, 60 * DEG, 1.5, 3.0, 0.0]
    res = _result(t, {"psi": np.full(n, 30 * DEG) + t, "q": t, "s": 5 - t}, ref, u=u)
    frame = metrics.input_metrics(res)
    assert frame.loc["chattering", "Mh"] == pytest.approx(2 * A * 2 * f, rel=0.02)
    assert frame.loc["chattering", "Fl"] == 0.0
    assert frame.loc["chattering", "Fe"] == pytest.approx(1.0 / T, rel=1e-9)
    assert frame.loc["peak", "Fl"] == 7.0
    assert frame.loc["effort", "Fl"] == 0.0
    # RMS of a linear ramp 0..1 about its start: sqrt(1/3) on a fine grid
    assert frame.loc["effort", "Fe"] == pytest.approx(math.sqrt(1 / 3), rel=1e-3)


def test_disturbance_deviation_and_diverged_summary():
    t = np.linspace(0, 40, 4001)
    ref = [0.0, 60 * DEG, 1.5, 3.0, 0.0]
    base = _result(t, {"psi": np.full(t.size, 60 * DEG)}, ref)
    bump = np.where((t >= 20) & (t < 25), 0.3 * DEG, 0.0)
    bump[t < 10] = 5 * DEG  # before the window: must not count
    windy = _result(t, {"psi": 60 * DEG + bump}, ref)
    aw = metrics.disturbance_deviation(windy, base, 20.0, "Aw")
    assert aw["psi"] == pytest.approx(0.3, rel=1e-9)
    assert aw["q"] == 0.0
    assert aw.attrs["units"]["psi"] == "deg"
    other = SimulationResult(
        t=t[::2],
        x=base.x[::2],
        u=base.u[::2],
        ref=base.ref,
        e=base.e[::2],
        Lhat=base.Lhat[::2],
    )
    with pytest.raises(ValueError, match="time grids"):
        metrics.disturbance_deviation(windy, other, 20.0)
    diverged = SimulationResult(
        t=t, x=base.x, u=base.u, ref=base.ref, e=base.e, Lhat=base.Lhat, status="diverged"
    )
    flat = metrics.summary(diverged)
    assert all(math.isnan(v) for v in flat.values())


def test_one_chattering_measure_for_metrics_and_controllers():
    """metrics, the controllers and telecrane.signals share one chattering function."""
    from telecrane import signals
    from telecrane.controllers import chattering_index as from_controllers

    assert metrics.chattering_index is signals.chattering_index is from_controllers
