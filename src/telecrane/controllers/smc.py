"""Sliding-mode controller (60)-(61), extended to all five motions as in the paper.

With ``ea = qa - qad``, ``eu = qu - qud`` and constant targets (docs/model.md#item-22)::

    s   = dqa + lam ea + rho eu                                             (61)
    Ueq = Jua^-1 [ L_nom - Meq (2 lam dqa + lam^2 ea + rho dqu + lam rho eu) ]  (s_dot + lam s = 0)
    Ua  = Ueq - K sw(s)          (working sign; ``sign="+"`` gives the printed Ua = Ueq + K sw(s))

``K = diag(K)`` acts directly on ``Ua`` (N m, N, N); ``sw`` is the switching function of Remark
1 (``sgn`` by default). The printed ``+K`` sign is destabilising (docs/model.md#item-22): it is
kept as an option so the paper's literal reading can be run. One source: ``step`` (NumPy engine)
and ``continuous_form`` run the compiled :func:`smc_step_nb`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.controllers.base import (
    CompiledController,
    ContinuousForm,
    Controller,
    _copy_tuple,
    as_matrix,
    as_vector,
    check_choice,
    check_model,
    config_to_dict,
    kernel_form,
    set_field,
    validate_run,
)
from telecrane.controllers.switching import (
    SWITCHING,
    resolve_boundary,
    switch_scalar_nb,
    switching_code,
)
from telecrane.crane.kernels import reduced_nb
from telecrane.crane.model import CraneModel
from telecrane.paper.setup import TABLE2


@dataclass(frozen=True)
class SMCConfig:
    """Configuration of the extended sliding-mode controller (60)-(61); Table 2."""

    name: ClassVar[str] = "smc"

    lam: tuple[float, ...] = TABLE2["smc"]["lam"]
    """lambda = diag(lam): sliding-surface gains (1/s)."""
    rho: tuple[tuple[float, ...], ...] = TABLE2["smc"]["rho"]
    """rho (3x2): weight of eu = [e_s, e_theta] in the sliding surface (1/s per m or rad)."""
    K: tuple[float, ...] = TABLE2["smc"]["K"]
    """K = diag(K): switching gains applied directly to Ua (N m, N, N)."""
    sign: str = "-"
    """Sign of the switching term: "-" (working, docs/model.md#item-22) or "+" (as printed in
    (60))."""
    switching: str = "sign"
    """Switching function: one of "sign", "sat", "tanh", "sigmoid" (Remark 1)."""
    boundary: float | tuple[float, ...] | None = None
    """Boundary width phi of the smooth switching functions (units of s; None: default)."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        set_field(self, "lam", as_vector(cls, "lam", self.lam, 3, positive=True))
        set_field(self, "rho", as_matrix(cls, "rho", self.rho, (3, 2), nonnegative=True))
        set_field(self, "K", as_vector(cls, "K", self.K, 3, nonnegative=True))
        check_choice(cls, "sign", self.sign, ("-", "+"))
        check_choice(cls, "switching", self.switching, SWITCHING)
        set_field(self, "boundary", resolve_boundary(cls, self.switching, self.boundary))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON/TOML-able) with the registry ``name``."""
        return config_to_dict(self)


FLAG_SWITCHING: int = 0
"""Index of the switching-function code in the SMC's compiled ``flags``."""

# offsets into the scratch vector ``work`` (16,): L_nom, Jua and the continuous form's info
_LN, _JU, _INFO = 0, 3, 8


class SMCParams(NamedTuple):
    """Numba-compatible parameters of the compiled SMC step."""

    p: np.ndarray
    qd: np.ndarray
    lam: np.ndarray
    rho: np.ndarray
    K: np.ndarray  # (3,), with the sign folded in: u = Ueq - K sw(s)
    boundary: np.ndarray
    flags: np.ndarray  # int64 (1,): flags[FLAG_SWITCHING]


class SMCCompiledState(NamedTuple):
    """Numba-compatible state of the compiled SMC step."""

    k: np.ndarray  # int64 (1,)
    work: np.ndarray  # (8,)
    Meq: np.ndarray  # (3, 3)

    def copy(self) -> SMCCompiledState:
        """Independent deep copy."""
        return _copy_tuple(self)


class SMC(Controller):
    """Extended sliding-mode controller (60)-(61) with the working sign (docs/model.md#item-22).

    The SMC is static: its state only counts samples. ``info = [s, 0, 0, 0]``.
    """

    config_class = SMCConfig
    name = "smc"

    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """Return a :class:`CompiledController` running :func:`smc_step_nb`."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        cfg = self.config
        sgn = -1.0 if cfg.sign == "-" else 1.0
        flags = np.zeros(1, dtype=np.int64)
        flags[FLAG_SWITCHING] = switching_code(cfg.switching)
        params = SMCParams(
            p=np.asarray(model.packed, dtype=np.float64),
            qd=np.array(ref, dtype=np.float64),
            lam=np.array(cfg.lam),
            rho=np.array(cfg.rho),
            K=-sgn * np.array(cfg.K),
            boundary=np.ones(3) if cfg.boundary is None else np.array(cfg.boundary),
            flags=flags,
        )
        state = SMCCompiledState(np.zeros(1, dtype=np.int64), np.zeros(16), np.zeros((3, 3)))
        return CompiledController(smc_step_nb, params, state)

    def continuous_form(self, model: CraneModel, ref: ArrayLike, x0: ArrayLike) -> ContinuousForm:
        """The SMC as a static law (:func:`smc_continuous_nb`): ``z`` is empty."""
        ref, x0 = validate_run(ref, x0)
        return kernel_form(smc_continuous_nb, self.compile(model, ref, x0, 1.0, 1), np.zeros(0))


@numba.njit(cache=True)
def smc_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """The law (60)-(61) at sample k: writes u and ``info = [s, 0, 0, 0]``."""
    if k != state.k[0]:
        raise ValueError("smc_step_nb: sample index k does not follow the state's")
    Lnom = state.work[_LN : _LN + 3]
    Jua = state.work[_JU : _JU + 3]
    Meq = state.Meq
    q = x[:5]
    dq = x[5:]
    reduced_nb(params.p, q, dq, Meq, Lnom, Jua)
    eu0 = q[3] - params.qd[3]
    eu1 = q[4] - params.qd[4]
    lam = params.lam
    rho = params.rho
    b0 = 0.0
    b1 = 0.0
    b2 = 0.0
    for i in range(3):
        ea = q[i] - params.qd[i]
        rho_eu = rho[i, 0] * eu0 + rho[i, 1] * eu1
        s = dq[i] + lam[i] * ea + rho_eu
        info_out[i] = s
        info_out[3 + i] = 0.0
        b = (
            2.0 * lam[i] * dq[i]
            + lam[i] * lam[i] * ea
            + rho[i, 0] * dq[3]
            + rho[i, 1] * dq[4]
            + lam[i] * rho_eu
        )
        if i == 0:
            b0 = b
        elif i == 1:
            b1 = b
        else:
            b2 = b
    for i in range(3):
        ueq = (Lnom[i] - (Meq[i, 0] * b0 + Meq[i, 1] * b1 + Meq[i, 2] * b2)) / Jua[i]
        sw = switch_scalar_nb(params.flags[FLAG_SWITCHING], info_out[i], params.boundary[i])
        u_out[i] = ueq - params.K[i] * sw
    state.k[0] = k + 1


@numba.njit(cache=True)
def smc_continuous_nb(params, state, t, x, z, u_out, dz_out) -> None:
    """The SMC as a static law for the continuous mode: the sampled step itself at k = 0 (the
    state only counts samples); ``z`` is empty."""
    state.k[0] = 0
    smc_step_nb(params, state, 0, t, x, u_out, state.work[_INFO : _INFO + 6])
