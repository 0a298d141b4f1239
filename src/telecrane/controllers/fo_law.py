"""The fractional-order sliding law shared by NFOC, the FOC oracle and ``nfoc-robust``.

One source (``docs/controllers.md``): every law of this family evaluates the sliding variable
and the bracket of (43) through :func:`fo_core_nb`, written once::

    f     = q - qd = [ea, eu]                                        (constant targets)
    Da    = D^alpha f     (streaming Caputo; alpha = 1: the measured rates; ``nfoc-robust``
                           with ``derivative_from="rates"``: I^{1-alpha} of the measured rates)
    e     = Da_ea + lam ea + rho eu                                  (25)
    v     = 2 lam Da_ea + lam^2 ea + rho Da_eu + lam rho eu + eta sw(e)
    w     = D^{2(1-alpha)} v  (streaming Riemann-Liouville, docs/model.md#item-17; alpha = 1: v)

The Python entry points (:meth:`OuterOperator.step`, the controllers' ``step`` and
``continuous_form``) copy the state and call the compiled kernels, as
:meth:`telecrane.fractional.Stream.step` does.

The integer ``flags`` array of the compiled parameters is read by name: ``flags[FLAG_ALPHA_ONE]``
and so on (module-level constants, which numba freezes into the kernels at compile time).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numba
import numpy as np

from telecrane.controllers.base import (
    as_matrix,
    as_vector,
    check_alpha,
    check_choice,
    check_positive_float,
    config_to_dict,
    set_field,
)
from telecrane.controllers.switching import (
    SWITCHING,
    resolve_boundary,
    switch_scalar_nb,
    switching_code,
)
from telecrane.crane.kernels import reduced_nb
from telecrane.errors import ConfigError
from telecrane.fractional import Stream, StreamParams, StreamState, stream_step_nb
from telecrane.paper.setup import TABLE2

OUTER: tuple[str, ...] = ("riemann-liouville", "caputo")
HISTORY: tuple[str, ...] = ("fast", "exact")

# ---------------------------------------------------------------------------------------------
# named indices of the compiled ``flags`` (int64) of every fractional-order law
# ---------------------------------------------------------------------------------------------

FLAG_ALPHA_ONE: int = 0
"""1 when alpha = 1: D^alpha is the measured rates and the outer operator the identity."""
FLAG_USE_MODEL: int = 1
"""1 to add the nominal lumped term L_nom to the law (docs/model.md#item-18)."""
FLAG_USE_ESTIMATOR: int = 2
"""1 to use (and adapt) the estimator of the lumped mismatch."""
FLAG_SWITCHING: int = 3
"""Code of the switching function (:func:`telecrane.controllers.switching.switching_code`)."""
FLAG_OUTER_SPLIT: int = 4
"""1 when nu = 2(1 - alpha) > 1: the outer D^nu is d/dt of D^{nu-1} (alpha < 0.5)."""
FLAG_DERIVATIVE_FROM_RATES: int = 5
"""1 when D^alpha f is I^{1-alpha} of the measured rates (``nfoc-robust``), 0: of f."""
N_FLAGS: int = 6
"""Length of the ``flags`` array."""


def fo_flags(
    cfg: FOLawConfig,
    split: bool,
    *,
    use_model: bool = False,
    use_estimator: bool = False,
    rates: bool = False,
) -> np.ndarray:
    """The ``flags`` array (int64, :data:`N_FLAGS`) of a law, filled by name."""
    flags = np.zeros(N_FLAGS, dtype=np.int64)
    flags[FLAG_ALPHA_ONE] = cfg.alpha == 1.0
    flags[FLAG_USE_MODEL] = use_model
    flags[FLAG_USE_ESTIMATOR] = use_estimator
    flags[FLAG_SWITCHING] = switching_code(cfg.switching)
    flags[FLAG_OUTER_SPLIT] = split
    flags[FLAG_DERIVATIVE_FROM_RATES] = rates
    return flags


# ---------------------------------------------------------------------------------------------
# configuration
# ---------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FOLawConfig:
    """Gains shared by the fractional-order laws (NFOC and the FOC oracle), Table 2."""

    alpha: float = 0.9
    """alpha: fractional order of the sliding manifold (25), 0 < alpha <= 1 (-)."""
    lam: tuple[float, ...] = TABLE2["nfoc"]["lam"]
    """lambda = diag(lam): convergence gains of the actuated errors (1/s^alpha)."""
    rho: tuple[tuple[float, ...], ...] = TABLE2["nfoc"]["rho"]
    """rho (3x2): maps eu = [e_s, e_theta] into the actuated channels (1/s^alpha per m/rad)."""
    eta: tuple[float, ...] = TABLE2["nfoc"]["eta"]
    """eta = diag(eta): switching gains (units of e per s^alpha)."""
    outer: str = "riemann-liouville"
    """Outer operator D^{2(1-alpha)}: "riemann-liouville" (docs/model.md#item-17) or "caputo"."""
    history: str = "fast"
    """Fractional histories: "fast" (sum-of-exponentials) or "exact" (full sums)."""
    tol: float = 1e-12
    """Requested tolerance of the fast history's kernel approximation (-)."""
    switching: str = "sign"
    """Switching function of ``eta sw(e)``: one of "sign", "sat", "tanh", "sigmoid"."""
    boundary: float | tuple[float, ...] | None = None
    """Boundary width phi of the smooth switching functions (units of e; None: default)."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        set_field(self, "alpha", check_alpha(cls, self.alpha))
        set_field(self, "lam", as_vector(cls, "lam", self.lam, 3, positive=True))
        set_field(self, "rho", as_matrix(cls, "rho", self.rho, (3, 2), nonnegative=True))
        set_field(self, "eta", as_vector(cls, "eta", self.eta, 3, nonnegative=True))
        check_choice(cls, "outer", self.outer, OUTER)
        if self.outer == "caputo" and self.alpha < 0.5:
            raise ConfigError(
                f"{cls}: outer='caputo' needs 2(1 - alpha) <= 1, i.e. alpha >= 0.5, got "
                f"alpha={self.alpha}; the Riemann-Liouville outer operator covers every alpha."
            )
        check_choice(cls, "history", self.history, HISTORY)
        set_field(self, "tol", check_positive_float(cls, "tol", self.tol))
        if not 1e-15 < self.tol < 1.0:
            raise ConfigError(
                f"{cls}.tol: expected 1e-15 < tol < 1 (relative accuracy of the fast history), "
                f"got {self.tol!r}."
            )
        check_choice(cls, "switching", self.switching, SWITCHING)
        set_field(self, "boundary", resolve_boundary(cls, self.switching, self.boundary))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON/TOML-able) with the registry ``name``."""
        return config_to_dict(self)

    def boundary_array(self) -> np.ndarray:
        """The boundary widths (3,) for the kernels (ones for "sign", where they are unused)."""
        return np.ones(3) if self.boundary is None else np.array(self.boundary)


# ---------------------------------------------------------------------------------------------
# the fractional operators of the law
# ---------------------------------------------------------------------------------------------


class OuterState(NamedTuple):
    """State of :class:`OuterOperator`: its stream and the previous stream output."""

    s: StreamState
    yprev: np.ndarray

    def copy(self) -> OuterState:
        """Independent copy."""
        return OuterState(self.s.copy(), self.yprev.copy())


class OuterOperator:
    """The outer operator ``D^nu`` of (43), ``nu = 2(1 - alpha)`` in [0, 2), on 3 channels.

    ``0 <= nu <= 1``: one stream (Riemann-Liouville, or Caputo for ``outer="caputo"``).
    ``1 < nu < 2`` (alpha < 0.5): ``D_RL^nu = d/dt D_RL^{nu-1}``, the derivative taken as the
    backward difference ``(y_k - y_{k-1}) / Ts`` of the order-(nu - 1) stream, with
    ``y_{-1} = 0`` (v = 0 before t = 0, the Riemann-Liouville convention); first order in Ts.
    At alpha = 1 (nu = 0) the operator is the identity and the law bypasses it.
    """

    def __init__(self, cfg: FOLawConfig, Ts: float, n_max: int) -> None:
        from telecrane.fractional import CaputoDerivative, RiemannLiouvilleDerivative, stream

        nu = 2.0 * (1.0 - cfg.alpha)
        self.nu = nu
        self.split = nu > 1.0
        self.Ts = Ts
        hist = cfg.history
        if cfg.alpha == 1.0:  # unused (identity): a tiny exact stream, only for numba's types
            op, n_max, hist = RiemannLiouvilleDerivative(0.0), 2, "exact"
        elif cfg.outer == "caputo":
            op = CaputoDerivative(nu)
        else:
            op = RiemannLiouvilleDerivative(nu - 1.0 if self.split else nu)
        self.stream: Stream = stream(op, Ts, 3, n_max, history=hist, tol=cfg.tol)

    @property
    def params(self) -> StreamParams:
        """The stream's compiled parameters."""
        return self.stream.params

    def init(self) -> OuterState:
        """The state before the first sample."""
        return OuterState(self.stream.init(), np.zeros(3))

    def step(self, state: OuterState, v: np.ndarray) -> tuple[OuterState, np.ndarray]:
        """Take the bracket ``v`` (3,) at the next sample; return (new state, w (3,)); pure.

        The state is copied and advanced by :func:`outer_step_nb`, the one implementation.
        """
        va = np.ascontiguousarray(v, dtype=float)
        if va.shape != (3,):
            raise ConfigError(f"OuterOperator.step: expected v of shape (3,), got {va.shape}.")
        new = state.copy()
        out = np.zeros(3)
        outer_step_nb(self.params, self.split, 1.0 / self.Ts, new.s, new.yprev, va, out)
        return new, out


@numba.njit(cache=True)
def outer_step_nb(stream_params, split, inv_ts, stream_state, yprev, v, out) -> None:
    """Compiled :meth:`OuterOperator.step` (mutates ``stream_state`` and ``yprev``)."""
    stream_step_nb(stream_params, stream_state, v, out)
    if split:
        for i in range(3):
            y = out[i]
            out[i] = (y - yprev[i]) * inv_ts
            yprev[i] = y


def _n_max(n_steps: int) -> int:
    """Samples the streams are built for: ``n_steps + 1`` (k = 0..n_steps), at least 3 (the
    fast history's kernel approximation needs a range of more than one step)."""
    return max(n_steps + 1, 3)


def _streams(
    cfg: FOLawConfig, Ts: float, n_max: int, need_integral: bool
) -> tuple[Stream, OuterOperator, Stream]:
    """Build the operators (D^alpha stream, :class:`OuterOperator`, I^{2-alpha} stream).

    At alpha = 1 the first two are not used (measured rates; identity) and the integral is not
    used without an estimator; unused ones are still built tiny (numba needs their types).
    """
    from telecrane.fractional import CaputoDerivative, FractionalIntegral, stream

    a = cfg.alpha
    one = a == 1.0
    hist = cfg.history
    # unused operators are built as tiny exact-history streams (same numba types as the fast
    # ones, no kernel approximation to build for a 2-sample range)
    if one:
        da = stream(CaputoDerivative(a), Ts, 5, 2, history="exact")
    else:
        da = stream(CaputoDerivative(a), Ts, 5, n_max, history=hist, tol=cfg.tol)
    outer = OuterOperator(cfg, Ts, n_max)
    if need_integral:
        integ = stream(FractionalIntegral(2.0 - a), Ts, 15, n_max, history=hist, tol=cfg.tol)
    else:
        integ = stream(FractionalIntegral(2.0 - a), Ts, 15, 2, history="exact")
    return da, outer, integ


# ---------------------------------------------------------------------------------------------
# compiled core
# ---------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def sliding_nb(params, f, da, e_out, v_out) -> None:
    """e (25) and the bracket v of (43) from ``f = [ea, eu]`` and ``da = D^alpha f``."""
    lam = params.lam
    rho = params.rho
    code = params.flags[FLAG_SWITCHING]
    for i in range(3):
        rho_eu = rho[i, 0] * f[3] + rho[i, 1] * f[4]
        rho_deu = rho[i, 0] * da[3] + rho[i, 1] * da[4]
        ei = da[i] + lam[i] * f[i] + rho_eu
        e_out[i] = ei
        sw = switch_scalar_nb(code, ei, params.boundary[i])
        v_out[i] = (
            2.0 * lam[i] * da[i]
            + lam[i] * lam[i] * f[i]
            + rho_deu
            + lam[i] * rho_eu
            + params.eta[i] * sw
        )


@numba.njit(cache=True)
def fo_core_nb(params, state, q, dq, f, da, e, v, w3, Meq, Lnom, Jua) -> None:
    """The part of the laws (24) and (43) that NFOC, the FOC oracle and ``nfoc-robust`` share.

    Nominal reduced dynamics (Meq, L_nom, Jua) at (q, dq); errors f = q - qd; D^alpha f
    (measured rates at alpha = 1, streaming Caputo otherwise; ``flags[FLAG_DERIVATIVE_FROM_RATES]``,
    used by ``nfoc-robust``, takes it as I^{1-alpha} of the measured rates); the sliding
    variable e (25) and the bracket v; w = D^{2(1-alpha)} v (identity at alpha = 1,
    Riemann-Liouville otherwise, docs/model.md#item-17). ``params``/``state`` are either law's
    compiled NamedTuples; everything is written in place.
    """
    reduced_nb(params.p, q, dq, Meq, Lnom, Jua)
    for i in range(5):
        f[i] = q[i] - params.qd[i]
    alpha_one = params.flags[FLAG_ALPHA_ONE] == 1
    if alpha_one:
        for i in range(5):
            da[i] = dq[i]
    elif params.flags[FLAG_DERIVATIVE_FROM_RATES] == 1:
        # Caputo from the measured rates: D^alpha f = I^{1-alpha} f' (da_p is I^{1-alpha})
        stream_step_nb(params.da_p, state.da_s, dq, da)
    else:
        stream_step_nb(params.da_p, state.da_s, f, da)
    sliding_nb(params, f, da, e, v)
    if alpha_one:
        for i in range(3):
            w3[i] = v[i]
    else:
        outer_step_nb(
            params.outer_p,
            params.flags[FLAG_OUTER_SPLIT] == 1,
            params.inv_ts,
            state.outer_s,
            state.outer_prev,
            v,
            w3,
        )


@numba.njit(cache=True, inline="always")
def meq_times_nb(Meq, w, i) -> float:
    """Row ``i`` of ``Meq @ w`` (3x3 times 3), summed left to right."""
    return Meq[i, 0] * w[0] + Meq[i, 1] * w[1] + Meq[i, 2] * w[2]
