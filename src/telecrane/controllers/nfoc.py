"""The neural fractional-order robust adaptive controller (NFOC), eqs. (25), (43), (46)-(48).

Sampled at ``t_k = k Ts`` (spec section 4; ``docs/controllers.md``)::

    ea_k = qa_k - qad,  eu_k = qu_k - qud                              (constant targets)
    Da_k = D^alpha [ea, eu] at t_k      (streaming Caputo, 5 channels; alpha = 1: measured rates)
    e_k  = Da_ea + lam ea + rho eu                                     (25)
    v_k  = 2 lam Da_ea + lam^2 ea + rho Da_eu + lam rho eu + eta sw(e)
    w_k  = D_RL^{2(1-alpha)} v at t_k   (streaming Riemann-Liouville, 3 channels; alpha = 1: v)
    g_k  = g(z_k),  z_k = [ea, eu]                                     (48)
    W_k  = W_0 - beta I^{2-alpha}[ g(z) (Meq^-1 e)^T ] at t_k          (47), 15 channels
    Lhat = W_k^T g_k                                                   (46)
    Ua_k = Jua^-1 [ L_nom(q, dq) + Lhat - Meq(q) w_k ]                 (43) + spec item 18

``sw`` is the switching function (``sgn`` by default, Remark 1). ``lam``, ``eta`` are diagonal
(3,), ``rho`` the 3x2 matrix of Table 2 (spec item 15), ``beta`` diagonal (5,), the RBF has
n = 5 nodes with scalar centres ``c_j`` and widths ``b_j`` (spec items 12-13).

Why the outer operator is Riemann-Liouville (spec item 17; option ``outer="caputo"``): the
design needs ``qa_ddot = D^{2(1-alpha)} V`` with ``V = D^{2 alpha} qa = I^{2-2 alpha} qa_ddot``,
i.e. the *left inverse* of ``I^{2-2 alpha}``, which is the Riemann-Liouville derivative. A
Caputo derivative satisfies ``I^nu D_C^nu v = v - v(0)``: the closed loop becomes
``D^alpha e + lam e = v(0) - eta sgn(e)``, which holds e at e(0); since the crane starts at rest
in static equilibrium, ``w_0 = 0``, the input stays at the holding input and the crane never
leaves its start. The Caputo reading is kept only so that a test can show exactly that.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numba
import numpy as np

from telecrane.controllers._kernels import rbf_nb, solve3_nb
from telecrane.controllers.base import (
    CompiledController,
    ContinuousForm,
    Controller,
    _copy_tuple,
    as_matrix,
    as_vector,
    check_alpha,
    check_bool,
    check_choice,
    check_k,
    check_model,
    check_positive_float,
    config_to_dict,
    set_field,
    validate_run,
    validate_x,
)
from telecrane.controllers.switching import (
    SWITCHING,
    resolve_boundary,
    switch,
    switch_scalar_nb,
    switching_code,
)
from telecrane.crane.kernels import reduced_nb
from telecrane.errors import ConfigError
from telecrane.fractional import stream_step_nb
from telecrane.paper.setup import TABLE2

OUTER: tuple[str, ...] = ("riemann-liouville", "caputo")
HISTORY: tuple[str, ...] = ("fast", "exact")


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
    """Outer operator D^{2(1-alpha)}: "riemann-liouville" (spec item 17) or "caputo"."""
    history: str = "fast"
    """Fractional histories: "fast" (sum-of-exponentials) or "exact" (full sums)."""
    tol: float = 1e-12
    """Requested tolerance of the fast history's kernel approximation (-)."""
    switching: str = "sign"
    """Switching function of ``eta sw(e)``: one of "sign", "sat", "tanh", "sigmoid"."""
    boundary: Any = None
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


@dataclass(frozen=True)
class NFOCConfig(FOLawConfig):
    """Configuration of the neural fractional-order controller (43), (46)-(48); Table 2."""

    name: ClassVar[str] = "nfoc"

    beta: tuple[float, ...] = TABLE2["nfoc"]["beta"]
    """beta = diag(beta): adaptation gains of the 5 RBF nodes, eq. (47) (-)."""
    centres: tuple[float, ...] = TABLE2["nfoc"]["centres"]
    """c_j: scalar centre of node j, used for all 5 inputs z (rad or m; spec item 12)."""
    widths: tuple[float, ...] = TABLE2["nfoc"]["widths"]
    """b_j: width of node j (rad or m; spec item 12)."""
    W0: Any = None
    """W_hat(0) (5x3): initial network weights (N or N m); None = zeros (Table 2)."""
    use_model: bool = True
    """Add the nominal lumped term L_nom of (44) to (43) (spec item 18); False = literal (43)."""
    use_estimator: bool = True
    """Use the RBF estimate Lhat; False sets Lhat = 0 and does not adapt W."""

    def __post_init__(self) -> None:
        super().__post_init__()
        cls = type(self).__name__
        set_field(self, "beta", as_vector(cls, "beta", self.beta, 5, nonnegative=True))
        set_field(self, "centres", as_vector(cls, "centres", self.centres, 5))
        set_field(self, "widths", as_vector(cls, "widths", self.widths, 5, positive=True))
        W0 = np.zeros((5, 3)) if self.W0 is None else self.W0
        set_field(self, "W0", as_matrix(cls, "W0", W0, (5, 3)))
        set_field(self, "use_model", check_bool(cls, "use_model", self.use_model))
        set_field(self, "use_estimator", check_bool(cls, "use_estimator", self.use_estimator))


# ---------------------------------------------------------------------------------------------
# the fractional operators of the law
# ---------------------------------------------------------------------------------------------


class OuterState(NamedTuple):
    """State of :class:`OuterOperator`: its stream and the previous stream output."""

    s: Any
    yprev: np.ndarray

    def copy(self) -> OuterState:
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
        self.stream = stream(op, Ts, 3, n_max, history=hist, tol=cfg.tol)

    @property
    def params(self) -> Any:
        return self.stream.params

    def init(self) -> OuterState:
        return OuterState(self.stream.init(), np.zeros(3))

    def step(self, state: OuterState, v: np.ndarray) -> tuple[OuterState, np.ndarray]:
        """Take the bracket ``v`` (3,) at the next sample; return (new state, w (3,)); pure."""
        s, y = self.stream.step(state.s, v)
        if not self.split:
            return OuterState(s, state.yprev), y
        return OuterState(s, np.array(y)), (y - state.yprev) / self.Ts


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


def _streams(cfg: FOLawConfig, Ts: float, n_max: int, need_integral: bool):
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


class _LawArrays(NamedTuple):
    """Gains of the law as arrays (shared by the NumPy path)."""

    qd: np.ndarray
    lam: np.ndarray
    rho: np.ndarray
    eta: np.ndarray
    boundary: np.ndarray | None


def _law_arrays(cfg: FOLawConfig, ref: np.ndarray) -> _LawArrays:
    return _LawArrays(
        qd=np.array(ref, dtype=float),
        lam=np.array(cfg.lam),
        rho=np.array(cfg.rho),
        eta=np.array(cfg.eta),
        boundary=None if cfg.boundary is None else np.array(cfg.boundary),
    )


def _sliding_numpy(cfg: FOLawConfig, la: _LawArrays, da: np.ndarray, f: np.ndarray):
    """Return (e, v) of eq. (25) and the bracket of (43) from D^alpha[ea, eu] and [ea, eu]."""
    ea, eu = f[:3], f[3:]
    rho_eu = la.rho @ eu
    e = da[:3] + la.lam * ea + rho_eu
    sw = switch(e, cfg.switching, la.boundary)
    v = 2.0 * la.lam * da[:3] + la.lam**2 * ea + la.rho @ da[3:] + la.lam * rho_eu + la.eta * sw
    return e, v


def _fo_core_numpy(ctx: Any, state: Any, q: np.ndarray, dq: np.ndarray):
    """NumPy twin of :func:`fo_core_nb`, shared by NFOC and the FOC oracle; pure.

    Returns ``(f, e, w, da_state, outer_state)``: errors f = q - qd, the sliding variable e
    (25), w = D^{2(1-alpha)} v of the bracket v, and the advanced stream states.
    """
    cfg = ctx.cfg
    f = q - ctx.la.qd
    if cfg.alpha == 1.0:
        da, da_state = dq.copy(), state.da
    else:
        da_state, da = ctx.da_stream.step(state.da, f)
    e, v = _sliding_numpy(cfg, ctx.la, np.asarray(da, dtype=float), f)
    if cfg.alpha == 1.0:
        w, outer_state = v, state.outer
    else:
        outer_state, w = ctx.outer.step(state.outer, v)
    return f, e, w, da_state, outer_state


def rbf(z: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """The RBF vector g(z) of eq. (48), shape (n,): ``exp(-sum_i (z_i - c_j)^2 / (2 b_j^2))``."""
    z = np.asarray(z, dtype=float)
    d2 = np.sum((z[None, :] - np.asarray(centres)[:, None]) ** 2, axis=1)
    return np.exp(-d2 / (2.0 * np.asarray(widths) ** 2))


# ---------------------------------------------------------------------------------------------
# NumPy reference path
# ---------------------------------------------------------------------------------------------


class _NFOCContext(NamedTuple):
    """Immutable context of one run (shared between copies of a state)."""

    cfg: NFOCConfig
    model: Any
    la: _LawArrays
    beta: np.ndarray
    centres: np.ndarray
    widths: np.ndarray
    W0: np.ndarray
    Ts: float
    n_steps: int
    da_stream: Any
    outer: OuterOperator
    int_stream: Any


class NFOCState(NamedTuple):
    """State of the NFOC (NumPy path) after sample ``k - 1``.

    Attributes
    ----------
    ctx
        The run's immutable context (model, gains, stream objects); shared by copies.
    k
        Index of the next sample.
    W
        W_hat at the last sample (5, 3), eq. (47).
    da, outer, integ
        States of D^alpha (5 ch.), the outer D^{2(1-alpha)} (3 ch.; :class:`OuterState`) and
        I^{2-alpha} (15 ch.).
    """

    ctx: _NFOCContext
    k: int
    W: np.ndarray
    da: Any
    outer: Any
    integ: Any

    def copy(self) -> NFOCState:
        """Independent copy (arrays and stream states copied, context shared)."""
        return NFOCState(
            self.ctx, self.k, self.W.copy(), self.da.copy(), self.outer.copy(), self.integ.copy()
        )


class NFOCParams(NamedTuple):
    """Numba-compatible parameters of the compiled NFOC step."""

    p: np.ndarray  # model.packed
    qd: np.ndarray  # (5,)
    lam: np.ndarray  # (3,)
    rho: np.ndarray  # (3, 2)
    eta: np.ndarray  # (3,)
    boundary: np.ndarray  # (3,) (ones for "sign"; unused)
    beta: np.ndarray  # (5,)
    centres: np.ndarray  # (5,)
    inv2b2: np.ndarray  # (5,) 1 / (2 b_j^2)
    W0: np.ndarray  # (5, 3)
    flags: np.ndarray  # int64 [alpha_is_one, use_model, use_estimator, switching code, split]
    inv_ts: float  # 1 / Ts
    da_p: Any
    outer_p: Any
    int_p: Any


class NFOCCompiledState(NamedTuple):
    """Numba-compatible state of the compiled NFOC step (mutated in place)."""

    k: np.ndarray  # int64 (1,): index of the next sample
    W: np.ndarray  # (5, 3)
    da_s: Any
    outer_s: Any
    outer_prev: np.ndarray  # (3,) previous outer stream output (alpha < 0.5 only)
    int_s: Any
    work: np.ndarray  # (64,) scratch: no allocation inside the step
    Meq: np.ndarray  # (3, 3) scratch

    def copy(self) -> NFOCCompiledState:
        """Independent deep copy."""
        return _copy_tuple(self)


class NFOC(Controller):
    """Neural fractional-order robust adaptive controller, eqs. (43), (46)-(48).

    Parameters
    ----------
    config : NFOCConfig, optional
        Gains and options (Table 2 defaults).

    Notes
    -----
    At ``alpha = 1`` every operator reduces to its integer-order twin: ``D^1 ea = dqa`` (the
    measured rates), ``D^0`` is the identity and ``I^1`` the cumulative trapezoid, so the law
    is the integer-order neural controller of spec section 3 (tested as a cross-path).
    """

    config_class = NFOCConfig
    name = "nfoc"

    # -- NumPy path ----------------------------------------------------------------------------
    def init(self, model: Any, ref: Any, x0: Any, Ts: float, n_steps: int) -> NFOCState:
        """Return the initial state for a run of ``n_steps`` samples (see module docstring)."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        da, outer, integ = _streams(cfg, Ts, _n_max(n_steps), cfg.use_estimator)
        ctx = _NFOCContext(
            cfg=cfg,
            model=model,
            la=_law_arrays(cfg, ref),
            beta=np.array(cfg.beta),
            centres=np.array(cfg.centres),
            widths=np.array(cfg.widths),
            W0=np.array(cfg.W0),
            Ts=Ts,
            n_steps=n_steps,
            da_stream=da,
            outer=outer,
            int_stream=integ,
        )
        return NFOCState(ctx, 0, ctx.W0.copy(), da.init(), outer.init(), integ.init())

    def step(
        self, state: NFOCState, k: int, t: float, x: Any
    ) -> tuple[NFOCState, np.ndarray, np.ndarray]:
        """Advance one sample: return ``(new_state, u (3,), info (6,))``; pure."""
        ctx = state.ctx
        cfg = ctx.cfg
        check_k(state.k, k)
        x = validate_x(x)
        q, dq = x[:5], x[5:]
        red = ctx.model.reduced(q, dq)
        Meq = np.asarray(red.Meq, dtype=float)
        f, e, w, da_state, outer_state = _fo_core_numpy(ctx, state, q, dq)
        if cfg.use_estimator:
            g = rbf(f, ctx.centres, ctx.widths)
            Y = np.outer(g, np.linalg.solve(Meq, e))
            int_state, integral = ctx.int_stream.step(state.integ, Y.ravel())
            W = ctx.W0 - ctx.beta[:, None] * np.asarray(integral).reshape(5, 3)
            Lhat = W.T @ g
        else:
            int_state, W, Lhat = state.integ, state.W, np.zeros(3)
        L = Lhat + np.asarray(red.L_nom, dtype=float) if cfg.use_model else Lhat
        u = (L - Meq @ np.asarray(w, dtype=float)) / np.asarray(red.Jua, dtype=float)
        info = np.concatenate([e, Lhat])
        return NFOCState(ctx, state.k + 1, W, da_state, outer_state, int_state), u, info

    # -- compiled path -------------------------------------------------------------------------
    def compile(self, model: Any, ref: Any, x0: Any, Ts: float, n_steps: int) -> CompiledController:
        """Return a :class:`CompiledController` running :func:`nfoc_step_nb`."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        da, outer, integ = _streams(cfg, Ts, _n_max(n_steps), cfg.use_estimator)
        bnd = np.ones(3) if cfg.boundary is None else np.array(cfg.boundary)
        params = NFOCParams(
            p=np.asarray(model.packed, dtype=np.float64),
            qd=np.array(ref, dtype=np.float64),
            lam=np.array(cfg.lam),
            rho=np.array(cfg.rho),
            eta=np.array(cfg.eta),
            boundary=bnd,
            beta=np.array(cfg.beta),
            centres=np.array(cfg.centres),
            inv2b2=1.0 / (2.0 * np.array(cfg.widths) ** 2),
            W0=np.array(cfg.W0),
            flags=np.array(
                [
                    cfg.alpha == 1.0,
                    cfg.use_model,
                    cfg.use_estimator,
                    switching_code(cfg.switching),
                    outer.split,
                ],
                dtype=np.int64,
            ),
            inv_ts=1.0 / Ts,
            da_p=da.params,
            outer_p=outer.params,
            int_p=integ.params,
        )
        state = NFOCCompiledState(
            k=np.zeros(1, dtype=np.int64),
            W=np.array(cfg.W0),
            da_s=da.init(),
            outer_s=outer.stream.init(),
            outer_prev=np.zeros(3),
            int_s=integ.init(),
            work=np.zeros(64),
            Meq=np.zeros((3, 3)),
        )
        return CompiledController(nfoc_step_nb, params, state)

    # -- continuous form (alpha = 1) -------------------------------------------------------------
    def continuous_form(self, model: Any, ref: Any, x0: Any) -> ContinuousForm:
        """The integer-order law (alpha = 1) with ``z = W`` flattened (15,).

        ``u_fn`` is the law of spec section 3 with ``W = z``; ``dz_fn`` is
        ``Wdot = -beta g(z) (Meq^-1 e)^T`` (zero without the estimator).
        """
        cfg = self.config
        if cfg.alpha != 1.0:
            raise ConfigError(
                f"NFOC.continuous_form: the continuous form exists for alpha = 1 only, got "
                f"alpha={cfg.alpha}; use the sampled-data path for fractional orders."
            )
        ref, x0 = validate_run(ref, x0)
        check_model(model)
        la = _law_arrays(cfg, ref)
        beta, c, b = np.array(cfg.beta), np.array(cfg.centres), np.array(cfg.widths)

        def _parts(x: np.ndarray):
            x = validate_x(x)
            q, dq = x[:5], x[5:]
            red = model.reduced(q, dq)
            f = q - la.qd
            e, v = _sliding_numpy(cfg, la, dq, f)
            return red, f, e, v

        def u_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            red, f, _, v = _parts(x)
            Meq = np.asarray(red.Meq, dtype=float)
            Lhat = np.asarray(z).reshape(5, 3).T @ rbf(f, c, b) if cfg.use_estimator else 0.0
            L = Lhat + np.asarray(red.L_nom) if cfg.use_model else Lhat + np.zeros(3)
            return (L - Meq @ v) / np.asarray(red.Jua, dtype=float)

        def dz_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            if not cfg.use_estimator:
                return np.zeros(15)
            red, f, e, _ = _parts(x)
            y = np.linalg.solve(np.asarray(red.Meq, dtype=float), e)
            return (-beta[:, None] * np.outer(rbf(f, c, b), y)).ravel()

        return ContinuousForm(np.array(cfg.W0).ravel(), u_fn, dz_fn)


# ---------------------------------------------------------------------------------------------
# compiled step
# ---------------------------------------------------------------------------------------------

# offsets into the scratch vector ``work`` (64,)
_F, _DA, _E, _V, _W3, _G, _Y, _Y15, _I15, _LN, _JU = 0, 5, 10, 13, 16, 19, 24, 27, 42, 57, 60


@numba.njit(cache=True)
def sliding_nb(params, f, da, e_out, v_out) -> None:
    """e (25) and the bracket v of (43) from ``f = [ea, eu]`` and ``da = D^alpha f``."""
    lam = params.lam
    rho = params.rho
    code = params.flags[3]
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
    """The part of the laws (24) and (43) that NFOC and the FOC oracle share, in place.

    Nominal reduced dynamics (Meq, L_nom, Jua) at (q, dq); errors f = q - qd; D^alpha f
    (measured rates at alpha = 1, streaming Caputo otherwise; ``flags[5] == 1``, used by
    ``nfoc-robust``, takes it as I^{1-alpha} of the measured rates); the sliding variable e (25) and
    the bracket v; w = D^{2(1-alpha)} v (identity at alpha = 1, Riemann-Liouville otherwise,
    spec item 17). ``params``/``state`` are either law's compiled NamedTuples.
    """
    reduced_nb(params.p, q, dq, Meq, Lnom, Jua)
    for i in range(5):
        f[i] = q[i] - params.qd[i]
    alpha_one = params.flags[0] == 1
    if alpha_one:
        for i in range(5):
            da[i] = dq[i]
    elif params.flags.shape[0] > 5 and params.flags[5] == 1:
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
            params.flags[4] == 1,
            params.inv_ts,
            state.outer_s,
            state.outer_prev,
            v,
            w3,
        )


@numba.njit(cache=True)
def nfoc_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """Compiled NFOC step (the twin of :meth:`NFOC.step`); mutates ``state`` in place."""
    if k != state.k[0]:
        raise ValueError("nfoc_step_nb: sample index k does not follow the state's")
    w = state.work
    f = w[_F : _F + 5]
    da = w[_DA : _DA + 5]
    e = w[_E : _E + 3]
    v = w[_V : _V + 3]
    w3 = w[_W3 : _W3 + 3]
    g = w[_G : _G + 5]
    y = w[_Y : _Y + 3]
    y15 = w[_Y15 : _Y15 + 15]
    i15 = w[_I15 : _I15 + 15]
    Lnom = w[_LN : _LN + 3]
    Jua = w[_JU : _JU + 3]
    Meq = state.Meq
    q = x[:5]
    dq = x[5:]
    fo_core_nb(params, state, q, dq, f, da, e, v, w3, Meq, Lnom, Jua)
    use_est = params.flags[2] == 1
    W = state.W
    Lh0 = 0.0
    Lh1 = 0.0
    Lh2 = 0.0
    if use_est:
        rbf_nb(f, params.centres, params.inv2b2, g)
        solve3_nb(Meq, e, y)
        for j in range(5):
            for i in range(3):
                y15[3 * j + i] = g[j] * y[i]
        stream_step_nb(params.int_p, state.int_s, y15, i15)
        for j in range(5):
            for i in range(3):
                W[j, i] = params.W0[j, i] - params.beta[j] * i15[3 * j + i]
            Lh0 += W[j, 0] * g[j]
            Lh1 += W[j, 1] * g[j]
            Lh2 += W[j, 2] * g[j]
    info_out[3] = Lh0
    info_out[4] = Lh1
    info_out[5] = Lh2
    use_model = params.flags[1] == 1
    for i in range(3):
        Li = info_out[3 + i]
        if use_model:
            Li += Lnom[i]
        Li -= Meq[i, 0] * w3[0] + Meq[i, 1] * w3[1] + Meq[i, 2] * w3[2]
        u_out[i] = Li / Jua[i]
        info_out[i] = e[i]
    state.k[0] = k + 1
