"""``nfoc-robust``: the neural fractional-order controller with an estimator that works.

The printed NFOC (43)-(48) adapts its RBF weights from the *tracking* error ``e`` with the
rate ``beta Meq^-1``: with Table 2's gains the estimate never exceeds 1e-3 N, and with larger
gains it learns from the transient of the target step itself (``e(0) = lam ea(0)`` is 16 rad/s
in the drum channel) rather than from the model error. This variant keeps the fractional
sliding law of the paper unchanged (eqs. (25), (43): the same compiled kernel
:func:`telecrane.controllers.nfoc.fo_core_nb`) and replaces only the estimator::

    z_k      = [(psi - c_psi)/h_psi, (q - c_q)/h_q]      inputs normalised over the envelope
    g_k      = [1, exp(-|z - c_j|^2 / (2 b^2)) ...]       bias node + Gaussian grid (n_g,)
    vhat_k   = vhat_{k-1} + Ts (-w_{k-1} + L1 eps_{k-1})  observer of the actuated rates (eps is
                                                          carried directly, see _estimate_nb)
    eps_k    = dqa_k - vhat_k                             prediction error (rad/s, m/s)
    Theta_k  = Proj[ Theta_{k-1} - Ts Gamma g_k eps_k^T - Ts sigma (Theta_{k-1} - Theta_0) ]
    dhat_k   = Theta_k^T g_k                              acceleration mismatch (rad/s^2, m/s^2)
    Lhat_k   = Meq(q_k) dhat_k                            (N m, N m, N)   eq. (46), rescaled
    Ua_k     = Jua^-1 [ L_nom + Lhat_k - Meq w_k ]        (43) + docs/model.md#item-18, unchanged

Why it works (``docs/controllers.md``, section "nfoc-robust"): the true reduced dynamics are
``Meq qa_ddot = Jua Ua - L_nom - H`` with the lumped mismatch ``H`` (parameter error, wind,
faults; Meq itself carries no payload mass, docs/model.md section 3). Under the law, ``qa_ddot =
-w + dhat - d`` with ``d = Meq^-1 H``: the commanded acceleration ``-w`` is known exactly, so
the measured rates reveal ``d`` directly. With ``L1 = 2 omega`` and ``Gamma = omega^2`` per
channel the bias-node error obeys ``eps'' + 2 omega eps' + omega^2 eps = -d'``: ``dhat`` follows
``d`` with bandwidth ``omega`` whatever ``lam`` and ``alpha`` are, and at constant ``d`` it
converges exactly, so the fractional sliding loop sees no residual (its Mittag-Leffler tail is
the nominal one). Lyapunov (continuous time, alpha = 1): ``V_o = eps^T eps / 2 + tr(Theta~^T
Gamma^-1 Theta~) / 2`` gives ``V_o' = -L1 |eps|^2 <= 0`` for the gradient law above; the box
projection keeps ``|Theta_ji| <= theta_max_i`` without spoiling ``V_o' <= 0``; ``sigma`` is the
optional sigma-modification (leakage).

Every ingredient is switchable (``bias``, ``rbf_grid``, ``observer_bandwidth``, ``theta_max``,
``leakage``, ``use_estimator``) so that tests and ``telecrane compare`` show what each buys.
The Python ``step`` copies the state and calls the one compiled kernel
:func:`nfoc_robust_step_nb` (one source per law).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.controllers.base import (
    CompiledController,
    Controller,
    _copy_tuple,
    as_vector,
    check_bool,
    check_choice,
    check_model,
    set_field,
    validate_run,
)
from telecrane.controllers.fo_law import (
    FLAG_USE_ESTIMATOR,
    FLAG_USE_MODEL,
    FOLawConfig,
    OuterOperator,
    _n_max,
    _streams,
    fo_core_nb,
    fo_flags,
)
from telecrane.crane.model import CraneModel
from telecrane.errors import ConfigError
from telecrane.fractional import Stream, StreamParams, StreamState

#: Largest number of RBF nodes (bias included) a configuration may ask for.
MAX_NODES: int = 64


def _grid(cls: str, value: object) -> tuple[int, int]:
    if (
        not isinstance(value, list | tuple)
        or len(value) != 2
        or any(isinstance(v, bool) or not isinstance(v, int | np.integer) for v in value)
        or any(int(v) < 0 for v in value)
    ):
        raise ConfigError(
            f"{cls}.rbf_grid: expected two whole numbers >= 0 [nodes along psi, nodes along q], "
            f"got {value!r}; use [0, 0] for no Gaussian nodes."
        )
    n_psi, n_q = int(value[0]), int(value[1])
    if (n_psi == 0) != (n_q == 0):
        raise ConfigError(f"{cls}.rbf_grid: both counts must be 0 or both > 0, got {[n_psi, n_q]}.")
    return n_psi, n_q


def _envelope(cls: str, value: object) -> tuple[tuple[float, float], tuple[float, float]] | None:
    if value is None:
        return None
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if isinstance(value, str) or arr is None or arr.shape != (2, 2):
        raise ConfigError(
            f"{cls}.envelope: expected None or [[psi_lo, psi_hi], [q_lo, q_hi]] (rad, m), got "
            f"{value!r}."
        )
    if not np.all(np.isfinite(arr)) or not np.all(arr[:, 1] > arr[:, 0]):
        raise ConfigError(
            f"{cls}.envelope: expected finite ranges with lo < hi, got {arr.tolist()}."
        )
    return (float(arr[0, 0]), float(arr[0, 1])), (float(arr[1, 0]), float(arr[1, 1]))


@dataclass(frozen=True)
class NFOCRobustConfig(FOLawConfig):
    """Configuration of ``nfoc-robust`` (module docstring; ``docs/controllers.md``).

    The sliding-law gains ``alpha, lam, rho, outer, history, tol`` are Table 2's, as in
    :class:`telecrane.controllers.NFOCConfig`; the switching defaults to a boundary layer.
    """

    name: ClassVar[str] = "nfoc-robust"

    eta: tuple[float, ...] = (0.05, 0.05, 0.05)
    """eta = diag(eta): switching gains (units of e per s^alpha); sized for the residual of
    the estimator, not for the mismatch itself (``telecrane.robust.switching_gains``)."""
    switching: str = "sat"
    """Switching function of ``eta sw(e)`` (Remark 1); a boundary layer by default."""
    boundary: float | tuple[float, ...] | None = None
    """Boundary width phi of the switching function (units of e; None: 0.01 on every
    channel, ``telecrane.controllers.switching.DEFAULT_BOUNDARY``)."""
    use_model: bool = True
    """Add the nominal lumped term L_nom of (44) (docs/model.md#item-18)."""
    use_estimator: bool = True
    """Use the estimate Lhat; False sets Lhat = 0 and runs no observer."""
    observer_bandwidth: tuple[float, ...] = (60.0, 60.0, 150.0)
    """omega (3,): bandwidth of the mismatch estimate per actuated channel (rad/s);
    L1 = 2 omega, Gamma = omega^2 (critically damped bias node)."""
    bias: bool = True
    """Include the constant node g_0 = 1 (the mismatch's mean over the envelope)."""
    rbf_grid: tuple[int, int] = (3, 3)
    """Gaussian nodes on a grid over the normalised (psi, q) envelope; (0, 0) = none."""
    derivative_from: str = "rates"
    """How D^alpha [ea, eu] is computed at alpha < 1: "rates" = I^{1-alpha} of the measured
    rates (the Caputo derivative, D^alpha f = I^{1-alpha} f'), "positions" = L1/streaming
    Caputo of the measured positions (the printed NFOC's way; amplifies position noise by
    about Ts^-alpha)."""
    rate_nodes: bool = False
    """Add three linear nodes g = dqa_i / rate_scale_i: they let the network learn the
    damping error (a mismatch proportional to the rates), which the position-only Gaussians
    cannot represent."""
    rate_scale: tuple[float, ...] = (4.0, 0.1, 0.2)
    """Rate scales of the linear nodes [rad/s, rad/s, m/s] (typical rates of the lift)."""
    rbf_gain: float = 1.0
    """Adaptation gain of the Gaussian nodes relative to the bias node (-)."""
    envelope: tuple[tuple[float, float], tuple[float, float]] | None = None
    """[[psi_lo, psi_hi], [q_lo, q_hi]] (rad, m) the inputs are normalised over; None = the
    span from x0 to the target widened by 25 % on each side."""
    theta_max: tuple[float, ...] = (50.0, 50.0, 50.0)
    """Projection bound on every weight of channel i (rad/s^2, rad/s^2, m/s^2)."""
    leakage: float = 0.0
    """sigma of the sigma-modification Theta' = ... - sigma (Theta - Theta_0) (1/s)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        cls = type(self).__name__
        set_field(self, "use_model", check_bool(cls, "use_model", self.use_model))
        set_field(self, "use_estimator", check_bool(cls, "use_estimator", self.use_estimator))
        set_field(self, "bias", check_bool(cls, "bias", self.bias))
        check_choice(cls, "derivative_from", self.derivative_from, ("rates", "positions"))
        set_field(self, "rate_nodes", check_bool(cls, "rate_nodes", self.rate_nodes))
        set_field(
            self, "rate_scale", as_vector(cls, "rate_scale", self.rate_scale, 3, positive=True)
        )
        set_field(
            self,
            "observer_bandwidth",
            as_vector(cls, "observer_bandwidth", self.observer_bandwidth, 3, positive=True),
        )
        set_field(self, "rbf_grid", _grid(cls, self.rbf_grid))
        set_field(self, "theta_max", as_vector(cls, "theta_max", self.theta_max, 3, positive=True))
        for name in ("rbf_gain", "leakage"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ConfigError(f"{cls}.{name}: expected a finite number >= 0, got {v!r}.")
            if v < 0:
                raise ConfigError(f"{cls}.{name}: expected a number >= 0, got {v!r}.")
            set_field(self, name, float(v))
        set_field(self, "envelope", _envelope(cls, self.envelope))
        if self.n_nodes == 0 and self.use_estimator:
            raise ConfigError(
                f"{cls}: the estimator has no node (bias=False, rbf_grid=(0, 0)); enable one or "
                f"set use_estimator=False."
            )
        if self.n_nodes > MAX_NODES:
            raise ConfigError(
                f"{cls}.rbf_grid: {self.n_nodes} nodes requested, at most {MAX_NODES}; use a "
                f"coarser grid."
            )
        max_w = max(self.observer_bandwidth)
        if max_w > 200.0:
            raise ConfigError(
                f"{cls}.observer_bandwidth: expected omega <= 200 rad/s (far below the sampling "
                f"rate), got {max_w!r}."
            )

    @property
    def n_nodes(self) -> int:
        """Number of basis functions ``n_g`` (bias included)."""
        return int(self.bias) + 3 * int(self.rate_nodes) + self.rbf_grid[0] * self.rbf_grid[1]


def robust_streams(
    cfg: NFOCRobustConfig, Ts: float, n_steps: int
) -> tuple[Stream, OuterOperator, bool]:
    """The law's (D^alpha stream, outer operator, rates flag) for a run of ``n_steps``.

    With ``derivative_from="rates"`` at alpha < 1 the first stream is I^{1-alpha} of the
    measured rates (the Caputo derivative, D^alpha f = I^{1-alpha} f'); otherwise it is the
    NFOC's streaming Caputo derivative of the positions. The C export rebuilds the same.
    """
    da, outer, _ = _streams(cfg, Ts, _n_max(n_steps), need_integral=False)
    rates = cfg.derivative_from == "rates" and cfg.alpha < 1.0
    if rates:
        from telecrane.fractional import FractionalIntegral, stream

        da = stream(
            FractionalIntegral(1.0 - cfg.alpha), Ts, 5, _n_max(n_steps),
            history=cfg.history, tol=cfg.tol,
        )  # fmt: skip
    return da, outer, rates


def resolved_envelope(cfg: NFOCRobustConfig, ref: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """The envelope (2, 2) ``[[psi_lo, psi_hi], [q_lo, q_hi]]`` of a run (rad, m)."""
    if cfg.envelope is not None:
        return np.array(cfg.envelope, dtype=float)
    out = np.empty((2, 2))
    for row, i, floor in ((0, 1, 0.05), (1, 2, 0.5)):
        lo, hi = sorted((float(x0[i]), float(ref[i])))
        pad = max(0.25 * (hi - lo), floor)
        out[row] = (lo - pad, hi + pad)
    return out


def basis_layout(cfg: NFOCRobustConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centres (n_g, 2) in normalised coordinates, 1/(2 b^2) (n_g,) and gains (n_g,).

    The bias node (first, when enabled) has ``1/(2 b^2) = 0`` (so g_0 = 1) and gain 1; the
    rate nodes are marked ``1/(2 b^2) = -1`` with centre ``(channel, 1/rate_scale)``; the
    Gaussian nodes sit on a regular grid over [-1, 1]^2 with width b = the grid spacing.
    """
    n_psi, n_q = cfg.rbf_grid
    centres, inv2b2, gains = [], [], []
    if cfg.bias:
        centres.append((0.0, 0.0))
        inv2b2.append(0.0)
        gains.append(1.0)
    if cfg.rate_nodes:
        for i in range(3):
            centres.append((float(i), 1.0 / cfg.rate_scale[i]))
            inv2b2.append(-1.0)
            gains.append(1.0)
    if n_psi:
        cp = np.linspace(-1.0, 1.0, n_psi) if n_psi > 1 else np.zeros(1)
        cq = np.linspace(-1.0, 1.0, n_q) if n_q > 1 else np.zeros(1)
        b = min(2.0 / max(n_psi - 1, 1), 2.0 / max(n_q - 1, 1))
        for a in cp:
            for c in cq:
                centres.append((float(a), float(c)))
                inv2b2.append(1.0 / (2.0 * b * b))
                gains.append(cfg.rbf_gain)
    return np.array(centres).reshape(-1, 2), np.array(inv2b2), np.array(gains)


class NFOCRobustParams(NamedTuple):
    """Numba-compatible parameters of :func:`nfoc_robust_step_nb` (``fo_core_nb`` fields first)."""

    p: np.ndarray  # nominal model packed
    qd: np.ndarray  # (5,)
    lam: np.ndarray  # (3,)
    rho: np.ndarray  # (3, 2)
    eta: np.ndarray  # (3,)
    boundary: np.ndarray  # (3,)
    flags: np.ndarray  # int64 (N_FLAGS,), read as flags[FLAG_...] (telecrane.controllers.fo_law)
    inv_ts: float
    da_p: StreamParams
    outer_p: StreamParams
    ts: float
    env_c: np.ndarray  # (2,) envelope centre (psi, q)
    env_h: np.ndarray  # (2,) envelope half-width
    centres: np.ndarray  # (n_g, 2) normalised
    inv2b2: np.ndarray  # (n_g,)
    gains: np.ndarray  # (n_g,) Gamma_j / omega^2
    l1: np.ndarray  # (3,) observer gain 2 omega
    gamma: np.ndarray  # (3,) omega^2
    theta0: np.ndarray  # (n_g, 3)
    theta_max: np.ndarray  # (3,)
    leakage: float


class NFOCRobustState(NamedTuple):
    """State of ``nfoc-robust`` (mutated in place by the kernel; ``step`` works on a copy).

    Attributes
    ----------
    k
        int64 (1,): index of the next sample.
    theta
        Theta (n_g, 3): weights of the acceleration-level estimate (rad/s^2, m/s^2).
    dqa_prev, eps, wprev
        Observer state: last measured actuated rates, the prediction error
        ``eps = dqa - vhat`` of the rate observer, last commanded w (3,).
    da_s, outer_s, outer_prev
        States of the sliding law's streams (as in the NFOC).
    work, g, Meq
        Scratch (no allocation inside the step).
    """

    k: np.ndarray
    theta: np.ndarray
    dqa_prev: np.ndarray
    eps: np.ndarray
    wprev: np.ndarray
    da_s: StreamState
    outer_s: StreamState
    outer_prev: np.ndarray
    work: np.ndarray
    g: np.ndarray
    Meq: np.ndarray

    def copy(self) -> NFOCRobustState:
        """Independent deep copy."""
        return _copy_tuple(self)


_F, _DA, _E, _V, _W3, _LN, _JU, _DH = 0, 5, 10, 13, 16, 19, 22, 25


@numba.njit(cache=True)
def _basis_nb(params, q, dq, g) -> None:
    z0 = (q[1] - params.env_c[0]) / params.env_h[0]
    z1 = (q[2] - params.env_c[1]) / params.env_h[1]
    for j in range(g.shape[0]):
        if params.inv2b2[j] < 0.0:  # a rate node
            g[j] = dq[int(params.centres[j, 0])] * params.centres[j, 1]
            continue
        d0 = z0 - params.centres[j, 0]
        d1 = z1 - params.centres[j, 1]
        g[j] = math.exp(-(d0 * d0 + d1 * d1) * params.inv2b2[j])


@numba.njit(cache=True)
def _estimate_nb(params, state, k, dqa, g, dhat) -> None:
    """Observer update and projected gradient step of Theta; writes dhat (3,)."""
    th = state.theta
    # eps_k = dqa_k - vhat_k carried directly (no cancellation of two O(0.1) numbers):
    # eps_k = eps_{k-1} + (dqa_k - dqa_{k-1}) - Ts (-w_{k-1} + L1 eps_{k-1})
    if k == 0:
        for i in range(3):
            state.eps[i] = 0.0
            state.dqa_prev[i] = dqa[i]
    else:
        for i in range(3):
            step = params.ts * (-state.wprev[i] + params.l1[i] * state.eps[i])
            state.eps[i] += (dqa[i] - state.dqa_prev[i]) - step
            state.dqa_prev[i] = dqa[i]
    lk = params.leakage * params.ts
    for j in range(g.shape[0]):
        rate = params.ts * params.gains[j] * g[j]
        for i in range(3):
            v = th[j, i] - rate * params.gamma[i] * state.eps[i]
            if lk > 0.0:
                v -= lk * (th[j, i] - params.theta0[j, i])
            tm = params.theta_max[i]
            th[j, i] = min(max(v, -tm), tm)
    for i in range(3):
        acc = 0.0
        for j in range(g.shape[0]):
            acc += th[j, i] * g[j]
        dhat[i] = acc


@numba.njit(cache=True)
def nfoc_robust_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """The ``nfoc-robust`` law at sample k (module docstring); mutates ``state`` in place."""
    if k != state.k[0]:
        raise ValueError("nfoc_robust_step_nb: sample index k does not follow the state's")
    w = state.work
    f = w[_F : _F + 5]
    da = w[_DA : _DA + 5]
    e = w[_E : _E + 3]
    v = w[_V : _V + 3]
    w3 = w[_W3 : _W3 + 3]
    Lnom = w[_LN : _LN + 3]
    Jua = w[_JU : _JU + 3]
    dhat = w[_DH : _DH + 3]
    Meq = state.Meq
    q = x[:5]
    dq = x[5:]
    fo_core_nb(params, state, q, dq, f, da, e, v, w3, Meq, Lnom, Jua)
    for i in range(3):
        dhat[i] = 0.0
    if params.flags[FLAG_USE_ESTIMATOR] == 1:
        _basis_nb(params, q, dq, state.g)
        _estimate_nb(params, state, k, dq[:3], state.g, dhat)
    use_model = params.flags[FLAG_USE_MODEL] == 1
    for i in range(3):
        Lh = Meq[i, 0] * dhat[0] + Meq[i, 1] * dhat[1] + Meq[i, 2] * dhat[2]
        Li = Lh + Lnom[i] if use_model else Lh
        Li -= Meq[i, 0] * w3[0] + Meq[i, 1] * w3[1] + Meq[i, 2] * w3[2]
        u_out[i] = Li / Jua[i]
        info_out[i] = e[i]
        info_out[3 + i] = Lh
        state.wprev[i] = w3[i]
    state.k[0] = k + 1


class NFOCRobust(Controller):
    """``nfoc-robust``: the fractional sliding law (25), (43) with a working estimator.

    Parameters
    ----------
    config : NFOCRobustConfig, optional

    Notes
    -----
    ``step`` (the NumPy-engine path) copies the state and runs the compiled kernel, so both
    engines execute one source of the law. ``info`` holds ``e`` (25) and ``Lhat = Meq dhat``,
    the estimate of the lumped mismatch ``H`` (:func:`telecrane.mismatch.lumped_mismatch`).
    """

    config_class = NFOCRobustConfig
    name = "nfoc-robust"

    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """Return the :class:`CompiledController` of a run of ``n_steps`` samples."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        da, outer, rates = robust_streams(cfg, Ts, n_steps)
        env = resolved_envelope(cfg, ref, x0)
        centres, inv2b2, gains = basis_layout(cfg)
        n_g = centres.shape[0]
        omega = np.array(cfg.observer_bandwidth)
        bnd = np.ones(3) if cfg.boundary is None else np.array(cfg.boundary)
        params = NFOCRobustParams(
            p=np.asarray(model.packed, dtype=np.float64),
            qd=np.array(ref, dtype=np.float64),
            lam=np.array(cfg.lam),
            rho=np.array(cfg.rho),
            eta=np.array(cfg.eta),
            boundary=bnd,
            flags=fo_flags(
                cfg,
                outer.split,
                use_model=cfg.use_model,
                use_estimator=cfg.use_estimator,
                rates=rates,
            ),
            inv_ts=1.0 / Ts,
            da_p=da.params,
            outer_p=outer.params,
            ts=float(Ts),
            env_c=env.mean(axis=1),
            env_h=0.5 * (env[:, 1] - env[:, 0]),
            centres=centres if n_g else np.zeros((1, 2)),
            inv2b2=inv2b2 if n_g else np.zeros(1),
            gains=gains if n_g else np.zeros(1),
            l1=2.0 * omega,
            gamma=omega**2,
            theta0=np.zeros((max(n_g, 1), 3)),
            theta_max=np.array(cfg.theta_max),
            leakage=cfg.leakage,
        )
        state = NFOCRobustState(
            k=np.zeros(1, dtype=np.int64),
            theta=np.zeros((max(n_g, 1), 3)),
            dqa_prev=np.zeros(3),
            eps=np.zeros(3),
            wprev=np.zeros(3),
            da_s=da.init(),
            outer_s=outer.stream.init(),
            outer_prev=np.zeros(3),
            work=np.zeros(32),
            g=np.zeros(max(n_g, 1)),
            Meq=np.zeros((3, 3)),
        )
        return CompiledController(nfoc_robust_step_nb, params, state)
