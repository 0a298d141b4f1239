"""Streaming fractional operators: one sample in, one value out, many channels at once.

Every streamed operator is the discrete convolution of :mod:`.weights`::

    out_k = C * ( sum_{m=0}^{k} omega_m g_{k-m} + e_k f_0 ),        g_0 = 0

(L1 for the Caputo and Riemann-Liouville derivatives, product trapezoidal for ``I^mu``), with
two histories behind one interface:

* ``history="exact"``: the full sum, O(k) per step, the reference.
* ``history="fast"``: the last ``L`` terms exactly (``L = 1`` for L1, ``L = 2`` for the
  product-trapezoidal rule) and the older ones through a sum-of-exponentials approximation of
  the kernel (:func:`.soe.soe_power_kernel`, relative error ``tol`` on ``[1, n_max + 1]`` grid
  steps), Jiang et al. (2017) "fast L1"::

      omega_m ~= sum_i exp(-sigma_i m) (w0_i + w1_i m),     m >= L

  so that the history is carried by the recurrences (per exponential and channel)::

      U_i(k) = exp(-sigma_i) U_i(k-1) + exp(-sigma_i L) g_{k-L}
      V_i(k) = exp(-sigma_i) (V_i(k-1) + U_i(k-1)) + L exp(-sigma_i L) g_{k-L}

  ``V`` (the first moment) is needed only for ``I^mu`` with ``1 < mu <= 2``, whose kernel
  ``x^(mu-1) = x * x^(mu-2)`` grows; for the others ``w1 = 0`` and ``V`` is empty. The weights
  follow from the kernel's SOE by integrating each exponential exactly over the stencil:
  L1: ``omega_m = (1-nu) int_0^1 (m+u)^-nu du``; product trapezoidal:
  ``omega_m = mu (mu+1) int_{-1}^{1} (1-|u|) (m+u)^(mu-1) du``.

The value at ``k = 0`` is 0 for Caputo and ``I^mu``; for Riemann-Liouville it is
``f_0 h^-nu / Gamma(2 - nu)`` (the mean of ``f_0 t^-nu / Gamma(1-nu)`` over the first step),
and for ``k >= 1`` the singular term ``f_0 t_k^-nu / Gamma(1 - nu)`` is added exactly.

Numba use: ``stream_step_nb(params, state, f, out)`` is one ``@njit`` kernel for every
operator and both histories (dispatch on ``params.kind`` and ``params.history``); ``params`` and
``state`` are NamedTuples of float64/int64 arrays and scalars, the step counter is the
length-1 array ``state.k`` so the state mutates in place. :meth:`Stream.step` copies the state
and calls the kernel (pure).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numba
import numpy as np

from telecrane.errors import ConfigError
from telecrane.fractional.operators import (
    CaputoDerivative,
    FractionalIntegral,
    FractionalOperator,
    RiemannLiouvilleDerivative,
)
from telecrane.fractional.soe import soe_power_kernel
from telecrane.fractional.weights import (
    l1_extra,
    l1_scale,
    l1_weights,
    pt_endpoint,
    pt_scale,
    pt_weights,
)

__all__ = [
    "KIND_CAPUTO",
    "KIND_INTEGRAL",
    "KIND_RL",
    "Stream",
    "StreamParams",
    "StreamState",
    "stream",
    "stream_step_nb",
]

KIND_CAPUTO = 0
KIND_RL = 1
KIND_INTEGRAL = 2
KIND_IDENTITY = 3  # D_RL^0: the identity, exactly
HISTORY_EXACT = 0
HISTORY_FAST = 1
#: Fast history: a sample of magnitude below this enters the exponential sums as zero, and
#: every :data:`FLUSH_EVERY` samples a sum below it is set to zero (either would otherwise
#: decay through the slow subnormal range, ~100 cycles per operation on x86; its
#: contribution to an output is < ~1e-190).
FLUSH_BELOW = 1e-200
#: Period [samples] of the flush of the exponential sums (:func:`_flush_sums_nb`).
FLUSH_EVERY = 64


class StreamParams(NamedTuple):
    """Packed, immutable parameters of a stream (numba-compatible)."""

    kind: int
    """operator: 0 Caputo (L1), 1 Riemann-Liouville (L1), 2 fractional integral (trapezoidal),
    3 identity (Riemann-Liouville of order 0)"""
    history: int
    """0 exact full history, 1 fast (sum of exponentials)"""
    n_channels: int
    """number of channels c"""
    n_max: int
    """number of samples the stream takes"""
    lag: int
    """L: number of most recent convolution terms summed exactly by the fast history"""
    scale: float
    """C: overall factor (h^-nu / Gamma(2-nu) or h^mu / Gamma(mu+2)), units s^-order"""
    omega: np.ndarray
    """(n_max,) convolution weights omega_m"""
    extra: np.ndarray
    """(n_max,) weights e_k of the first sample f_0"""
    decay: np.ndarray
    """(n_exp,) exp(-sigma_i)"""
    decay_lag: np.ndarray
    """(n_exp,) exp(-sigma_i L)"""
    w0: np.ndarray
    """(n_exp,) SOE weights on U"""
    w1: np.ndarray
    """(n_exp,) SOE weights on V (first moment); all zero unless 1 < mu <= 2"""
    moment: int
    """1 if the first-moment recurrence V is used, else 0"""


class StreamState(NamedTuple):
    """Mutable-in-place state of a stream; every field is an array (copy with ``.copy()``)."""

    k: np.ndarray
    """(1,) int64: number of samples taken so far"""
    f0: np.ndarray
    """(c,) first sample"""
    fprev: np.ndarray
    """(c,) previous sample"""
    buf: np.ndarray
    """(n_buf, c) convolution inputs g: all of them (exact) or a ring of the last L (fast)"""
    U: np.ndarray
    """(n_exp, c) exponential history sums (fast; empty for exact)"""
    V: np.ndarray
    """(n_exp or 0, c) first-moment sums (fast, 1 < mu <= 2 only)"""

    def copy(self) -> StreamState:
        """Deep copy (every array copied)."""
        return StreamState(*(a.copy() for a in self))


@numba.njit(cache=True)
def _history_nb(params, state, r):  # pragma: no cover - compiled
    """Fast history: move ``g_{k-L}`` (ring slot ``r``) into the exponential sums U (and V).

    A sample below :data:`FLUSH_BELOW` enters them as zero (see :func:`_flush_sums_nb` for the
    sums themselves).
    """
    buf = state.buf
    U = state.U
    V = state.V
    c_n = params.n_channels
    lag = params.lag
    n_exp = params.decay.shape[0]
    for c in range(c_n):
        if abs(buf[r, c]) < FLUSH_BELOW:
            buf[r, c] = 0.0
    if params.moment == 1:
        for i in range(n_exp):
            d = params.decay[i]
            dl = params.decay_lag[i]
            for c in range(c_n):
                gl = buf[r, c]
                u_old = U[i, c]
                U[i, c] = d * u_old + dl * gl
                V[i, c] = d * (V[i, c] + u_old) + lag * dl * gl
    else:
        for i in range(n_exp):
            d = params.decay[i]
            dl = params.decay_lag[i]
            for c in range(c_n):
                U[i, c] = d * U[i, c] + dl * buf[r, c]


@numba.njit(cache=True)
def _flush_sums_nb(U, V):  # pragma: no cover - compiled
    """Set every exponential sum below :data:`FLUSH_BELOW` to zero (in place).

    A sum that is fed no more decays by ``d_i`` per sample; for the slow exponentials
    (``d_i = 1 - 2e-5``) that is a third of a million samples through the subnormal range,
    where x86 arithmetic is ~100 times slower. Run every :data:`FLUSH_EVERY` samples (cheap),
    a sum is zeroed soon after it crosses the threshold, long before it could reach 1e-308.
    """
    for i in range(U.shape[0]):
        for c in range(U.shape[1]):
            if abs(U[i, c]) < FLUSH_BELOW:
                U[i, c] = 0.0
    for i in range(V.shape[0]):
        for c in range(V.shape[1]):
            if abs(V[i, c]) < FLUSH_BELOW:
                V[i, c] = 0.0


@numba.njit(cache=True)
def stream_step_nb(params, state, f, out):  # pragma: no cover - compiled
    """Take sample ``f`` (c,) into ``state`` (in place) and write the operator's value to ``out``.

    Raises ValueError if the stream already took ``n_max`` samples, if ``f`` or ``out`` have
    the wrong length or if a sample is not finite.
    """
    c_n = params.n_channels
    if f.shape[0] != c_n or out.shape[0] != c_n:
        raise ValueError("stream_step_nb: f and out must have shape (n_channels,)")
    k = state.k[0]
    if k >= params.n_max:
        raise ValueError(
            "stream_step_nb: the stream took n_max samples; build it with a larger n_max"
        )
    for c in range(c_n):
        if not np.isfinite(f[c]):
            raise ValueError("stream_step_nb: non-finite sample (NaN or inf)")
    buf = state.buf
    if k == 0:
        for c in range(c_n):
            state.f0[c] = f[c]
    if params.kind == KIND_IDENTITY:
        for c in range(c_n):
            out[c] = f[c]
            state.fprev[c] = f[c]
        state.k[0] = k + 1
        return
    diff = params.kind != KIND_INTEGRAL
    omega = params.omega
    if params.history == HISTORY_EXACT:
        for c in range(c_n):
            if k == 0:
                buf[0, c] = 0.0
            elif diff:
                buf[k, c] = f[c] - state.fprev[c]
            else:
                buf[k, c] = f[c]
            out[c] = 0.0
        for m in range(k):  # m = k (g_0 = 0) contributes nothing
            w = omega[m]
            row = k - m
            for c in range(c_n):
                out[c] += w * buf[row, c]
    else:
        lag = params.lag
        r = k % lag
        U = state.U
        V = state.V
        n_exp = params.decay.shape[0]
        _history_nb(params, state, r)
        for c in range(c_n):
            if k == 0:
                g = 0.0
            elif diff:
                g = f[c] - state.fprev[c]
            else:
                g = f[c]
            buf[r, c] = g
            out[c] = 0.0
        mloc = min(k, lag - 1)
        for m in range(mloc + 1):
            w = omega[m]
            row = (k - m) % lag
            for c in range(c_n):
                out[c] += w * buf[row, c]
        for i in range(n_exp):
            w0 = params.w0[i]
            for c in range(c_n):
                out[c] += w0 * U[i, c]
        if params.moment == 1:
            for i in range(n_exp):
                w1 = params.w1[i]
                for c in range(c_n):
                    out[c] += w1 * V[i, c]
        if k % FLUSH_EVERY == FLUSH_EVERY - 1:  # after this sample's terms, as in tc_stream.c
            _flush_sums_nb(U, V)
    e = params.extra[k]
    s = params.scale
    for c in range(c_n):
        out[c] = s * (out[c] + e * state.f0[c])
        state.fprev[c] = f[c]
    state.k[0] = k + 1


def _phi_rect(sigma: np.ndarray) -> np.ndarray:
    """``int_0^1 exp(-sigma u) du`` (1 at sigma = 0)."""
    out = np.ones_like(sigma)
    nz = sigma > 0
    out[nz] = -np.expm1(-sigma[nz]) / sigma[nz]
    return out


def _hat_moments(sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hat-function moments ``A, B = int_{-1}^{1} (1-|u|) (1, u) e^{-sigma u} du``."""
    A = np.empty_like(sigma)
    B = np.empty_like(sigma)
    small = sigma < 2.0
    s = sigma[small]
    # series: A = sum_n 2 s^(2n) / (2n+2)!,  B = -A' = -sum_{n>=1} 4n s^(2n-1) / (2n+2)!
    a = np.zeros_like(s)
    b = np.zeros_like(s)
    for n in range(24, -1, -1):
        fact = math.factorial(2 * n + 2)
        a = a + 2.0 * s ** (2 * n) / fact
        if n >= 1:
            b = b - 4.0 * n * s ** (2 * n - 1) / fact
    A[small] = a
    B[small] = b
    s = sigma[~small]
    A[~small] = 2.0 * (np.cosh(s) - 1.0) / s**2
    B[~small] = 4.0 * (np.cosh(s) - 1.0) / s**3 - 2.0 * np.sinh(s) / s**2
    return A, B


class Stream:
    """A streaming fractional operator over ``n_channels`` channels (see module docstring).

    Build with :func:`stream`. ``init()`` gives the zero state, ``step(state, f_k)`` is pure.
    """

    def __init__(
        self,
        op: FractionalOperator,
        h: float,
        n_channels: int,
        n_max: int,
        history: str,
        tol: float,
        params: StreamParams,
        soe_error: float,
    ) -> None:
        self.op = op
        self.h = h
        self.n_channels = n_channels
        self.n_max = n_max
        self.history = history
        self.tol = tol
        self.params = params
        self.soe_error = soe_error
        """measured relative error of the kernel's SOE on [1, n_max + 1] (0 for exact)"""

    @property
    def n_exp(self) -> int:
        """Number of exponentials of the fast history (0 for exact)."""
        return int(self.params.decay.shape[0]) if self.history == "fast" else 0

    def __repr__(self) -> str:
        return (
            f"Stream({self.op!r}, h={self.h!r}, n_channels={self.n_channels}, "
            f"n_max={self.n_max}, history={self.history!r}, n_exp={self.n_exp})"
        )

    def init(self) -> StreamState:
        """The state before the first sample."""
        p = self.params
        c = self.n_channels
        n_exp = p.decay.shape[0]
        n_buf = p.n_max if p.history == HISTORY_EXACT else p.lag
        return StreamState(
            k=np.zeros(1, dtype=np.int64),
            f0=np.zeros(c),
            fprev=np.zeros(c),
            buf=np.zeros((n_buf, c)),
            U=np.zeros((n_exp, c)),
            V=np.zeros((n_exp if p.moment else 0, c)),
        )

    def step(self, state: StreamState, f_k) -> tuple[StreamState, np.ndarray]:
        """Take sample ``f_k`` (shape (c,), or a scalar when c = 1); return (new state, value).

        ``value[c] = (op f_c)(t_k)`` from the samples ``f_0..f_k``; the input state is not
        modified.
        """
        f = np.asarray(f_k, dtype=float)
        if f.ndim == 0 and self.n_channels == 1:
            f = f.reshape(1)
        if f.shape != (self.n_channels,):
            raise ConfigError(
                f"Stream.step: expected a sample of shape ({self.n_channels},), got shape "
                f"{f.shape}; pass one value per channel"
            )
        if not np.all(np.isfinite(f)):
            raise ConfigError(
                f"Stream.step: expected finite samples, got {f}; check the signal for NaN/inf"
            )
        if int(state.k[0]) >= self.n_max:
            raise ConfigError(
                f"Stream.step: the stream was built for n_max={self.n_max} samples and took them "
                "all; build it with a larger n_max"
            )
        new = state.copy()
        out = np.empty(self.n_channels)
        stream_step_nb(self.params, new, np.ascontiguousarray(f), out)
        return new, out

    def run(self, f) -> np.ndarray:
        """Stream a whole signal ``f`` of shape (n,) or (n, c) from the zero state (convenience)."""
        arr = np.asarray(f, dtype=float)
        squeeze = arr.ndim == 1
        if squeeze:
            arr = arr[:, None]
        if arr.ndim != 2 or arr.shape[1] != self.n_channels:
            raise ConfigError(
                f"Stream.run: expected shape (n, {self.n_channels}), got {np.shape(f)}"
            )
        if arr.shape[0] > self.n_max:
            raise ConfigError(
                f"Stream.run: {arr.shape[0]} samples exceed n_max={self.n_max}; build a larger "
                "stream"
            )
        if not np.all(np.isfinite(arr)):
            raise ConfigError("Stream.run: expected finite samples, got NaN or inf")
        out = _run_nb(self.params, self.init(), np.ascontiguousarray(arr))
        return out[:, 0] if squeeze else out


@numba.njit(cache=True)
def _run_nb(params, state, f):  # pragma: no cover - compiled
    n = f.shape[0]
    out = np.empty_like(f)
    for k in range(n):
        stream_step_nb(params, state, f[k], out[k])
    return out


def _validate_common(h, n_channels, n_max, history, tol) -> None:
    if isinstance(h, bool) or not isinstance(h, int | float) or not (math.isfinite(h) and h > 0):
        raise ConfigError(f"stream: expected a step h > 0 (s), got {h!r}")
    for name, v in (("n_channels", n_channels), ("n_max", n_max)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
            raise ConfigError(f"stream: expected {name} an integer >= 1, got {v!r}")
    if history not in ("fast", "exact"):
        raise ConfigError(f"stream: expected history 'fast' or 'exact', got {history!r}")
    if isinstance(tol, bool) or not isinstance(tol, int | float) or not 1e-15 < tol < 1:
        raise ConfigError(f"stream: expected 1e-15 < tol < 1, got {tol!r}")


def stream(
    op: FractionalOperator,
    h: float,
    n_channels: int,
    n_max: int,
    history: Literal["fast", "exact"] = "fast",
    tol: float = 1e-12,
) -> Stream:
    """Build a streaming operator.

    Parameters
    ----------
    op
        :class:`CaputoDerivative` (L1, order 2 - nu), :class:`RiemannLiouvilleDerivative` (L1
        with the exact singular start term, order 2 - nu for t > 0) or
        :class:`FractionalIntegral` (product trapezoidal, order 2).
    h
        Sample period (s), grid ``t_k = k h``.
    n_channels
        Number of channels processed at once.
    n_max
        Number of samples the stream will take (exact preallocates; fast builds its kernel
        approximation for ``[1, n_max + 1]`` steps).
    history
        ``"exact"`` (full sum, O(k) per step) or ``"fast"`` (sum of exponentials, O(1)).
    tol
        Relative accuracy of the fast history's kernel approximation.

    Returns
    -------
    Stream
    """
    _validate_common(h, n_channels, n_max, history, tol)
    h = float(h)
    n_channels = int(n_channels)
    n_max = int(n_max)
    t = _operator_tables(op, h, n_max, history)
    if history == "exact":
        empty = np.zeros(0)
        params = StreamParams(
            t.kind, HISTORY_EXACT, n_channels, n_max, t.lag, t.scale, t.omega, t.extra,
            empty, empty, empty, empty, t.moment,
        )  # fmt: skip
        return Stream(op, h, n_channels, n_max, history, float(tol), params, 0.0)
    sigma, w0, w1, err = _history_weights(t, n_max, float(tol))
    params = StreamParams(
        t.kind, HISTORY_FAST, n_channels, n_max, t.lag, t.scale, t.omega[: max(t.lag, 1)].copy(),
        t.extra, np.exp(-sigma), np.exp(-sigma * t.lag), w0, w1, t.moment,
    )  # fmt: skip
    return Stream(op, h, n_channels, n_max, history, float(tol), params, err)


class _Tables(NamedTuple):
    """The quadrature of one operator: what :func:`stream` packs into its parameters."""

    kind: int
    scale: float
    omega: np.ndarray
    extra: np.ndarray
    lag: int
    beta: float
    moment: int
    order: float  # nu of a derivative, mu of an integral


def _operator_tables(
    op: CaputoDerivative | RiemannLiouvilleDerivative | FractionalIntegral,
    h: float,
    n_max: int,
    history: str,
) -> _Tables:
    """The L1 (derivatives) or product-trapezoidal (integrals) weights of ``op`` on ``n_max``."""
    moment = 0
    if isinstance(op, CaputoDerivative | RiemannLiouvilleDerivative):
        nu = op.nu
        kind = KIND_CAPUTO if isinstance(op, CaputoDerivative) else KIND_RL
        extra = l1_extra(nu, n_max) if kind == KIND_RL else np.zeros(n_max)
        if kind == KIND_RL and nu == 0.0:
            kind = KIND_IDENTITY
        return _Tables(kind, l1_scale(nu, h), l1_weights(nu, n_max), extra, 1, nu, 0, nu)
    if not isinstance(op, FractionalIntegral):
        raise ConfigError(
            "stream: expected a CaputoDerivative, RiemannLiouvilleDerivative or "
            f"FractionalIntegral, got {op!r}"
        )
    mu = op.mu
    if mu <= 1.0:
        beta = 1.0 - mu
    elif mu <= 2.0:
        beta = 2.0 - mu
        moment = 1
    else:
        beta = -1.0
        if history == "fast":
            raise ConfigError(
                f"stream: the fast history supports FractionalIntegral(mu) for 0 < mu <= 2, "
                f"got mu={mu!r}; use history='exact' or compose I^mu = I^1 I^(mu-1)"
            )
    return _Tables(
        KIND_INTEGRAL, pt_scale(mu, h), pt_weights(mu, n_max), pt_endpoint(mu, n_max), 2, beta,
        moment, mu,
    )  # fmt: skip


def _history_weights(
    t: _Tables, n_max: int, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Exponents sigma and weights (w0, w1) of the fast history, and the kernel's error."""
    if t.kind == KIND_IDENTITY or (t.kind != KIND_INTEGRAL and t.order == 1.0):
        # identity, or b_m = 0 for m >= 1 (nu = 1): no history at all
        return np.zeros(0), np.zeros(0), np.zeros(0), 0.0
    soe = soe_power_kernel(t.beta, float(n_max + 1), tol)
    sigma, wk, err = soe.sigma, soe.weight, soe.error
    if t.kind != KIND_INTEGRAL:
        return sigma, (1.0 - t.order) * wk * _phi_rect(sigma), np.zeros_like(sigma), err
    A, B = _hat_moments(sigma)
    c = t.order * (t.order + 1.0)
    if t.moment:
        # (m+u)^(mu-1) = (m+u) (m+u)^-beta:  e^{-sigma m} (m A + B)
        return sigma, c * wk * B, c * wk * A, err
    return sigma, c * wk * A, np.zeros_like(sigma), err
