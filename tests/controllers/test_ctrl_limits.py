"""Actuator limits: saturation and rate limits around any controller."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.controllers import ActuatorLimits, make_controller, with_limits
from telecrane.errors import ConfigError


def test_limits_hold_and_are_active(model, ref, x0, h):
    lim = ActuatorLimits(u_max=(3e5, 3e5, 1e4), du_max=(2e6, 1e7, 5e5), u_min=(0.0, 1e5, 0.0))
    inner = make_controller("smc")
    X = h.smooth_trajectory(ref, 400)
    _, U0, I0 = h.run_numpy(inner, model, ref, x0, X)
    _, U, INFO = h.run_numpy(lim.wrap(inner), model, ref, x0, X)
    lo, hi = lim.bounds
    assert np.all(U >= lo) and np.all(U <= hi)
    du = np.abs(np.diff(U, axis=0))
    assert np.all(du <= np.array(lim.du_max) * h.TS * (1 + 1e-12))
    assert np.any(U != U0), "the limits never acted: the test would prove nothing"
    np.testing.assert_array_equal(INFO, I0)  # info passes through
    # each sample is the raw output, rate-limited around the previous output, then saturated
    d = np.array(lim.du_max) * h.TS
    expect = np.clip(U0[0], lo, hi)
    np.testing.assert_array_equal(U[0], expect)
    for k in range(1, len(U)):
        expect = np.clip(np.clip(U0[k], U[k - 1] - d, U[k - 1] + d), lo, hi)
        np.testing.assert_array_equal(U[k], expect)


def test_wide_limits_change_nothing(model, ref, x0, h):
    inner = make_controller("nfoc", alpha=0.95)
    X = h.smooth_trajectory(ref, 100)
    _, U0, _ = h.run_numpy(inner, model, ref, x0, X)
    _, U1, _ = h.run_numpy(with_limits(inner, ActuatorLimits(u_max=1e12)), model, ref, x0, X)
    assert np.array_equal(U0, U1)
    assert with_limits(inner, None) is inner


def test_u_init_rate_limits_the_first_sample(model, ref, x0):
    lim = ActuatorLimits(du_max=1e3, u_init=(0.0, 0.0, 0.0))
    c = lim.wrap(make_controller("pid"))
    _, u, _ = c.step(c.init(model, ref, x0, 1e-3, 5), 0, 0.0, x0)
    np.testing.assert_allclose(np.abs(u), 1.0, rtol=1e-12)  # 1e3 N/s * 1e-3 s


def test_limits_bad_input(model, ref, x0):
    with pytest.raises(ConfigError, match="u_max"):
        ActuatorLimits(u_max=(1.0, 2.0))
    with pytest.raises(ConfigError, match="> 0"):
        ActuatorLimits(du_max=(1.0, 0.0, 1.0))
    with pytest.raises(ConfigError, match="u_min < u_max"):
        ActuatorLimits(u_max=1.0, u_min=2.0)
    with pytest.raises(ConfigError, match="rate limits"):
        ActuatorLimits(du_max=1.0).wrap(make_controller("smc")).continuous_form(model, ref, x0)
    with pytest.raises(ConfigError, match="already limited"):
        ActuatorLimits(u_max=1.0).wrap(ActuatorLimits(u_max=1.0).wrap(make_controller("smc")))
