"""The robust fractional-order control core (24) with the exact lumped term: an oracle.

The oracle knows everything the NFOC has to estimate: it is given the TRUE plant model
(after parameter uncertainty) and the true disturbance objects, and applies (24) with::

    L = L_true(q, dq) - H,   H = Weq(q, wind(t)) + f_fault(t, q, dq, Ua)
    Ua = Jua_true^-1 [ L - Meq_true w ]

where ``w`` is the same fractional bracket as in the NFOC (D^{2(1-alpha)} of v, eq. (24)) and
``L_true = Ba dqa + Beq dqu + Geq + Feq`` of the true plant. Under this law the true reduced
dynamics become exactly ``qa_ddot = -w`` (spec section 4's closed form holds exactly up to the
sampling). The fault force depends on ``Ua`` itself (``Phi2 = -0.8 Fl``); it is affine in
``Ua`` for both readings of the luffing fault, so the oracle solves
``(diag(Jua) + A) Ua = L_true - Weq - f0 - Meq w`` exactly, with ``f0 = f_fault(Ua = 0)`` and
the columns of ``A`` from unit inputs (``f_fault(e_j) - f0``).

The truth is supplied with :meth:`FOC.with_truth` (``make_controller("foc")`` alone knows no
disturbance and uses the model given to ``init`` as the truth). Both the NumPy path and a
compiled path exist. ``info`` reports ``e`` and, in the Lhat slots, ``-H`` (the exact value of
what the NFOC's network would have to learn when the nominal model is exact).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numba
import numpy as np

from telecrane.controllers._kernels import solve3_nb
from telecrane.controllers.base import (
    CompiledController,
    ContinuousForm,
    Controller,
    _copy_tuple,
    check_k,
    check_model,
    validate_run,
    validate_x,
)
from telecrane.controllers.nfoc import (
    FOLawConfig,
    _fo_core_numpy,
    _law_arrays,
    _n_max,
    _sliding_numpy,
    _streams,
    fo_core_nb,
)
from telecrane.controllers.switching import switching_code
from telecrane.crane.kernels import weq_nb
from telecrane.disturbances import fault_force_nb, wind_force_nb
from telecrane.errors import ConfigError


@dataclass(frozen=True)
class FOCConfig(FOLawConfig):
    """Configuration of the robust FOC core (24) used as an oracle (Table 2 controller gains)."""

    name: ClassVar[str] = "foc"


class _Truth(NamedTuple):
    plant: Any
    wind: Any
    faults: Any


class _FOCContext(NamedTuple):
    cfg: FOCConfig
    plant: Any
    wind: Any
    faults: Any
    la: Any
    Ts: float
    n_steps: int
    da_stream: Any
    outer: Any


class FOCState(NamedTuple):
    """State of the FOC oracle (NumPy path): sample index and the two fractional streams."""

    ctx: _FOCContext
    k: int
    da: Any
    outer: Any

    def copy(self) -> FOCState:
        return FOCState(self.ctx, self.k, self.da.copy(), self.outer.copy())


class FOCParams(NamedTuple):
    """Numba-compatible parameters of the compiled FOC step."""

    p: np.ndarray  # TRUE plant packed
    qd: np.ndarray
    lam: np.ndarray
    rho: np.ndarray
    eta: np.ndarray
    boundary: np.ndarray
    pw: np.ndarray  # WindPulse.packed (zero amplitude if none)
    pf: np.ndarray  # ActuatorFaults.packed (zero if none)
    flags: np.ndarray  # int64 [alpha_is_one, 0, 0, switching code, outer split]
    inv_ts: float
    da_p: Any
    outer_p: Any


class FOCCompiledState(NamedTuple):
    """Numba-compatible state of the compiled FOC step."""

    k: np.ndarray
    da_s: Any
    outer_s: Any
    outer_prev: np.ndarray  # (3,)
    work: np.ndarray  # (64,)
    Meq: np.ndarray  # (3, 3)
    A: np.ndarray  # (3, 3)

    def copy(self) -> FOCCompiledState:
        return _copy_tuple(self)


def _fault_affine(faults: Any, t: float, q: np.ndarray, dq: np.ndarray):
    """``f(u) = f0 + A u`` of an affine fault force (exact for eq. (8) in both readings)."""
    if faults is None:
        return np.zeros(3), np.zeros((3, 3))
    f0 = np.asarray(faults.force(t, q, dq, np.zeros(3)), dtype=float)
    A = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1.0
        A[:, j] = np.asarray(faults.force(t, q, dq, e), dtype=float) - f0
    return f0, A


def _foc_u(ctx: _FOCContext, t: float, x: np.ndarray, w: np.ndarray):
    """Return (u, -H) of the oracle law given the bracket w."""
    q, dq = x[:5], x[5:]
    red = ctx.plant.reduced(q, dq)
    wind = np.zeros(3) if ctx.wind is None else np.asarray(ctx.wind.forces(t), dtype=float)
    Weq = np.asarray(ctx.plant.weq(q, wind), dtype=float)
    f0, A = _fault_affine(ctx.faults, t, q, dq)
    Meq = np.asarray(red.Meq, dtype=float)
    rhs = np.asarray(red.L_nom, dtype=float) - Weq - f0 - Meq @ np.asarray(w, dtype=float)
    u = np.linalg.solve(np.diag(np.asarray(red.Jua, dtype=float)) + A, rhs)
    return u, -(Weq + f0 + A @ u)


class FOC(Controller):
    """Robust FOC core (24) with the exact lumped term (oracle; see the module docstring).

    Parameters
    ----------
    config : FOCConfig, optional
    plant : CraneModel, optional
        The TRUE plant; None uses the model given to ``init``/``compile``.
    wind : WindPulse, optional
        The true wind (None: no wind).
    faults : ActuatorFaults, optional
        The true actuator faults (None: no faults).
    """

    config_class = FOCConfig
    name = "foc"

    def __init__(
        self,
        config: FOCConfig | None = None,
        plant: Any = None,
        wind: Any = None,
        faults: Any = None,
    ) -> None:
        super().__init__(config)
        self._validate_truth(plant, wind, faults)
        if plant is not None and faults is not None:
            # The fault force of the '80 % efficiency' reading acts through the luff input map
            # of the plant: make the oracle's fault model match the true plant (as the
            # simulator does), whatever model the faults object was built for.
            faults = faults.for_model(plant)
        self.truth = _Truth(plant, wind, faults)

    def with_truth(self, plant: Any = None, wind: Any = None, faults: Any = None) -> FOC:
        """The same oracle given the true plant and disturbances (what the simulator applies)."""
        return FOC(self.config, plant, wind, faults)

    @staticmethod
    def _validate_truth(plant: Any, wind: Any, faults: Any) -> None:
        if plant is not None:
            check_model(plant, "FOC.with_truth plant")
        if wind is not None and not hasattr(wind, "forces"):
            raise ConfigError(
                f"FOC.with_truth: expected a WindPulse or None, got {type(wind).__name__}."
            )
        if faults is not None and not hasattr(faults, "force"):
            raise ConfigError(
                f"FOC.with_truth: expected ActuatorFaults or None, got {type(faults).__name__}."
            )

    def with_config(self, **changes: Any) -> FOC:
        return FOC(dataclasses.replace(self.config, **changes), *self.truth)

    def _plant(self, model: Any) -> Any:
        return model if self.truth.plant is None else self.truth.plant

    def init(self, model: Any, ref: Any, x0: Any, Ts: float, n_steps: int) -> FOCState:
        """Initial state (``model`` is used only if no true plant was given)."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        da, outer, _ = _streams(cfg, Ts, _n_max(n_steps), False)
        ctx = _FOCContext(
            cfg,
            self._plant(model),
            self.truth.wind,
            self.truth.faults,
            _law_arrays(cfg, ref),
            Ts,
            n_steps,
            da,
            outer,
        )
        return FOCState(ctx, 0, da.init(), outer.init())

    def step(self, state: FOCState, k: int, t: float, x: Any):
        """Return ``(new_state, u (3,), info (6,) = [e, -H])``; pure."""
        ctx = state.ctx
        check_k(state.k, k)
        x = validate_x(x)
        q, dq = x[:5], x[5:]
        _, e, w, da_state, outer_state = _fo_core_numpy(ctx, state, q, dq)
        u, mH = _foc_u(ctx, float(t), x, w)
        return FOCState(ctx, state.k + 1, da_state, outer_state), u, np.concatenate([e, mH])

    def compile(self, model: Any, ref: Any, x0: Any, Ts: float, n_steps: int):
        """Return a :class:`CompiledController` running :func:`foc_step_nb`."""
        from telecrane.disturbances import ActuatorFaults, WindPulse

        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        da, outer, _ = _streams(cfg, Ts, _n_max(n_steps), False)
        wind = WindPulse.none() if self.truth.wind is None else self.truth.wind
        faults = ActuatorFaults.none() if self.truth.faults is None else self.truth.faults
        params = FOCParams(
            p=np.asarray(self._plant(model).packed, dtype=np.float64),
            qd=np.array(ref),
            lam=np.array(cfg.lam),
            rho=np.array(cfg.rho),
            eta=np.array(cfg.eta),
            boundary=np.ones(3) if cfg.boundary is None else np.array(cfg.boundary),
            pw=np.asarray(wind.packed, dtype=np.float64),
            pf=np.asarray(faults.packed, dtype=np.float64),
            flags=np.array(
                [cfg.alpha == 1.0, 0, 0, switching_code(cfg.switching), outer.split],
                dtype=np.int64,
            ),
            inv_ts=1.0 / Ts,
            da_p=da.params,
            outer_p=outer.params,
        )
        state = FOCCompiledState(
            np.zeros(1, dtype=np.int64),
            da.init(),
            outer.stream.init(),
            np.zeros(3),
            np.zeros(64),
            np.zeros((3, 3)),
            np.zeros((3, 3)),
        )
        return CompiledController(foc_step_nb, params, state)

    def continuous_form(self, model: Any, ref: Any, x0: Any) -> ContinuousForm:
        """The oracle at alpha = 1 as a static law of (t, x): ``z`` is empty."""
        cfg = self.config
        if cfg.alpha != 1.0:
            raise ConfigError(
                f"FOC.continuous_form: exists for alpha = 1 only, got alpha={cfg.alpha}."
            )
        ref, x0 = validate_run(ref, x0)
        check_model(model)
        ctx = _FOCContext(
            cfg,
            self._plant(model),
            self.truth.wind,
            self.truth.faults,
            _law_arrays(cfg, ref),
            1.0,
            1,
            None,
            None,
        )

        def u_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            x = validate_x(x)
            _, v = _sliding_numpy(cfg, ctx.la, x[5:], x[:5] - ctx.la.qd)
            return _foc_u(ctx, float(t), x, v)[0]

        def dz_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            return np.zeros(0)

        return ContinuousForm(np.zeros(0), u_fn, dz_fn)


@numba.njit(cache=True)
def foc_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """Compiled oracle step (the twin of :meth:`FOC.step`)."""
    if k != state.k[0]:
        raise ValueError("foc_step_nb: sample index k does not follow the state's")
    wk = state.work
    f = wk[0:5]
    da = wk[5:10]
    e = wk[10:13]
    v = wk[13:16]
    w3 = wk[16:19]
    Lnom = wk[19:22]
    Jua = wk[22:25]
    wind = wk[25:28]
    Weq = wk[28:31]
    f0 = wk[31:34]
    fj = wk[34:37]
    uj = wk[37:40]
    rhs = wk[40:43]
    Meq = state.Meq
    A = state.A
    q = x[:5]
    dq = x[5:]
    fo_core_nb(params, state, q, dq, f, da, e, v, w3, Meq, Lnom, Jua)
    wind_force_nb(params.pw, t, wind)
    weq_nb(params.p, q, wind, Weq)
    for i in range(3):
        uj[i] = 0.0
    fault_force_nb(params.pf, t, q, dq, uj, f0)
    for j in range(3):
        for i in range(3):
            uj[i] = 0.0
        uj[j] = 1.0
        fault_force_nb(params.pf, t, q, dq, uj, fj)
        for i in range(3):
            A[i, j] = fj[i] - f0[i]
    for i in range(3):
        A[i, i] += Jua[i]
        rhs[i] = (
            Lnom[i] - Weq[i] - f0[i] - (Meq[i, 0] * w3[0] + Meq[i, 1] * w3[1] + Meq[i, 2] * w3[2])
        )
    solve3_nb(A, rhs, u_out)
    for i in range(3):
        A[i, i] -= Jua[i]
    for i in range(3):
        info_out[i] = e[i]
        info_out[3 + i] = -(
            Weq[i] + f0[i] + A[i, 0] * u_out[0] + A[i, 1] * u_out[1] + A[i, 2] * u_out[2]
        )
    state.k[0] = k + 1
