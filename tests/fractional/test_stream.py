"""Streaming operators: fast vs exact history, limits, first sample, purity, numba use."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.special import gamma

from telecrane.errors import ConfigError
from telecrane.fractional import (
    CaputoDerivative,
    FractionalIntegral,
    RiemannLiouvilleDerivative,
    evaluate,
    mittag_leffler,
    stream,
    stream_step_nb,
)

from ..support.convergence import eoc

H = 1e-3
N_LONG = 45_000


def _signals(n: int, h: float) -> np.ndarray:
    """Smooth, sign-switching (like sgn(e)) and chattering (random sign) channels."""
    t = np.arange(n) * h
    rng = np.random.default_rng(1)
    smooth = np.sin(3.0 * t) + 0.3 * np.cos(7.0 * t) + 0.2
    switching = np.sign(np.sin(2 * np.pi * 0.7 * t + 0.3))
    chatter = np.sign(np.sin(37.0 * t) + 0.8 * rng.standard_normal(n))
    return np.stack([smooth, switching, chatter], axis=1)


OPS_LONG = (
    [CaputoDerivative(nu) for nu in (0.1, 0.2, 0.5, 0.9, 0.95)]
    + [RiemannLiouvilleDerivative(nu) for nu in (0.1, 0.2, 0.5, 0.9, 0.95)]
    + [FractionalIntegral(mu) for mu in (1.05, 1.1, 1.5, 1.8, 1.9)]
)


@pytest.mark.parametrize("op", OPS_LONG, ids=repr)
def test_fast_history_matches_exact_45000_steps(op):
    """Fast (SOE) vs exact full history, 45,000 steps, 3 signals: 1e-10 of the signal scale.

    The exact full history is evaluated here by the whole-signal method (the same convolution
    sum, by FFT); ``test_exact_stream_equals_whole_signal`` ties the two exact paths together.
    """
    f = _signals(N_LONG, H)
    exact = evaluate(op, f, H)
    fast = stream(op, H, 3, N_LONG, history="fast", tol=1e-12).run(f)
    scale = np.max(np.abs(exact), axis=0)
    err = np.max(np.abs(fast - exact), axis=0)
    rel = err / scale
    assert np.all(rel < 1e-10), f"{op}: max |fast - exact| / scale per channel = {rel}"


def test_exact_stream_equals_whole_signal_45000():
    op = CaputoDerivative(0.9)
    f = _signals(N_LONG, H)[:, 1:2]
    s = stream(op, H, 1, N_LONG, history="exact")
    out = s.run(f)
    ref = evaluate(op, f, H)
    err = np.max(np.abs(out - ref)) / np.max(np.abs(ref))
    assert err < 1e-12, f"exact stream vs whole signal: max rel diff {err:.3e}"


@pytest.mark.parametrize(
    "op",
    [
        CaputoDerivative(0.3),
        CaputoDerivative(1.0),
        RiemannLiouvilleDerivative(0.0),
        RiemannLiouvilleDerivative(0.7),
        FractionalIntegral(0.4),
        FractionalIntegral(1.0),
        FractionalIntegral(1.6),
        FractionalIntegral(2.0),
        FractionalIntegral(2.7),
    ],
    ids=repr,
)
@pytest.mark.parametrize("history", ["exact", "fast"])
def test_stream_equals_whole_signal(op, history):
    """The compiled stream against the readable NumPy whole-signal path (1e-12 relative)."""
    if history == "fast" and isinstance(op, FractionalIntegral) and op.mu > 2:
        with pytest.raises(ConfigError, match="mu <= 2"):
            stream(op, 0.01, 3, 3000, history=history)
        return
    f = _signals(3000, 0.01)
    out = stream(op, 0.01, 3, 3000, history=history).run(f)
    ref = evaluate(op, f, 0.01)
    err = np.max(np.abs(out - ref)) / np.max(np.abs(ref))
    assert err < 1e-12, f"{op} {history}: max rel diff {err:.3e}"


@pytest.mark.parametrize("history", ["exact", "fast"])
def test_integer_limits_are_exact(history):
    n, h = 2000, 0.01
    f = _signals(n, h)
    t = np.arange(n) * h
    np.testing.assert_array_equal(evaluate(RiemannLiouvilleDerivative(0.0), f, h), f)
    # nu = 1 Caputo: backward difference (f_k - f_{k-1}) / h, 0 at k = 0
    out = stream(CaputoDerivative(1.0), h, 3, n, history=history).run(f)
    bd = np.vstack([np.zeros((1, 3)), np.diff(f, axis=0) / h])
    assert np.max(np.abs(out - bd)) <= 1e-12 * np.max(np.abs(bd))
    # nu = 1 Riemann-Liouville: the same with f_{-1} = 0, i.e. f_0 / h at k = 0
    out = stream(RiemannLiouvilleDerivative(1.0), h, 3, n, history=history).run(f)
    bd[0] = f[0] / h
    assert np.max(np.abs(out - bd)) <= 1e-12 * np.max(np.abs(bd))
    # nu = 0 Riemann-Liouville: the identity
    out = stream(RiemannLiouvilleDerivative(0.0), h, 3, n, history=history).run(f)
    np.testing.assert_array_equal(out, f)
    # mu = 1: cumulative trapezoid
    out = stream(FractionalIntegral(1.0), h, 3, n, history=history).run(f)
    ct = cumulative_trapezoid(f, t, axis=0, initial=0.0)
    assert np.max(np.abs(out - ct)) < 1e-12 * np.max(np.abs(ct)), np.max(np.abs(out - ct))


def test_first_sample_values():
    f0 = np.array([2.0, -1.0, 0.5])
    for nu in (0.1, 0.2, 0.9):
        _, v = stream(CaputoDerivative(nu), H, 3, 10).step(
            stream(CaputoDerivative(nu), H, 3, 10).init(), f0
        )
        assert np.all(v == 0.0)
        s = stream(RiemannLiouvilleDerivative(nu), H, 3, 10)
        _, v = s.step(s.init(), f0)
        np.testing.assert_allclose(v, f0 * H**-nu / gamma(2 - nu), rtol=1e-14)
    # nu = 0.1 and 0.2 at h = 1e-3: about 2x and 4x the first sample (spec section 4)
    for nu, ratio in ((0.1, 2.0), (0.2, 4.0)):
        s = stream(RiemannLiouvilleDerivative(nu), H, 1, 10)
        _, v = s.step(s.init(), np.array([1.0]))
        assert abs(v[0] / ratio - 1) < 0.1, v
    s = stream(FractionalIntegral(1.5), H, 3, 10)
    _, v = s.step(s.init(), f0)
    assert np.all(v == 0.0)


@pytest.mark.parametrize("nu", [0.1, 0.2, 0.5])
def test_rl_stream_converges_with_order_2_minus_nu(nu):
    """RL of f = 1 + sin t at t = 1: t^-nu / Gamma(1-nu) + t^(1-nu) E_{2,2-nu}(-t^2)."""
    exact = 1.0 / gamma(1 - nu) + float(mittag_leffler(-1.0, 2.0, 2.0 - nu))
    hs = np.array([1 / 20, 1 / 40, 1 / 80, 1 / 160, 1 / 320])
    errs = []
    for h in hs:
        n = round(1 / h) + 1
        t = np.arange(n) * h
        out = stream(RiemannLiouvilleDerivative(nu), h, 1, n, history="fast").run(1 + np.sin(t))
        errs.append(abs(out[-1] - exact))
    slope = eoc(hs, errs)
    assert abs(slope - (2 - nu)) < 0.2, f"nu={nu}: EOC {slope:.3f}, errors {errs}"


def test_step_is_pure_and_state_restarts():
    f = _signals(600, 0.01)
    s = stream(FractionalIntegral(1.5), 0.01, 3, 600)
    st = s.init()
    for k in range(300):
        st, _ = s.step(st, f[k])
    saved = st.copy()
    before = [a.copy() for a in st]
    outs_a = []
    st_a = st
    for k in range(300, 600):
        st_a, v = s.step(st_a, f[k])
        outs_a.append(v)
    for a, b in zip(before, st):
        np.testing.assert_array_equal(a, b)  # the input state was not modified
    st_b = saved
    outs_b = []
    for k in range(300, 600):
        st_b, v = s.step(st_b, f[k])
        outs_b.append(v)
    np.testing.assert_array_equal(np.array(outs_a), np.array(outs_b))
    np.testing.assert_array_equal(np.array(outs_a), s.run(f)[300:])


@numba.njit(cache=True)
def _two_operators(p1, s1, p2, s2, f, out):
    tmp = np.empty(f.shape[1])
    for k in range(f.shape[0]):
        stream_step_nb(p1, s1, f[k], tmp)
        stream_step_nb(p2, s2, tmp, out[k])


def test_kernel_callable_from_njit_code():
    """The controller's use: two operators chained inside one @njit function."""
    n, h = 2000, 0.01
    f = _signals(n, h)
    a = stream(CaputoDerivative(0.9), h, 3, n)
    b = stream(RiemannLiouvilleDerivative(0.2), h, 3, n)
    out = np.empty_like(f)
    _two_operators(a.params, a.init(), b.params, b.init(), f, out)
    ref = evaluate(RiemannLiouvilleDerivative(0.2), evaluate(CaputoDerivative(0.9), f, h), h)
    err = np.max(np.abs(out - ref)) / np.max(np.abs(ref))
    assert err < 1e-10, err


def test_soe_sizes_reported():
    s = stream(CaputoDerivative(0.9), H, 1, N_LONG)
    assert 0 < s.n_exp <= 130 and s.soe_error <= 1e-12, (s.n_exp, s.soe_error)
    assert stream(CaputoDerivative(1.0), H, 1, 100).n_exp == 0
    assert stream(CaputoDerivative(0.9), H, 1, 100, history="exact").n_exp == 0


def test_bad_input_is_refused():
    s = stream(CaputoDerivative(0.5), H, 2, 3)
    st = s.init()
    with pytest.raises(ConfigError, match=r"shape \(2,\)"):
        s.step(st, np.zeros(3))
    with pytest.raises(ConfigError, match="finite"):
        s.step(st, np.array([1.0, math.nan]))
    for _ in range(3):
        st, _ = s.step(st, np.zeros(2))
    with pytest.raises(ConfigError, match="n_max"):
        s.step(st, np.zeros(2))
    with pytest.raises(ValueError, match="n_max"):
        stream_step_nb(s.params, st, np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match="non-finite"):
        stream_step_nb(s.params, s.init(), np.array([np.inf, 0.0]), np.zeros(2))
    with pytest.raises(ValueError, match="shape"):
        stream_step_nb(s.params, s.init(), np.zeros(3), np.zeros(3))
    for kwargs in (
        {"h": 0.0},
        {"h": -1e-3},
        {"n_channels": 0},
        {"n_max": 0},
        {"history": "slow"},
        {"tol": 0.0},
    ):
        args = {"h": H, "n_channels": 1, "n_max": 10, "history": "fast", "tol": 1e-12} | kwargs
        with pytest.raises(ConfigError):
            stream(CaputoDerivative(0.5), **args)
    with pytest.raises(ConfigError, match="expected a CaputoDerivative"):
        stream(0.5, H, 1, 10)
    with pytest.raises(ConfigError, match=r"\(n, 2\)"):
        s.run(np.zeros((2, 3)))


@pytest.mark.parametrize("tol", [1e-6, 1e-9, 1e-12])
def test_requested_tolerance_controls_the_error(tol):
    """The fast history's difference from the exact one follows the requested kernel tolerance."""
    n = 20_000
    f = _signals(n, H)
    op = CaputoDerivative(0.5)
    exact = evaluate(op, f, H)
    s = stream(op, H, 3, n, history="fast", tol=tol)
    rel = np.max(np.abs(s.run(f) - exact)) / np.max(np.abs(exact))
    assert rel <= tol, f"tol={tol}: max rel diff {rel:.3e} with {s.n_exp} exponentials"
    assert s.soe_error <= tol
    if tol >= 1e-9:
        assert s.n_exp < stream(op, H, 3, n, history="fast", tol=1e-12).n_exp


@pytest.mark.parametrize("op", [FractionalIntegral(1.1), CaputoDerivative(0.9)], ids=repr)
def test_fast_history_sums_are_flushed_before_they_turn_subnormal(op):
    """A sum no longer fed decays by d_i per sample; below FLUSH_BELOW it is zeroed every
    FLUSH_EVERY samples, so it never lingers in the subnormal range (x86: ~100x slower).

    The signal: tiny values that enter the sums (above FLUSH_BELOW), then zeros for 6,000
    samples; the output stays that of the exact history.
    """
    from telecrane.fractional.stream import FLUSH_BELOW, FLUSH_EVERY

    n = 6_000
    f = np.zeros((n, 1))
    f[:40, 0] = 1e-190 * (1.0 + np.arange(40))
    s = stream(op, H, 1, n, history="fast")
    st, out = s.init(), np.empty((n, 1))
    below = 0
    for k in range(n):
        st, out[k] = s.step(st, f[k])
        sums = np.concatenate([st.U.ravel(), st.V.ravel()])
        tiny = (sums != 0.0) & (np.abs(sums) < FLUSH_BELOW)
        below += int(tiny.any())
        if k % FLUSH_EVERY == FLUSH_EVERY - 1:
            assert not tiny.any(), f"sample {k}: {tiny.sum()} sums below {FLUSH_BELOW:g}"
    assert below > 0  # the case does reach the threshold between flushes
    assert not (np.abs(st.U) < np.finfo(float).tiny)[st.U != 0].any()
    exact = stream(op, H, 1, n, history="exact").run(f)
    scale = np.max(np.abs(exact))
    assert np.max(np.abs(out - exact)) <= 1e-10 * scale + 1e-190
