"""The two engines agree; runs are deterministic; divergence is reported cleanly; run_case."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.errors import ConfigError
from telecrane.scenario import DivergenceBounds, SensorNoise, paper_scenario
from telecrane.simulation import run_case, simulate

# Disturbances moved into the first second so that a short NumPy run exercises them: the wind
# pulse and all three faults (the luff fault read as an 80 % loss of Fl, which depends on u and
# is evaluated at every RK4 stage with the held input).
EARLY_WIND = WindPulse(t_on=0.2, t_off=1.7, scale=50.0)
EARLY_FAULTS = ActuatorFaults(
    t_on=(0.3, 0.1, 0.4), t_off=(math.inf, 1.5, math.inf), luff_fault_mode="efficiency80"
)


def _max_diff(a, b):
    return float(np.max(np.abs(a - b)))


@pytest.mark.parametrize(
    ("controller", "alpha", "t_end"),
    [("nfoc", 0.9, 3.0), ("smc", None, 2.0), ("foc", 0.95, 0.6)],
)
def test_compiled_and_numpy_engines_agree(controller, alpha, t_end):
    """Same maths in the same order: trajectories within 1e-9 (absolute, SI units)."""
    scn = paper_scenario(
        controller,
        alpha=alpha,
        disturbance="wind+faults",
        t_end=t_end,
        wind=EARLY_WIND,
        faults=EARLY_FAULTS,
    )
    ref = simulate(scn, engine="numpy")
    fast = simulate(scn, engine="compiled")
    assert ref.ok and fast.ok, (ref.message, fast.message)
    assert ref.engine == "numpy" and fast.engine == "compiled"
    np.testing.assert_array_equal(ref.t, fast.t)
    dx = _max_diff(ref.x, fast.x)
    # inputs relative to each channel's scale over the run (a pointwise relative measure
    # blows up where an input crosses zero)
    du = float(np.max(np.abs(ref.u - fast.u) / np.max(np.abs(ref.u), axis=0)))
    print(f"{controller}: max|dx| = {dx:.3e}, max |du| / max|u| = {du:.3e}")
    assert dx <= 1e-9, dx
    assert du <= 1e-9, du
    de = np.nanmax(np.abs(ref.e - fast.e))
    assert de <= 1e-9 * max(1.0, float(np.nanmax(np.abs(ref.e)))), de
    # the disturbances did act: the same run without them differs by much more
    calm = simulate(dataclasses.replace(scn, wind=None, faults=None), engine="compiled")
    assert _max_diff(calm.x, fast.x) > 1e3 * max(dx, 1e-12)


def test_same_configuration_gives_bit_identical_results():
    scn = paper_scenario(
        "nfoc", alpha=0.9, t_end=2.0, sensor_noise=SensorNoise(std_psi=1e-4, std_q=1e-4), seed=5
    )
    a = simulate(scn)
    b = simulate(scn)
    for name in ("t", "x", "u", "e", "Lhat"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    c = simulate(scn.with_seed(6))
    assert not np.array_equal(a.x, c.x)
    quiet = simulate(dataclasses.replace(scn, sensor_noise=SensorNoise()))
    assert not np.array_equal(a.u, quiet.u)


def test_sensor_noise_matches_between_engines():
    scn = paper_scenario("smc", t_end=0.5, sensor_noise=SensorNoise(std_theta=1e-4), seed=1)
    a = simulate(scn, engine="numpy")
    b = simulate(scn, engine="compiled")
    assert _max_diff(a.x, b.x) <= 1e-9


def test_printed_pid_diverges_and_is_reported():
    """Spec section 5: the PID (59) with the Table-2 gains is unstable; the run stops with a
    clear status naming the time and the state, and keeps every sample before it."""
    res = simulate(paper_scenario("pid"))
    print(res.message)
    assert res.status == "diverged" and not res.ok
    assert 1.0 < res.t_fail < 45.0
    assert f"t = {res.t_fail:.6g} s" in res.message
    assert any(w in res.message for w in ("theta", "psi", "rope length", "non-finite"))
    assert res.t[-1] == pytest.approx(res.t_fail - 1e-3, abs=1e-12)
    assert res.n == round(res.t_fail / 1e-3)
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.u))
    flat = run_case(paper_scenario("pid").to_dict(), seed=0)
    assert flat["status"] == "diverged" and flat["t_fail"] == res.t_fail
    assert math.isnan(flat["ess_psi"])


def test_divergence_bounds_and_engines_report_the_same():
    """A tight swing bound trips at the same sample in both engines."""
    scn = paper_scenario(
        "nfoc", alpha=1.0, t_end=3.0, bounds=DivergenceBounds(theta_max=math.radians(0.05))
    )
    a = simulate(scn, engine="numpy")
    b = simulate(scn, engine="compiled")
    assert a.status == b.status == "diverged"
    assert a.t_fail == b.t_fail and a.message == b.message
    assert "swing theta" in a.message and "beyond the bound" in a.message
    assert np.all(np.abs(a.x[:, 4]) <= math.radians(0.05))
    rope = paper_scenario("nfoc", alpha=1.0, t_end=3.0, bounds=DivergenceBounds(s_min=5.0))
    r = simulate(rope)
    assert r.status == "diverged" and "rope length" in r.message


def test_extension_runaway_is_a_divergence_in_both_engines():
    """The extension rises from 0.70 m to 1.5 m; a q_max of 1.0 m must stop both engines."""
    scn = paper_scenario("smc", t_end=6.0, bounds=DivergenceBounds(q_max=1.0))
    a = simulate(scn, engine="numpy")
    b = simulate(scn, engine="compiled")
    assert a.status == b.status == "diverged"
    assert a.t_fail == b.t_fail and a.message == b.message
    assert "boom extension q" in a.message and "outside [-9, 1] m" in a.message
    assert np.all(a.x[:, 2] <= 1.0) and a.x[-1, 2] > 0.9
    with pytest.raises(ConfigError, match="q_min < q_max"):
        DivergenceBounds(q_min=2.0, q_max=1.0)


def test_run_case_flat_metrics():
    cfg = paper_scenario("smc", t_end=5.0).to_dict()
    out = run_case(cfg, seed=3)
    for key in ("Mp_psi", "ts_q", "ess_s", "IAE_theta", "effort_Fl", "chattering_Mh"):
        assert key in out and isinstance(out[key], float), key
    assert out["status"] == "ok" and out["seed"] == 3 and math.isnan(out["t_fail"])
    assert out["wall_time"] > 0
    again = run_case(cfg, seed=3)
    assert {k: v for k, v in again.items() if k != "wall_time"} == {
        k: v for k, v in out.items() if k != "wall_time"
    }
    with pytest.raises(ConfigError, match="unknown key"):
        run_case({**cfg, "dt": 1e-3}, seed=0)


def test_bad_engine_and_mode_combinations():
    scn = paper_scenario(t_end=0.01)
    with pytest.raises(ConfigError, match="engine"):
        simulate(scn, engine="jax")
    cont = paper_scenario(alpha=1.0, mode="continuous", t_end=0.01)
    with pytest.raises(ConfigError, match="continuous mode"):
        simulate(cont, engine="compiled")
    with pytest.raises(ConfigError, match="alpha = 1"):
        simulate(paper_scenario(alpha=0.9, mode="continuous", t_end=0.01))
    with pytest.raises(ConfigError, match="Scenario"):
        simulate({"Ts": 1e-3})


def test_actuator_limits_apply_in_both_engines():
    """Saturation and rate limits (ActuatorLimits) bound u identically in both engines."""
    from telecrane.controllers import ActuatorLimits

    lim = ActuatorLimits(u_max=(2000.0, 5e5, 2e4), du_max=(1e4, 1e6, 1e5))
    scn = paper_scenario("nfoc", alpha=0.9, t_end=0.5, limits=lim)
    a = simulate(scn, engine="numpy")
    b = simulate(scn, engine="compiled")
    assert a.ok and b.ok
    assert _max_diff(a.x, b.x) <= 1e-9
    assert np.all(np.abs(b.u) <= np.array(lim.u_max) * (1 + 1e-12))
    rate = np.max(np.abs(np.diff(b.u, axis=0)), axis=0) / scn.Ts
    assert np.all(rate <= np.array(lim.du_max) * (1 + 1e-9)), rate
    free = simulate(dataclasses.replace(scn, limits=None))
    assert np.max(np.abs(free.u[:, 0])) > 10 * lim.u_max[0]  # the limit was active


def test_the_cached_limited_loop_equals_the_uncached_fallback_bit_for_bit(monkeypatch):
    """With actuator limits the engine runs the loop cache's module-level limited step; the
    uncached fallback around the closure (no cache folder) gives the same run, bit for bit."""
    from telecrane.controllers import ActuatorLimits
    from telecrane.simulation import compiled, loop_cache

    lim = ActuatorLimits(u_max=(6e4, 4e5, 4e4), du_max=(1e7, 1e8, 1e7))
    scn = paper_scenario("smc", disturbance="wind+faults", t_end=3.0, limits=lim)
    cached = simulate(scn)
    calls = []
    real = loop_cache.compiled_loop
    monkeypatch.setattr(compiled, "compiled_loop", lambda fn: calls.append(fn) or real(fn))
    assert np.array_equal(simulate(scn).u, cached.u) and calls
    assert getattr(calls[0], loop_cache.LIMITED_INNER, None) is not None
    monkeypatch.setattr(compiled, "compiled_loop", lambda fn: None)  # as without a cache
    fallback = simulate(scn)
    assert cached.ok and fallback.ok
    assert np.array_equal(cached.x, fallback.x) and np.array_equal(cached.u, fallback.u)
    assert np.max(np.abs(cached.u[:, 0])) >= 0.999 * lim.u_max[0]  # the limit was active
