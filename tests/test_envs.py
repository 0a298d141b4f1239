"""The Gymnasium adapter `telecrane.envs` against the plant, Gymnasium's checker and invariants.

Cross-paths: one env step is compared with an independent NumPy RK4 of ``CraneModel`` (the
dense-solve reference, with the wind and faults of `telecrane.disturbances` evaluated in
NumPy) and with scipy's DOP853 at tight tolerances.
"""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from telecrane.crane import CraneModel, CraneParams  # noqa: E402
from telecrane.crane.operating_point import initial_state  # noqa: E402
from telecrane.disturbances import ActuatorFaults, WindPulse  # noqa: E402
from telecrane.envs import (  # noqa: E402
    ENV_ID,
    ERROR_SCALE,
    RESIDUAL_SCALE,
    TERMINATION_COST_RATE,
    TelescopicCraneEnv,
)
from telecrane.errors import ConfigError  # noqa: E402


def _pd(obs: np.ndarray) -> np.ndarray:
    """A saturated PD law on the actuated errors (about 0.8 rad/s, critically damped)."""
    e, dq = obs[:5], obs[5:10]
    return np.clip(
        -np.array([0.55 * e[0] + 1.4 * dq[0], 2.2 * e[1] + 5.6 * dq[1], 0.77 * e[2] + 1.9 * dq[2]]),
        -1.0,
        1.0,
    )


def _run(env, actions, seed=0):
    obs, info = env.reset(seed=seed)
    out = [obs]
    xs = [info["x"]]
    rewards = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        xs.append(info["x"])
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(xs), np.array(rewards)


# --------------------------------------------------------------------------- API conformance
@pytest.mark.parametrize(
    "kwargs",
    [{}, {"render_mode": "rgb_array", "disturbance": "wind+faults", "randomize": {"mp": 0.5}}],
)
def test_check_env_passes_without_warnings(kwargs):
    env = gymnasium.make(ENV_ID, **kwargs)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    msgs = [str(w.message) for w in caught]
    assert not msgs, f"check_env warned: {msgs}"


def test_make_passes_kwargs_and_returns_the_env():
    env = gymnasium.make(ENV_ID, disturbance="wind", control_period=0.02, substeps=20)
    u = env.unwrapped
    assert isinstance(u, TelescopicCraneEnv)
    assert (u.disturbance, u.control_period, u.substeps, u.n_steps) == ("wind", 0.02, 20, 2250)
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.float32 and obs.shape == (11,)
    np.testing.assert_allclose(info["x"], initial_state(CraneParams()), rtol=0, atol=0)
    env.close()


def test_first_observation_is_the_documented_error():
    env = TelescopicCraneEnv()
    obs, info = env.reset(seed=0)
    expect = [-18.2612859, -math.pi / 6, -0.8005928, 2.0262768, 0, 0, 0, 0, 0, 0, 0]
    np.testing.assert_allclose(obs, expect, atol=2e-6)
    # at reset info["u"] is the holding input of Section 4.1 (spec 1.4)
    np.testing.assert_allclose(info["u"], [294.3, 220735.52, 8093.25], rtol=1e-7)


# --------------------------------------------------------------------------- determinism, pickle
def test_same_seed_same_trajectory_bit_identical():
    kw = {
        "disturbance": "wind+faults",
        # +-10 % payload: with the +100 % of the paper's sensitivity case, random actions on the
        # nominal hold let the extension run past its -9 m bound (the boom tip at the pivot)
        # within 5 s, and the episode would end before the wind and the faults.
        "randomize": {"mp": (-0.1, 0.1), "bp": 0.2},
        "control_period": 0.05,
        "substeps": 50,
        "t_end": 40.0,
    }
    actions = np.random.default_rng(3).uniform(-0.3, 0.3, (700, 3))
    o1, x1, r1 = _run(TelescopicCraneEnv(**kw), actions, seed=7)
    o2, x2, r2 = _run(TelescopicCraneEnv(**kw), actions, seed=7)
    assert len(r1) == 700  # 35 s: through the wind pulse and all three faults
    assert np.array_equal(x1, x2) and np.array_equal(o1, o2) and np.array_equal(r1, r2)
    _, x3, _ = _run(TelescopicCraneEnv(**kw), actions, seed=8)  # other plant parameters
    diff = np.max(np.abs(x3[: len(x1)] - x1))
    assert diff > 1e-3, f"a different seed changed the trajectory by only {diff:g}"


def test_randomized_parameters_follow_the_seed_and_ranges():
    env = TelescopicCraneEnv(randomize={"mp": (-0.5, 1.0), "bp": 0.2})
    nominal = CraneParams()
    draws = []
    for seed in range(20):
        _, info = env.reset(seed=seed)
        pp = info["plant_params"]
        assert 0.5 * nominal.mp <= pp["mp"] <= 2.0 * nominal.mp
        assert 0.8 * nominal.bp <= pp["bp"] <= 1.2 * nominal.bp
        assert pp["kp"] == nominal.kp  # not randomised
        assert env.plant.params.mp == pp["mp"]
        draws.append(pp["mp"])
    _, info = env.reset(seed=0)
    assert info["plant_params"]["mp"] == draws[0]
    assert len(set(draws)) == 20
    # the plant starts in its own equilibrium: x0 = initial_state(plant)
    np.testing.assert_array_equal(env.state, initial_state(env.plant.params))


def test_pickle_round_trip_mid_episode_continues_identically():
    env = TelescopicCraneEnv(disturbance="wind+faults", randomize={"mp": 0.3}, t_end=5.0)
    obs, _ = env.reset(seed=11)
    for _ in range(120):
        obs, *_ = env.step(_pd(obs))
    clone = pickle.loads(pickle.dumps(env))
    assert clone.t == env.t
    o_a, o_b = obs, obs
    for _ in range(150):
        o_a, r_a, te_a, tr_a, i_a = env.step(_pd(o_a))
        o_b, r_b, te_b, tr_b, i_b = clone.step(_pd(o_b))
        assert np.array_equal(i_a["x"], i_b["x"]) and r_a == r_b and (te_a, tr_a) == (te_b, tr_b)
    # the generator state travels too: the next unseeded reset draws the same plant
    assert env.reset()[1]["plant_params"] == clone.reset()[1]["plant_params"]


def test_pickle_of_a_rendering_env():
    env = TelescopicCraneEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.render()
    clone = pickle.loads(pickle.dumps(env))
    assert np.array_equal(clone.render(), env.render())


# --------------------------------------------------------------------------- physics
def test_zero_residual_action_holds_the_crane_at_rest():
    env = TelescopicCraneEnv()
    obs0, _ = env.reset(seed=0)
    x0 = env.state
    for _ in range(50):
        obs, _, term, trunc, info = env.step(np.zeros(3))
        assert not (term or trunc)
    dx = np.max(np.abs(info["x"] - x0))
    assert dx < 1e-9, f"zero action moved the crane by {dx:g} in 0.5 s"
    assert np.max(np.abs(obs[:10] - obs0[:10])) < 1e-6  # float32 observation


def test_zero_action_does_not_hold_a_heavier_plant():
    """u_hold is the nominal model's: a +50 % payload sags (the previous test can fail)."""
    env = TelescopicCraneEnv(randomize={"mp": (0.5, 0.5)})
    env.reset(seed=0)
    x0 = env.state
    for _ in range(50):
        *_, info = env.step(np.zeros(3))
    assert np.max(np.abs(info["x"] - x0)) > 1e-3


def _rk4_reference(model, wind, faults, t0, x, u, h, m):
    """Independent RK4 of CraneModel (dense solve) with NumPy wind/faults and u held."""

    def f(t, x):
        q, dq = x[:5], x[5:]
        w = wind.forces(t) if wind is not None else None
        flt = faults.force(t, q, dq, u) if faults is not None else None
        Q = model.generalized_force(q, dq, u, wind=w, fault=flt)
        return np.concatenate([dq, model.accelerations(q, dq, Q)])

    for j in range(m):
        t = t0 + j * h
        k1 = f(t, x)
        k2 = f(t + h / 2, x + h / 2 * k1)
        k3 = f(t + h / 2, x + h / 2 * k2)
        k4 = f(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_one_step_equals_numpy_rk4_and_solve_ivp_undisturbed():
    env = TelescopicCraneEnv()
    x0 = initial_state(CraneParams())
    x0[5:] = [0.4, 0.05, 0.03, -0.02, 0.1]
    x0[4] = 0.05
    env.reset(seed=0, options={"x0": x0})
    a = np.array([0.5, -0.3, 0.8])
    _, _, _, _, info = env.step(a)
    model = CraneModel()
    red = model.reduced(x0[:5], np.zeros(5))
    u = red.L_nom / red.Jua + RESIDUAL_SCALE * a
    np.testing.assert_allclose(info["u"], u, rtol=1e-12)
    ref = _rk4_reference(model, None, None, 0.0, x0, u, 1e-3, 10)
    scale = np.maximum(1.0, np.abs(ref))
    err = np.max(np.abs(info["x"] - ref) / scale)
    assert err < 1e-12, f"env step vs NumPy RK4: largest scaled difference {err:g}"
    sol = solve_ivp(
        lambda t, x: model.rhs(t, x, u), (0.0, 0.01), x0, method="DOP853", rtol=1e-12, atol=1e-13
    )
    err_ivp = np.max(np.abs(info["x"] - sol.y[:, -1]) / scale)
    assert err_ivp < 1e-9, f"env step vs DOP853: largest scaled difference {err_ivp:g}"
    assert np.max(np.abs(info["x"] - x0)) > 1e-3  # the step actually moved the state


@pytest.mark.parametrize("t_check", [22.0, 27.0, 33.0])
def test_one_step_equals_numpy_rk4_with_wind_and_faults(t_check):
    """Wind on 20-25 s, luff fault on 25-30 s, drum and telescope faults from 30 / 32 s."""
    env = TelescopicCraneEnv(disturbance="wind+faults", control_period=0.05, substeps=50)
    obs, _ = env.reset(seed=0)
    for _ in range(round(t_check / 0.05)):
        obs, *_ = env.step(_pd(obs))
    assert env.t == pytest.approx(t_check, abs=1e-12)
    x0 = env.state
    a = _pd(obs) + np.array([0.1, -0.1, 0.1])
    *_, info = env.step(a)
    model = CraneModel()
    red = model.reduced(x0[:5], np.zeros(5))
    u = red.L_nom / red.Jua + RESIDUAL_SCALE * np.clip(a, -1, 1)
    ref = _rk4_reference(model, WindPulse(), ActuatorFaults(), t_check, x0, u, 1e-3, 50)
    scale = np.maximum(1.0, np.abs(ref))
    err = np.max(np.abs(info["x"] - ref) / scale)
    assert err < 1e-11, f"env step vs NumPy RK4 at t = {t_check}: largest difference {err:g}"
    # the disturbances matter at this tolerance: leaving them out is caught
    bare = _rk4_reference(model, None, None, t_check, x0, u, 1e-3, 50)
    miss = np.max(np.abs(info["x"] - bare) / scale)
    assert miss > 1e3 * max(err, 1e-14), f"disturbances changed the step by only {miss:g}"


def test_wind_moves_a_held_crane_and_none_does_not():
    n = round(24.0 / 0.05)
    xs = {}
    for dist in ("none", "wind"):
        env = TelescopicCraneEnv(disturbance=dist, control_period=0.05, substeps=50)
        env.reset(seed=0)
        for _ in range(n):
            *_, info = env.step(np.zeros(3))
        xs[dist] = info["x"]
    x0 = initial_state(CraneParams())
    assert np.max(np.abs(xs["none"] - x0)) < 1e-9
    assert abs(xs["wind"][4]) > 1e-3, f"4 s of wind swung the payload by {xs['wind'][4]:g} rad"


# --------------------------------------------------------------------------- control sanity
def _scaled_error(obs):
    return float(np.linalg.norm(obs[:5] / ERROR_SCALE))


def test_pd_policy_reduces_the_error_and_zero_policy_does_not():
    results = {}
    for name, policy in (("pd", _pd), ("zero", lambda o: np.zeros(3))):
        env = TelescopicCraneEnv(t_end=6.0)
        obs, _ = env.reset(seed=0)
        e0, ret = _scaled_error(obs), 0.0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs))
            ret += r
            if term or trunc:
                break
        assert info["status"] == "time limit" and trunc and not term
        results[name] = (_scaled_error(obs) / e0, ret)
    assert results["pd"][0] < 0.5, f"PD left {results['pd'][0]:.3f} of the initial error"
    assert results["zero"][0] > 0.999, f"zero policy changed the error: {results['zero'][0]}"
    assert results["pd"][1] > results["zero"][1] + 5.0, results
    # the zero policy's return is the documented cost rate at the start times the length
    e = (initial_state(CraneParams())[:5] - TelescopicCraneEnv().reset()[1]["ref"]) / ERROR_SCALE
    assert results["zero"][1] == pytest.approx(-6.0 * float(e @ e), rel=1e-6)


def test_absolute_mode_maps_the_action_range():
    env = TelescopicCraneEnv(action_mode="absolute")
    env.reset(seed=0)
    x = env.state
    np.testing.assert_allclose(env.action_to_input(x, [-1, -1, -1]), [-5e4, 0.0, -1e4])
    np.testing.assert_allclose(env.action_to_input(x, [1, 1, 1]), [5e4, 6e6, 5e4])
    np.testing.assert_allclose(env.action_to_input(x, [2, 0, -3]), [5e4, 3e6, -1e4])  # clipped


def test_luffing_down_terminates_with_status_and_penalty():
    env = TelescopicCraneEnv(t_end=10.0)
    env.reset(seed=0)
    for _ in range(1000):
        obs, r, term, trunc, info = env.step(np.array([0.0, -1.0, 0.0]))
        if term or trunc:
            break
    assert term and not trunc, info["status"]
    assert info["status"].startswith("diverged: luff psi") and "< 0 deg" in info["status"]
    assert info["x"][1] < 0.0
    assert r <= -TERMINATION_COST_RATE * (10.0 - info["t"]) < -100.0
    assert np.all(np.isfinite(obs))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))


def test_hoisting_through_the_rope_limit_terminates():
    env = TelescopicCraneEnv(t_end=20.0)
    env.reset(seed=0)
    for _ in range(2000):
        _, _, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0]))
        if term or trunc:
            break
    assert term, info["status"]
    assert "rope length" in info["status"] and info["x"][3] <= 0.1


# --------------------------------------------------------------------------- rendering
def test_render_returns_an_rgb_frame_that_follows_the_state():
    env = TelescopicCraneEnv(render_mode="rgb_array", disturbance="wind")
    obs, _ = env.reset(seed=0)
    f0 = env.render()
    assert f0.dtype == np.uint8 and f0.ndim == 3 and f0.shape[2] == 3 and f0.shape[0] > 100
    assert f0.std() > 1.0  # not a blank frame
    for _ in range(300):
        obs, *_ = env.step(_pd(obs))
    f1 = env.render()
    assert f1.shape == f0.shape and np.mean(f1 != f0) > 0.01
    env.close()
    with pytest.warns(UserWarning, match="no render_mode"):
        assert TelescopicCraneEnv().render() is None


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"disturbance": "gust"}, r"disturbance.*\['none', 'wind', 'wind\+faults'\].*'gust'"),
        ({"control_period": 0.0}, r"control_period: expected a finite number > 0, got 0"),
        ({"control_period": -0.01}, r"control_period"),
        ({"control_period": float("nan")}, r"control_period"),
        ({"substeps": 0}, r"substeps: expected an integer >= 1"),
        ({"substeps": 2.5}, r"substeps"),
        ({"t_end": 1.005}, r"whole multiple of control_period"),
        ({"randomize": {"mass": 0.1}}, r"unknown parameter 'mass'; valid names: mp, lt, lb"),
        ({"randomize": {"mp": (-1.0, 0.5)}}, r"-1 < lo <= hi"),
        ({"randomize": {"mp": -0.2}}, r"half-width r >= 0"),
        ({"randomize": {"eta": 0.1}}, r"eta"),
        ({"randomize": [("mp", 0.1)]}, r"mapping"),
        ({"action_mode": "delta"}, r"action_mode.*\['residual', 'absolute'\]"),
        ({"render_mode": "human"}, r"render_mode.*\[None, 'rgb_array'\]"),
        ({"params": {"mp": 300}}, r"CraneParams"),
    ],
)
def test_bad_arguments_raise_config_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        TelescopicCraneEnv(**kwargs)


def test_bad_calls():
    env = TelescopicCraneEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(3))
    env.reset(seed=0)
    with pytest.raises(ConfigError, match=r"shape \(3,\)"):
        env.step(np.zeros(2))
    with pytest.raises(ConfigError, match="finite"):
        env.step([0.0, np.nan, 0.0])
    with pytest.raises(ConfigError, match=r"unknown option\(s\) \['x1'\]"):
        env.reset(options={"x1": None})
    x = initial_state(CraneParams())
    x[1] = math.radians(89.0)
    with pytest.raises(ConfigError, match="outside the episode bounds"):
        env.reset(options={"x0": x})


def test_gymnasium_is_optional_and_imported_lazily():
    code = (
        "import sys\n"
        "import telecrane, telecrane.crane, telecrane.disturbances\n"
        "assert 'gymnasium' not in sys.modules, 'telecrane imported gymnasium eagerly'\n"
        "sys.modules['gymnasium'] = None\n"
        "try:\n"
        "    import telecrane.envs\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert 'pip install "telecrane[gym]"' in out.stdout, out.stdout + out.stderr


# --------------------------------------------------------------------------- built from a Scenario
def _episode(env, actions, seed=0):
    obs, info = env.reset(seed=seed)
    out = [(obs, 0.0, info["x"])]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, info["x"]))
        if term or trunc:
            break
    return out


def test_the_default_env_is_the_paper_scenario_with_the_env_defaults():
    from telecrane.scenario import paper_scenario

    env = TelescopicCraneEnv(disturbance="wind+faults")
    scn = env.scenario
    assert (scn.Ts, scn.substeps, scn.t_end) == (0.01, 10, 45.0)
    assert scn.wind == WindPulse() and scn.faults == ActuatorFaults()
    # the termination bounds: the scenario's DivergenceBounds tightened by the EpisodeLimits
    np.testing.assert_array_equal(
        env.bounds.packed, [math.radians(60.0), 0.0, math.radians(85.0), 0.1, -9.0, 50.0]
    )
    same = TelescopicCraneEnv(
        scenario=paper_scenario(disturbance="wind+faults", Ts=0.01, substeps=10, t_end=45.0)
    )
    actions = np.random.default_rng(5).uniform(-0.3, 0.3, (300, 3))
    for (o1, r1, x1), (o2, r2, x2) in zip(
        _episode(env, actions), _episode(same, actions), strict=True
    ):
        assert np.array_equal(o1, o2) and r1 == r2 and np.array_equal(x1, x2)


def test_the_scenarios_uncertainty_acts_on_the_plant_only():
    """A +100 % payload scenario equals a degenerate randomisation to +100 %."""
    from telecrane.scenario import paper_scenario

    heavy = paper_scenario(uncertainty={"mp": 1.0}, Ts=0.01, substeps=10, t_end=2.0)
    env = TelescopicCraneEnv(scenario=heavy)
    twin = TelescopicCraneEnv(t_end=2.0, randomize={"mp": (1.0, 1.0)})
    assert env.params == CraneParams() and env.scenario.plant.mp == 2 * CraneParams().mp
    zeros = np.zeros((200, 3))
    a, b = _episode(env, zeros), _episode(twin, zeros)
    assert all(np.array_equal(x1, x2) and r1 == r2 for (_, r1, x1), (_, r2, x2) in zip(a, b))
    assert np.max(np.abs(a[-1][2] - a[0][2])) > 1e-3  # the nominal hold does not hold it


def test_arguments_replace_the_scenarios_fields():
    from telecrane.scenario import DivergenceBounds, paper_scenario

    scn = paper_scenario(disturbance="wind", bounds=DivergenceBounds(theta_max=0.3))
    env = TelescopicCraneEnv(scenario=scn, control_period=0.02, substeps=20, t_end=4.0)
    assert (env.control_period, env.substeps, env.t_end, env.n_steps) == (0.02, 20, 4.0, 200)
    assert env.disturbance == "wind" and env.bounds.theta_max == 0.3  # the stricter bound wins
    assert TelescopicCraneEnv(scenario=scn, disturbance="none").scenario.wind is None
    x = initial_state(CraneParams())
    x[4] = 0.35
    with pytest.raises(ConfigError, match=r"swing \|theta\| = 20.05 deg > 17.19 deg"):
        env.reset(options={"x0": x})


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"mode": "continuous", "controller": "smc"}, r"expected mode='sampled'"),
        ({"sensor_noise": "on"}, r"sensor noise is not applied"),
        ({"limits": "on"}, r"actuator limits are not applied"),
    ],
)
def test_scenario_features_the_env_does_not_model_are_refused(change, match):
    from telecrane.controllers import ActuatorLimits
    from telecrane.scenario import SensorNoise, paper_scenario

    kw = dict(change)
    controller = kw.pop("controller", "nfoc")
    if kw.get("sensor_noise") == "on":
        kw["sensor_noise"] = SensorNoise(std_theta=1e-3)
    if kw.get("limits") == "on":
        kw["limits"] = ActuatorLimits()
    with pytest.raises(ConfigError, match=match):
        TelescopicCraneEnv(scenario=paper_scenario(controller, **kw))


def test_bad_scenario_and_limits_arguments():
    from telecrane.envs.crane_env import EpisodeLimits

    with pytest.raises(ConfigError, match=r"scenario: expected a telecrane.scenario.Scenario"):
        TelescopicCraneEnv(scenario={"Ts": 0.01})
    with pytest.raises(ConfigError, match=r"episode_limits: expected an EpisodeLimits"):
        TelescopicCraneEnv(episode_limits=(0.1, 1.0))
    with pytest.raises(ConfigError, match=r"EpisodeLimits.theta_max: expected a finite number"):
        EpisodeLimits(theta_max="1")
    with pytest.raises(ConfigError, match=r"psi_min < psi_max"):
        EpisodeLimits(psi_min=1.0, psi_max=0.5)
    with pytest.raises(ConfigError, match=r"control_period <= 1 s"):
        TelescopicCraneEnv(control_period=2.0, t_end=4.0)
    env = TelescopicCraneEnv(episode_limits=EpisodeLimits(theta_max=1.0, s_min=0.5))
    assert (env.bounds.theta_max, env.bounds.s_min, env.bounds.psi_max) == (
        1.0,
        0.5,
        math.radians(85.0),
    )
