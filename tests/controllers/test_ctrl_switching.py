"""Switching functions (Remark 1) and the chattering measures."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from telecrane.controllers import (
    SWITCHING,
    chattering_index,
    highpass_power,
    switch,
    total_variation_rate,
)
from telecrane.controllers.switching import switch_scalar_nb, switching_code
from telecrane.errors import ConfigError

S = np.concatenate([-np.logspace(-6, 2, 40), [0.0], np.logspace(-6, 2, 40)])


@pytest.mark.parametrize("kind", ["sat", "tanh", "sigmoid"])
def test_smooth_switching_tends_to_sign(kind):
    """On |s| >= d the distance to sgn(s) is 0 (sat, phi <= d), 1 - tanh(d/phi) (tanh) and
    phi / (d + phi) (sigmoid): it shrinks to 0 as the boundary phi -> 0."""
    d = 1e-3
    s = S[np.abs(S) >= d]
    errs = []
    for phi in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6):
        errs.append(np.max(np.abs(switch(s, kind, phi) - np.sign(s))))
    assert all(b <= a for a, b in itertools.pairwise(errs)), errs
    expected_last = {"sat": 0.0, "tanh": 1 - np.tanh(d / 1e-6), "sigmoid": 1e-6 / (d + 1e-6)}
    assert errs[-1] <= expected_last[kind] + 1e-15, (kind, errs[-1])
    assert errs[-1] < 1.1e-3


@pytest.mark.parametrize("kind", SWITCHING)
def test_switching_properties_and_compiled_twin(kind):
    phi = None if kind == "sign" else 0.01
    v = switch(S, kind, phi)
    assert np.all(np.abs(v) <= 1.0)
    np.testing.assert_array_equal(switch(-S, kind, phi), -v)  # odd
    assert switch(np.zeros(1), kind, phi)[0] == 0.0
    code = switching_code(kind)
    nb = np.array([switch_scalar_nb(code, s, 0.01) for s in S])
    np.testing.assert_allclose(nb, v, rtol=1e-15, atol=0)


def test_switching_bad_input():
    with pytest.raises(ConfigError, match="expected one of"):
        switch(S, "signum")
    with pytest.raises(ConfigError, match="no boundary"):
        switch(S, "sign", 0.1)
    with pytest.raises(ConfigError, match="boundary > 0"):
        switch(S, "tanh", 0.0)


def test_total_variation_of_known_signals():
    Ts = 1e-3
    n = 1001
    t = np.arange(n) * Ts
    A = 7.5
    square = A * (-1.0) ** np.arange(n)  # chattering every sample: 2A/Ts
    ramp = 3.0 * t  # smooth: its slope
    u = np.column_stack([square, ramp, np.zeros(n)])
    tv = total_variation_rate(t, u)
    np.testing.assert_allclose(tv, [2 * A / Ts, 3.0, 0.0], rtol=1e-12)
    np.testing.assert_allclose(chattering_index(t, u), tv, rtol=0)


def test_highpass_power_of_known_signal():
    Ts = 1e-3
    n = 2000  # 2 s: whole periods of both tones
    t = np.arange(n) * Ts
    A, B = 4.0, 100.0
    u = B * np.sin(2 * np.pi * 0.5 * t) + A * np.sin(2 * np.pi * 100.0 * t)
    p = highpass_power(t, u, cutoff=10.0)
    np.testing.assert_allclose(p, A**2 / 2, rtol=1e-10)
    np.testing.assert_allclose(chattering_index(t, u[:, None], "hf", 10.0), [A**2 / 2], rtol=1e-10)


def test_chattering_bad_input():
    with pytest.raises(ConfigError, match="one row per time sample"):
        total_variation_rate(np.arange(5.0), np.zeros((4, 3)))
    with pytest.raises(ConfigError, match="strictly increasing"):
        total_variation_rate(np.array([0.0, 1.0, 1.0]), np.zeros(3))
    with pytest.raises(ConfigError, match="method"):
        chattering_index(np.arange(5.0), np.zeros(5), method="rms")
