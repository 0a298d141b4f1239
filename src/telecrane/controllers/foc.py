"""The robust fractional-order control core (24) with the exact lumped term: an oracle.

The oracle knows everything the NFOC has to estimate: it is given the TRUE plant model
(after parameter uncertainty) and the true disturbance objects, and applies (24) with::

    L = L_true(q, dq) - H,   H = Weq(q, wind(t)) + f_fault(t, q, dq, Ua)
    Ua = Jua_true^-1 [ L - Meq_true w ]

where ``w`` is the same fractional bracket as in the NFOC (D^{2(1-alpha)} of v, eq. (24)) and
``L_true = Ba dqa + Beq dqu + Geq + Feq`` of the true plant. Under this law the true reduced
dynamics become exactly ``qa_ddot = -w`` (the closed form of ``docs/controllers.md`` holds
exactly up to the sampling). The fault force depends on ``Ua`` itself (``Phi2 = -0.8 Fl``);
it is affine in ``Ua`` for both readings of the luffing fault, so the oracle solves
``(diag(Jua) + A) Ua = L_true - Weq - f0 - Meq w`` exactly, with ``f0 = f_fault(Ua = 0)`` and
the columns of ``A`` from unit inputs (``f_fault(e_j) - f0``).

The truth is supplied with :meth:`FOC.with_truth` (``make_controller("foc")`` alone knows no
disturbance and uses the model given to ``init`` as the truth). One source: ``step`` (NumPy
engine) and ``continuous_form`` run the compiled :func:`foc_step_nb`. ``info`` reports ``e`` and,
in the Lhat slots, ``-H`` (the exact value of what the NFOC's network would have to learn when
the nominal model is exact).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.controllers._kernels import solve3_nb
from telecrane.controllers.base import (
    CompiledController,
    ContinuousForm,
    Controller,
    _copy_tuple,
    check_model,
    kernel_form,
    validate_run,
)
from telecrane.controllers.fo_law import (
    FOLawConfig,
    _n_max,
    _streams,
    fo_core_nb,
    fo_flags,
    meq_times_nb,
)
from telecrane.crane.kernels import weq_nb
from telecrane.crane.model import CraneModel
from telecrane.disturbances import ActuatorFaults, WindPulse, fault_force_nb, wind_force_nb
from telecrane.errors import ConfigError
from telecrane.fractional import StreamParams, StreamState


@dataclass(frozen=True)
class FOCConfig(FOLawConfig):
    """Configuration of the robust FOC core (24) used as an oracle (Table 2 controller gains)."""

    name: ClassVar[str] = "foc"


class _Truth(NamedTuple):
    plant: CraneModel | None
    wind: WindPulse | None
    faults: ActuatorFaults | None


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
    flags: np.ndarray  # int64 (N_FLAGS,), read as flags[FLAG_...] (telecrane.controllers.fo_law)
    inv_ts: float
    da_p: StreamParams
    outer_p: StreamParams


class FOCCompiledState(NamedTuple):
    """Numba-compatible state of the compiled FOC step."""

    k: np.ndarray
    da_s: StreamState
    outer_s: StreamState
    outer_prev: np.ndarray  # (3,)
    work: np.ndarray  # (64,)
    Meq: np.ndarray  # (3, 3)
    A: np.ndarray  # (3, 3)

    def copy(self) -> FOCCompiledState:
        """Independent deep copy."""
        return _copy_tuple(self)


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
        plant: CraneModel | None = None,
        wind: WindPulse | None = None,
        faults: ActuatorFaults | None = None,
    ) -> None:
        super().__init__(config)
        self._validate_truth(plant, wind, faults)
        if plant is not None and faults is not None:
            # The fault force of the '80 % efficiency' reading acts through the luff input map
            # of the plant: make the oracle's fault model match the true plant (as the
            # simulator does), whatever model the faults object was built for.
            faults = faults.for_model(plant)
        self.truth = _Truth(plant, wind, faults)

    def with_truth(
        self,
        plant: CraneModel | None = None,
        wind: WindPulse | None = None,
        faults: ActuatorFaults | None = None,
    ) -> FOC:
        """The same oracle given the true plant and disturbances (what the simulator applies)."""
        return FOC(self.config, plant, wind, faults)

    @staticmethod
    def _validate_truth(plant: object, wind: object, faults: object) -> None:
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

    def with_config(self, **changes: object) -> FOC:
        """The same oracle (same truth) with some config fields replaced."""
        return FOC(dataclasses.replace(self.config, **changes), *self.truth)

    def _plant(self, model: CraneModel) -> CraneModel:
        return model if self.truth.plant is None else self.truth.plant

    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """Return a :class:`CompiledController` running :func:`foc_step_nb` (``model`` is used
        only if no true plant was given)."""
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
            boundary=cfg.boundary_array(),
            pw=np.asarray(wind.packed, dtype=np.float64),
            pf=np.asarray(faults.packed, dtype=np.float64),
            flags=fo_flags(cfg, outer.split),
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

    def continuous_form(self, model: CraneModel, ref: ArrayLike, x0: ArrayLike) -> ContinuousForm:
        """The oracle at alpha = 1 as a static law of (t, x): ``z`` is empty."""
        cfg = self.config
        if cfg.alpha != 1.0:
            raise ConfigError(
                f"FOC.continuous_form: exists for alpha = 1 only, got alpha={cfg.alpha}."
            )
        ref, x0 = validate_run(ref, x0)
        return kernel_form(foc_continuous_nb, self.compile(model, ref, x0, 1.0, 1), np.zeros(0))


# offsets into the scratch vector ``work`` (64,); [_INFO, _INFO + 6) is the continuous form's info
_F, _DA, _E, _V, _W3, _LN, _JU = 0, 5, 10, 13, 16, 19, 22
_WIND, _WEQ, _F0, _FJ, _UJ, _RHS, _INFO = 25, 28, 31, 34, 37, 40, 43


@numba.njit(cache=True)
def foc_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """The oracle law (24) at sample k: writes u and ``info = [e, -H]``; mutates ``state``."""
    if k != state.k[0]:
        raise ValueError("foc_step_nb: sample index k does not follow the state's")
    wk = state.work
    f = wk[_F : _F + 5]
    da = wk[_DA : _DA + 5]
    e = wk[_E : _E + 3]
    v = wk[_V : _V + 3]
    w3 = wk[_W3 : _W3 + 3]
    Lnom = wk[_LN : _LN + 3]
    Jua = wk[_JU : _JU + 3]
    wind = wk[_WIND : _WIND + 3]
    Weq = wk[_WEQ : _WEQ + 3]
    f0 = wk[_F0 : _F0 + 3]
    fj = wk[_FJ : _FJ + 3]
    uj = wk[_UJ : _UJ + 3]
    rhs = wk[_RHS : _RHS + 3]
    Meq = state.Meq
    A = state.A
    q = x[:5]
    dq = x[5:]
    fo_core_nb(params, state, q, dq, f, da, e, v, w3, Meq, Lnom, Jua)
    wind_force_nb(params.pw, t, wind)
    weq_nb(params.p, q, wind, Weq)
    # the fault force is affine in Ua: f(u) = f0 + A u (columns from unit inputs)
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
    # (diag(Jua) + A) Ua = L_true - Weq - f0 - Meq w
    for i in range(3):
        A[i, i] += Jua[i]
        rhs[i] = Lnom[i] - Weq[i] - f0[i] - meq_times_nb(Meq, w3, i)
    solve3_nb(A, rhs, u_out)
    for i in range(3):
        A[i, i] -= Jua[i]
    for i in range(3):
        info_out[i] = e[i]
        info_out[3 + i] = -(
            Weq[i] + f0[i] + A[i, 0] * u_out[0] + A[i, 1] * u_out[1] + A[i, 2] * u_out[2]
        )
    state.k[0] = k + 1


@numba.njit(cache=True)
def foc_continuous_nb(params, state, t, x, z, u_out, dz_out) -> None:
    """The oracle at alpha = 1 as a static law: the sampled step itself (no stream is touched
    at alpha = 1, so a step at k = 0 is the law at ``(t, x)``); ``z`` is empty."""
    state.k[0] = 0
    foc_step_nb(params, state, 0, t, x, u_out, state.work[_INFO : _INFO + 6])
