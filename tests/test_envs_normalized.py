"""The normalised observation of the Gymnasium environment (observation="normalized")."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from telecrane.envs import ENV_ID  # noqa: E402
from telecrane.envs.crane_env import OBS_CLIP, OBS_SCALE, TelescopicCraneEnv  # noqa: E402
from telecrane.errors import ConfigError  # noqa: E402


def test_check_env_passes_without_warnings():
    env = gymnasium.make(ENV_ID, observation="normalized", disturbance="wind+faults")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert not [str(w.message) for w in caught]


def test_bounds_are_finite_and_documented():
    env = TelescopicCraneEnv(observation="normalized")
    space = env.observation_space
    assert np.all(space.low[:10] == -OBS_CLIP) and np.all(space.high[:10] == OBS_CLIP)
    assert (space.low[10], space.high[10]) == (0.0, 1.0)
    raw = TelescopicCraneEnv().observation_space
    assert np.all(raw.high[:10] > 1e38)  # the raw form stays unbounded


def test_normalized_is_the_raw_observation_over_the_scales_on_the_same_trajectory():
    raw = TelescopicCraneEnv(t_end=2.0, disturbance="wind+faults", randomize={"mp": 0.3})
    nrm = TelescopicCraneEnv(
        t_end=2.0, disturbance="wind+faults", randomize={"mp": 0.3}, observation="normalized"
    )
    o_raw, _ = raw.reset(seed=3)
    o_nrm, _ = nrm.reset(seed=3)
    first = o_raw.astype(float) / OBS_SCALE
    np.testing.assert_allclose(o_nrm, first, rtol=1e-6)
    assert abs(first[0]) > 1.0 and np.all(np.abs(first) < 3.0)  # e_phi -18 rad -> about -1.8
    rng = np.random.default_rng(0)
    for _ in range(50):
        a = rng.uniform(-1, 1, 3)
        o_raw, r_raw, t1, tr1, i_raw = raw.step(a)
        o_nrm, r_nrm, t2, tr2, i_nrm = nrm.step(a)
        np.testing.assert_array_equal(i_raw["x"], i_nrm["x"])  # the same physics
        assert r_raw == r_nrm and (t1, tr1) == (t2, tr2)
        want = np.clip(o_raw.astype(float) / OBS_SCALE, -OBS_CLIP, OBS_CLIP)
        np.testing.assert_allclose(o_nrm, want, rtol=1e-6, atol=1e-7)
        assert nrm.observation_space.contains(o_nrm)


def test_large_values_are_clipped_to_the_bounds():
    env = TelescopicCraneEnv(observation="normalized")
    x0 = env.reset(seed=0)[1]["x"].copy()
    x0[5] = 100.0  # phi_dot 100 rad/s = 20 scales
    obs, _ = env.reset(options={"x0": x0})
    assert obs[5] == OBS_CLIP and env.observation_space.contains(obs)


def test_unknown_observation_is_one_clear_error():
    with pytest.raises(ConfigError, match=r"observation: expected one of \['raw', 'normalized'\]"):
        TelescopicCraneEnv(observation="scaled")
