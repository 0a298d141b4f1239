"""The neural fractional-order robust adaptive controller (NFOC), eqs. (25), (43), (46)-(48).

Sampled at ``t_k = k Ts`` (``docs/controllers.md``)::

    ea_k = qa_k - qad,  eu_k = qu_k - qud                              (constant targets)
    Da_k = D^alpha [ea, eu] at t_k      (streaming Caputo, 5 channels; alpha = 1: measured rates)
    e_k  = Da_ea + lam ea + rho eu                                     (25)
    v_k  = 2 lam Da_ea + lam^2 ea + rho Da_eu + lam rho eu + eta sw(e)
    w_k  = D_RL^{2(1-alpha)} v at t_k   (streaming Riemann-Liouville, 3 channels; alpha = 1: v)
    g_k  = g(z_k),  z_k = [ea, eu]                                     (48)
    W_k  = W_0 - beta I^{2-alpha}[ g(z) (Meq^-1 e)^T ] at t_k          (47), 15 channels
    Lhat = W_k^T g_k                                                   (46)
    Ua_k = Jua^-1 [ L_nom(q, dq) + Lhat - Meq(q) w_k ]                 (43) + docs/model.md#item-18

``sw`` is the switching function (``sgn`` by default, Remark 1). ``lam``, ``eta`` are diagonal
(3,), ``rho`` the 3x2 matrix of Table 2 (docs/model.md#item-15), ``beta`` diagonal (5,), the RBF has
n = 5 nodes with scalar centres ``c_j`` and widths ``b_j`` (docs/model.md#item-12, #item-13).

Why the outer operator is Riemann-Liouville (docs/model.md#item-17; option ``outer="caputo"``): the
design needs ``qa_ddot = D^{2(1-alpha)} V`` with ``V = D^{2 alpha} qa = I^{2-2 alpha} qa_ddot``,
i.e. the *left inverse* of ``I^{2-2 alpha}``, which is the Riemann-Liouville derivative. A
Caputo derivative satisfies ``I^nu D_C^nu v = v - v(0)``: the closed loop becomes
``D^alpha e + lam e = v(0) - eta sgn(e)``, which holds e at e(0); since the crane starts at rest
in static equilibrium, ``w_0 = 0``, the input stays at the holding input and the crane never
leaves its start. The Caputo reading is kept only so that a test can show exactly that.

One source: :meth:`NFOC.step` (the NumPy engine) copies the state and runs
:func:`nfoc_step_nb`; :meth:`NFOC.continuous_form` runs :func:`nfoc_continuous_nb`; both are
built from the same compiled pieces (:func:`telecrane.controllers.fo_law.fo_core_nb`,
:func:`nfoc_regressor_nb`, :func:`nfoc_input_nb`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.controllers._kernels import rbf_nb, solve3_nb
from telecrane.controllers.base import (
    CompiledController,
    ContinuousForm,
    Controller,
    _copy_tuple,
    as_matrix,
    as_vector,
    check_bool,
    check_model,
    kernel_form,
    set_field,
    validate_run,
)
from telecrane.controllers.fo_law import (
    FLAG_ALPHA_ONE,
    FLAG_DERIVATIVE_FROM_RATES,
    FLAG_OUTER_SPLIT,
    FLAG_SWITCHING,
    FLAG_USE_ESTIMATOR,
    FLAG_USE_MODEL,
    HISTORY,
    N_FLAGS,
    OUTER,
    FOLawConfig,
    OuterOperator,
    OuterState,
    _n_max,
    _streams,
    fo_core_nb,
    fo_flags,
    meq_times_nb,
    outer_step_nb,
    sliding_nb,
)
from telecrane.crane.model import CraneModel
from telecrane.errors import ConfigError
from telecrane.fractional import StreamParams, StreamState, stream_step_nb
from telecrane.paper.setup import TABLE2

__all__ = [
    "FLAG_ALPHA_ONE",
    "FLAG_DERIVATIVE_FROM_RATES",
    "FLAG_OUTER_SPLIT",
    "FLAG_SWITCHING",
    "FLAG_USE_ESTIMATOR",
    "FLAG_USE_MODEL",
    "HISTORY",
    "NFOC",
    "N_FLAGS",
    "OUTER",
    "FOLawConfig",
    "NFOCCompiledState",
    "NFOCConfig",
    "NFOCParams",
    "OuterOperator",
    "OuterState",
    "fo_core_nb",
    "nfoc_continuous_nb",
    "nfoc_input_nb",
    "nfoc_regressor_nb",
    "nfoc_step_nb",
    "outer_step_nb",
    "rbf",
    "sliding_nb",
]


@dataclass(frozen=True)
class NFOCConfig(FOLawConfig):
    """Configuration of the neural fractional-order controller (43), (46)-(48); Table 2."""

    name: ClassVar[str] = "nfoc"

    beta: tuple[float, ...] = TABLE2["nfoc"]["beta"]
    """beta = diag(beta): adaptation gains of the 5 RBF nodes, eq. (47) (-)."""
    centres: tuple[float, ...] = TABLE2["nfoc"]["centres"]
    """c_j: scalar centre of node j, used for all 5 inputs z (rad or m; docs/model.md#item-12)."""
    widths: tuple[float, ...] = TABLE2["nfoc"]["widths"]
    """b_j: width of node j (rad or m; docs/model.md#item-12)."""
    W0: tuple[tuple[float, ...], ...] | None = None
    """W_hat(0) (5x3): initial network weights (N or N m); None = zeros (Table 2)."""
    use_model: bool = True
    """Add the nominal lumped term L_nom of (44) to (43) (docs/model.md#item-18); False = literal
    (43)."""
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


def rbf(z: ArrayLike, centres: ArrayLike, widths: ArrayLike) -> np.ndarray:
    """The RBF vector g(z) of eq. (48), shape (n,): ``exp(-sum_i (z_i - c_j)^2 / (2 b_j^2))``.

    Evaluated by :func:`telecrane.controllers._kernels.rbf_nb`, the kernel the law uses.
    """
    za = np.ascontiguousarray(z, dtype=float)
    c = np.ascontiguousarray(centres, dtype=float)
    inv2b2 = 1.0 / (2.0 * np.asarray(widths, dtype=float) ** 2)
    out = np.empty(c.shape[0])
    rbf_nb(za, c, np.ascontiguousarray(inv2b2), out)
    return out


class NFOCParams(NamedTuple):
    """Numba-compatible parameters of the compiled NFOC kernels."""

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
    flags: np.ndarray  # int64 (N_FLAGS,), read as flags[FLAG_...] (telecrane.controllers.fo_law)
    inv_ts: float  # 1 / Ts
    da_p: StreamParams
    outer_p: StreamParams
    int_p: StreamParams


class NFOCCompiledState(NamedTuple):
    """Numba-compatible state of the compiled NFOC step (mutated in place)."""

    k: np.ndarray  # int64 (1,): index of the next sample
    W: np.ndarray  # (5, 3)
    da_s: StreamState
    outer_s: StreamState
    outer_prev: np.ndarray  # (3,) previous outer stream output (alpha < 0.5 only)
    int_s: StreamState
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
    is the integer-order neural controller (``docs/controllers.md``; tested as a cross-path).
    ``init``/``step`` (the NumPy engine) run :func:`nfoc_step_nb` on a copy of the state; the
    state is the :class:`CompiledController` (``state.state.W`` holds W_hat).
    """

    config_class = NFOCConfig
    name = "nfoc"

    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """Return a :class:`CompiledController` running :func:`nfoc_step_nb`."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        da, outer, integ = _streams(cfg, Ts, _n_max(n_steps), cfg.use_estimator)
        params = NFOCParams(
            p=np.asarray(model.packed, dtype=np.float64),
            qd=np.array(ref, dtype=np.float64),
            lam=np.array(cfg.lam),
            rho=np.array(cfg.rho),
            eta=np.array(cfg.eta),
            boundary=cfg.boundary_array(),
            beta=np.array(cfg.beta),
            centres=np.array(cfg.centres),
            inv2b2=1.0 / (2.0 * np.array(cfg.widths) ** 2),
            W0=np.array(cfg.W0),
            flags=fo_flags(
                cfg, outer.split, use_model=cfg.use_model, use_estimator=cfg.use_estimator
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

    def continuous_form(self, model: CraneModel, ref: ArrayLike, x0: ArrayLike) -> ContinuousForm:
        """The integer-order law (alpha = 1) with ``z = W`` flattened (15,).

        ``u_fn`` is the integer-order law with ``W = z``; ``dz_fn`` is
        ``Wdot = -beta g(z) (Meq^-1 e)^T`` (docs/model.md#item-19; zero without the
        estimator). Both run :func:`nfoc_continuous_nb`.
        """
        cfg = self.config
        if cfg.alpha != 1.0:
            raise ConfigError(
                f"NFOC.continuous_form: the continuous form exists for alpha = 1 only, got "
                f"alpha={cfg.alpha}; use the sampled-data path for fractional orders."
            )
        ref, x0 = validate_run(ref, x0)
        cc = self.compile(model, ref, x0, 1.0, 1)
        return kernel_form(nfoc_continuous_nb, cc, np.array(cfg.W0).ravel())


# ---------------------------------------------------------------------------------------------
# compiled kernels
# ---------------------------------------------------------------------------------------------

# offsets into the scratch vector ``work`` (64,)
_F, _DA, _E, _V, _W3, _G, _Y, _Y15, _I15, _LN, _JU = 0, 5, 10, 13, 16, 19, 24, 27, 42, 57, 60


@numba.njit(cache=True, inline="always")
def nfoc_regressor_nb(params, f, e, Meq, g, y, y15) -> None:
    """The estimator's regressor: g = g(f) (48), y = Meq^-1 e and y15 = g (x) y (row-major)."""
    rbf_nb(f, params.centres, params.inv2b2, g)
    solve3_nb(Meq, e, y)
    for j in range(5):
        for i in range(3):
            y15[3 * j + i] = g[j] * y[i]


@numba.njit(cache=True, inline="always")
def nfoc_lhat_nb(W, g, out) -> None:
    """Lhat = W^T g (46), W (5, 3); each channel summed over the nodes in order."""
    for i in range(3):
        acc = 0.0
        for j in range(5):
            acc += W[j, i] * g[j]
        out[i] = acc


@numba.njit(cache=True, inline="always")
def nfoc_input_nb(params, e, Lnom, Meq, w3, Jua, u_out, info_out) -> None:
    """Ua = Jua^-1 [L_nom + Lhat - Meq w] (43), docs/model.md#item-18; ``info_out[3:]`` holds
    Lhat on entry, ``info_out[:3]`` receives e."""
    use_model = params.flags[FLAG_USE_MODEL] == 1
    for i in range(3):
        Li = info_out[3 + i]
        if use_model:
            Li += Lnom[i]
        Li -= meq_times_nb(Meq, w3, i)
        u_out[i] = Li / Jua[i]
        info_out[i] = e[i]


@numba.njit(cache=True)
def nfoc_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """The NFOC at sample k (module docstring); mutates ``state`` in place."""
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
    fo_core_nb(params, state, x[:5], x[5:], f, da, e, v, w3, Meq, Lnom, Jua)
    for i in range(3):
        info_out[3 + i] = 0.0
    if params.flags[FLAG_USE_ESTIMATOR] == 1:
        nfoc_regressor_nb(params, f, e, Meq, g, y, y15)
        stream_step_nb(params.int_p, state.int_s, y15, i15)
        W = state.W
        for j in range(5):
            for i in range(3):
                W[j, i] = params.W0[j, i] - params.beta[j] * i15[3 * j + i]
        nfoc_lhat_nb(W, g, info_out[3:])
    nfoc_input_nb(params, e, Lnom, Meq, w3, Jua, u_out, info_out)
    state.k[0] = k + 1


@numba.njit(cache=True)
def nfoc_continuous_nb(params, state, t, x, z, u_out, dz_out) -> None:
    """The integer-order NFOC (alpha = 1) at ``(x, W = z)``: ``u_out`` and ``dz_out = Wdot``.

    The same pieces as :func:`nfoc_step_nb`; the adaptation integral is the ODE state ``z``.
    """
    w = state.work
    f = w[_F : _F + 5]
    da = w[_DA : _DA + 5]
    e = w[_E : _E + 3]
    v = w[_V : _V + 3]
    w3 = w[_W3 : _W3 + 3]
    g = w[_G : _G + 5]
    y = w[_Y : _Y + 3]
    y15 = w[_Y15 : _Y15 + 15]
    lhat = w[_I15 : _I15 + 6]
    Lnom = w[_LN : _LN + 3]
    Jua = w[_JU : _JU + 3]
    Meq = state.Meq
    fo_core_nb(params, state, x[:5], x[5:], f, da, e, v, w3, Meq, Lnom, Jua)
    for i in range(6):
        lhat[i] = 0.0
    for i in range(15):
        dz_out[i] = 0.0
    if params.flags[FLAG_USE_ESTIMATOR] == 1:
        nfoc_regressor_nb(params, f, e, Meq, g, y, y15)
        for j in range(5):
            for i in range(3):
                dz_out[3 * j + i] = -params.beta[j] * y15[3 * j + i]
        nfoc_lhat_nb(z.reshape((5, 3)), g, lhat[3:])
    nfoc_input_nb(params, e, Lnom, Meq, w3, Jua, u_out, lhat)
