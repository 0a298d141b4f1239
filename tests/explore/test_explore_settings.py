"""The explorer without a browser: setting -> scenario, URL round trip, decimation, runner."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

from telecrane.errors import ConfigError
from telecrane.explore import compute
from telecrane.explore.settings import (
    SHARED,
    default_setting,
    parse_gains,
    parse_query,
    scenario_for,
    to_query,
    update_value,
)
from telecrane.scenario import paper_scenario


def _plain(scn) -> dict:
    d = scn.to_dict()
    d.pop("name")
    return d


@pytest.mark.parametrize(("side", "controller", "alpha"), [("a", "nfoc", 0.9), ("b", "smc", None)])
def test_default_setting_is_the_papers_wind_and_faults_case(side, controller, alpha):
    scn = scenario_for(default_setting(), side)
    assert _plain(scn) == _plain(paper_scenario(controller, alpha, "wind+faults"))


def test_controls_map_to_the_scenario_fields():
    s = default_setting()
    for key, value in {
        "unc.mp": 50.0,
        "unc.kl": -5.0,
        "noise.angle": 0.5,
        "noise.length": 2.0,
        "Ts_ms": 2.0,
        "faults.t2": 28.0,
        "faults.d3": 3.0,
        "wind.qw": 400.0,
        "seed": 3,
        "t_end": 20.0,
    }.items():
        update_value(s, key, value)
    update_value(s, "a.alpha", 0.95)
    update_value(s, "a.eta", "0.02, 0.015, 0.014")
    scn = scenario_for(s, "a")
    assert scn.plant.mp == pytest.approx(450.0, rel=1e-15)  # Table 1: 300 kg, +50 %
    assert scn.plant.kl == pytest.approx(228000.0, rel=1e-15)  # 240 000 N/m, -5 %
    assert scn.nominal == paper_scenario().nominal  # the controller keeps Table 1
    assert scn.uncertainty == {"mp": 0.5, "kl": -0.05}
    assert scn.sensor_noise.std_psi == 5e-4 and scn.sensor_noise.std_q == 2e-3
    assert scn.sensor_noise.std_psi_dot == 0.0
    assert scn.Ts == 0.002 and scn.t_end == 20.0 and scn.seed == 3
    assert scn.faults.t_on == (30.0, 28.0, 32.0) and scn.faults.t_off[1] == 33.0
    assert scn.faults.delta[2] == 3e-5
    assert scn.wind.qw == 400.0 and (scn.wind.t_on, scn.wind.t_off) == (20.0, 25.0)
    assert scn.controller.alpha == 0.95 and scn.controller.eta == (0.02, 0.015, 0.014)
    # the other side shares the scenario but keeps its own controller
    b = scenario_for(s, "b")
    assert b.controller.name == "smc" and b.plant == scn.plant and b.wind == scn.wind


def test_zero_wind_and_zero_faults_switch_them_off():
    s = default_setting()
    update_value(s, "wind.qw", 0)
    for i in (1, 2, 3):
        update_value(s, f"faults.d{i}", 0)
    scn = scenario_for(s, "a")
    assert scn.wind is None and scn.faults is None
    assert _plain(scn) == _plain(paper_scenario("nfoc", 0.9, "none"))


def test_choosing_a_controller_resets_its_gains_and_keeps_alpha():
    s = default_setting()
    update_value(s, "a.alpha", 0.8)
    update_value(s, "a.controller", "foc")
    assert s["a.alpha"] == 0.8 and s["a.lam"] == (0.9, 0.35, 0.6) and "a.Kp" not in s
    update_value(s, "a.controller", "pid")
    assert s["a.Kp"] == (1.2, 1.4, 1.7) and s["a.Kd"] == (1.9, 1.3, 1.6) and "a.eta" not in s
    assert scenario_for(s, "a").controller.name == "pid"  # integer order: alpha not passed


@pytest.mark.parametrize(
    ("key", "raw", "needle"),
    [
        ("a.controller", "lqr", "expected one of nfoc"),
        ("a.alpha", "1.5", "0 < alpha <= 1"),
        ("a.alpha", "nan", "finite"),
        ("a.lam", "0.9, x", "numbers separated by commas"),
        ("a.K", "1, 2, 3", "nfoc has no gain 'K'"),
        ("unc.mp", "-80", "-50 <= value <= 300 %"),
        ("seed", "1.5", "expected an integer"),
        ("Ts_ms", "3", "expected one of 0.5, 1, 2, 5 ms"),
        ("wind.speed", "3", "unknown setting 'wind.speed'"),
    ],
)
def test_bad_values_are_one_line_errors_naming_the_key(key, raw, needle):
    s = default_setting()
    with pytest.raises(ConfigError) as err:
        update_value(s, key, raw)
    msg = str(err.value)
    assert needle in msg and key in msg and "\n" not in msg
    assert s == default_setting()  # nothing half-applied


def test_an_invalid_combination_is_refused_by_the_scenario_with_its_message():
    s = default_setting()
    update_value(s, "wind.t_on", 30.0)
    with pytest.raises(ConfigError, match="expected t_on <= t_off"):
        scenario_for(s, "a")
    view = compute.run_side(s, "a")  # the page's path: a status, never an exception
    assert view.status == "invalid" and "t_on <= t_off" in view.message
    assert view.label == "A (nfoc)" and view.toml == "" and view.series == {}


def test_url_round_trip_and_defaults_give_an_empty_query():
    assert to_query(default_setting()) == ""
    s = default_setting()
    update_value(s, "b.controller", "pid-stabilised")
    update_value(s, "b.r", "2, 1, 1")
    update_value(s, "unc.mp", 100)
    update_value(s, "Ts_ms", 0.5)
    q = to_query(s)
    assert q.startswith("b.controller=pid-stabilised&") and "unc.mp=100.0" in q
    from urllib.parse import parse_qs

    back, errors = parse_query({k: [v.encode()] for k, (v,) in parse_qs(q).items()})
    assert errors == [] and back == s


def test_bad_url_arguments_keep_their_defaults_and_say_why():
    s, errors = parse_query({"wind.qw": [b"abc"], "unc.mp": [b"40"], "zzz": [b"1"]})
    assert s["wind.qw"] == 250.0 and s["unc.mp"] == 40.0
    assert len(errors) == 2 and all(e.startswith("URL: ") for e in errors)
    assert any("wind.qw: expected a number, got 'abc'" in e for e in errors)


def test_every_shared_default_is_inside_its_range():
    for c in SHARED:
        assert c.lo <= c.default <= c.hi, c
    assert parse_gains("k", " 1, 2 ;3 ") == (1.0, 2.0, 3.0)


def _decimate_oracle(t, y, buckets):
    """Loop form of the min/max decimation (an independent twin of decimate_minmax)."""
    n = len(t)
    edges = [int(e) for e in np.linspace(0, n, buckets + 1)]
    ts, rows = [], []
    for b in range(buckets):
        lo, hi = edges[b], edges[b + 1]
        ts += [t[lo], t[hi - 1]]
        pair = []
        for j in range(y.shape[1]):
            seg = list(y[lo:hi, j])
            i_min, i_max = seg.index(min(seg)), seg.index(max(seg))
            pair.append((min(seg), max(seg)) if i_min <= i_max else (max(seg), min(seg)))
        rows += [[p[0] for p in pair], [p[1] for p in pair]]
    return np.array(ts), np.array(rows)


@pytest.mark.parametrize(("n", "buckets"), [(45001, 1000), (1001, 7), (40, 20), (39, 20)])
def test_minmax_decimation_matches_its_loop_twin_and_keeps_extremes(n, buckets):
    rng = np.random.default_rng(n)
    t = np.arange(n) * 1e-3
    y = np.column_stack([np.sin(40 * t), rng.standard_normal(n), np.sign(np.sin(900 * t))])
    td, yd = compute.decimate_minmax(t, y, buckets)
    if n <= 2 * buckets:
        assert np.array_equal(td, t) and np.array_equal(yd, y)
        return
    to, yo = _decimate_oracle(t, y, buckets)
    assert np.array_equal(td, to) and np.array_equal(yd, yo)
    assert np.array_equal(yd.max(axis=0), y.max(axis=0))
    assert np.array_equal(yd.min(axis=0), y.min(axis=0))


def test_latest_runner_runs_one_at_a_time_and_delivers_only_the_newest():
    gate = threading.Event()
    calls, delivered = [], []
    done = threading.Event()

    def fn(x):
        calls.append(x)
        if x == 1:
            gate.wait(10)
        return x * 10

    def deliver(arg, result):
        delivered.append((arg, result))
        done.set()

    runner = compute.LatestRunner(fn, deliver)
    runner.submit(1)
    for x in (2, 3):  # while 1 runs: 2 is replaced by 3 before it starts
        runner.submit(x)
    assert runner.busy
    gate.set()
    assert done.wait(10)
    assert calls == [1, 3] and delivered == [(3, 30)]  # the result of 1 was stale
    assert (runner.started, runner.dropped, runner.delivered) == (2, 1, 1)
    assert not runner.busy


def test_latest_runner_delivers_an_exception_as_a_result():
    out = []
    done = threading.Event()
    runner = compute.LatestRunner(lambda x: 1 / x, lambda a, r: (out.append(r), done.set()))
    runner.submit(0)
    assert done.wait(10)
    assert isinstance(out[0], ZeroDivisionError)


def test_a_short_run_gives_series_metrics_poses_and_a_toml_that_reloads(tmp_path):
    from telecrane.config import load_scenario
    from telecrane.simulation import simulate

    s = default_setting()
    update_value(s, "t_end", 5.0)
    b = compute.run_side(s, "b")  # SMC: the cheapest loop to compile
    assert b.status == "ok" and b.label == "B (smc)"
    res = b.result
    assert b.series["t"].size == 2 * compute.MAX_BUCKETS and b.series["psi"][0] == pytest.approx(
        30.0
    )
    assert b.targets["psi"] == pytest.approx(60.0) and b.targets["theta"] == 0.0
    rows = compute.metric_rows({"b": b})
    k = rows["metric"].index("Mp")
    assert rows["output"][k] == "psi" and rows["unit"][k] == "%"
    assert rows["unit"][rows["metric"].index("peak")] == "N m"
    assert rows["b"][k] == b.frames[0].loc["Mp", "psi"]
    # crane frames every 0.1 s: frame k is the geometry of sample 100 k (Ts = 1 ms)
    from telecrane.crane.geometry import crane_geometry
    from telecrane.explore.crane_view import _offsets

    assert b.crane_xy.shape == (51, _offsets()[-1], 2)
    for k in (0, 17, 50):
        geo = crane_geometry(b.scenario.plant, res.x[100 * k])
        lines = geo.polylines()
        want = np.vstack([lines[name] for name in compute.CRANE_SHAPES])
        np.testing.assert_array_equal(b.crane_xy[k], want)
        rope_end = _offsets()[compute.CRANE_SHAPES.index("rope") + 1] - 1
        np.testing.assert_array_equal(b.crane_xy[k, rope_end], geo.payload)
    path = tmp_path / "b.toml"
    path.write_text(b.toml, encoding="utf-8")
    again = simulate(load_scenario(path))
    assert np.array_equal(again.x, res.x) and np.array_equal(again.u, res.u)
    a = compute.SideView("a", "ok", "", scenario=scenario_for(s, "a"))
    assert a.label == "A (nfoc, alpha 0.9)"
    # one table for the page: the shorter side (here: refused, no samples) is NaN-padded
    cols = compute.page_columns({"a": compute.SideView("a", "invalid", "no"), "b": b})
    assert (
        np.array_equal(cols["psi_b"], b.series["psi"])
        and cols["t_a"].size == 2 * compute.MAX_BUCKETS
    )
    assert np.isnan(cols["t_a"]).all() and not any("target" in k for k in cols)
    # the targets: two points per line, from the first to the last plotted time
    tg = compute.target_columns({"a": compute.SideView("a", "invalid", "no"), "b": b})
    assert list(tg["t_b"]) == [b.series["t"][0], b.series["t"][-1]] == [0.0, 5.0]
    assert (tg["psi_target_b"] == b.targets["psi"]).all() and tg["psi_target_b"].size == 2
    assert np.isnan(tg["t_a"]).all() and np.isnan(tg["psi_target_a"]).all()
    # the value ranges: every drawn value (target included) inside, padded by 5 % of the span
    ranges = compute.plot_ranges(cols, tg)
    assert set(ranges) == set(compute.PLOTTED)
    lo, hi = ranges["psi"]
    psi = b.series["psi"]
    span = max(psi.max(), b.targets["psi"]) - psi.min()
    assert lo == pytest.approx(psi.min() - 0.05 * span) and hi == pytest.approx(
        psi.min() + 1.05 * span
    )


def test_plot_ranges_of_flat_and_empty_plots():
    nan2 = np.full(2, np.nan)
    series = {f"{n}_a": np.array([3.0, 3.0, np.nan]) for n in compute.PLOTTED}
    series["t_a"] = np.array([0.0, 1.0, np.nan])
    series["Mh_a"] = np.full(3, np.nan)  # a side without samples
    series["Fl_a"] = np.array([-2000.0, -2000.0, -2000.0])
    targets = {f"{n}_target_a": nan2 for n, *_ in compute.OUTPUTS}
    targets["psi_target_a"] = np.array([5.0, 5.0])
    ranges = compute.plot_ranges(series, targets)
    assert ranges["phi"] == (2.0, 4.0)  # flat: +-1
    assert ranges["Fl"] == (-2100.0, -1900.0)  # flat: +-5 % when larger than 1
    assert ranges["Mh"] == (0.0, 1.0)  # nothing finite
    assert ranges["psi"] == pytest.approx((2.9, 5.1))  # the target widens the range


def test_a_diverged_run_keeps_its_samples_and_the_simulators_message():
    s = default_setting()
    update_value(s, "a.controller", "pid")
    update_value(s, "t_end", 15.0)
    views = compute.run_pair(s)
    a, b = views["a"], views["b"]
    assert a.status == "diverged" and b.status == "ok"
    assert a.message.startswith("diverged at t = ") and "theta" in a.message
    assert a.message == a.result.message  # the simulator's own words
    assert 0 < a.series["t"][-1] < 15.0 and a.toml  # the setting itself is valid
    rows = compute.metric_rows(views)
    assert len(rows["metric"]) == 25
    assert all(math.isnan(v) for v in rows["a"]) and set(rows["a_text"]) == {"-"}
    assert all(not math.isnan(v) for v in rows["b"])
    assert compute.metric_rows({"a": a})["metric"] == []  # no finished run: an empty table


def test_every_registered_controller_can_be_chosen_on_either_side():
    """The controller menu lists the registry; each entry must have its main gains and give a
    scenario with that controller (nfoc-robust included)."""
    from telecrane.controllers import CONTROLLERS
    from telecrane.explore import settings

    for name in CONTROLLERS:
        assert name in settings.MAIN_GAINS, name
        for side in settings.SIDES:
            s = settings.default_setting()
            settings.update_value(s, f"{side}.controller", name)
            scn = settings.scenario_for(s, side)
            assert scn.controller.name == name
            for g in settings.MAIN_GAINS[name]:
                assert tuple(getattr(scn.controller, g)) == tuple(s[f"{side}.{g}"])
