"""PID (59) as printed, and a stabilised PID of our own (not from the paper).

``PID`` (name ``"pid"``), eq. (59) with Table 2 gains and docs/model.md#item-23::

    Ua = Jua^-1 [ L_nom - Meq (Kp ea + Kd dqa + Ki int_0^t eu dt) ]

``Ki`` is the 3x2 matrix of Table 2, so the integral acts on the *unactuated* errors only.
Linearised at the target this closed loop is unstable (an eigenvalue with real part about
+0.2, docs/model.md#item-23): it is kept as printed and diverges.

``StabilisedPID`` (name ``"pid-stabilised"``; ours): the same feedback-linearising structure
``Ua = Jua^-1 [L_nom + Meq nu]`` (so that ``qa_ddot = nu`` exactly for the nominal model), with
the virtual acceleration::

    nu = -(Kp ea + Ki int_0^t ea dt + Kd dqa + Kpu eu + Kdu dqu)

i.e. PD on the actuated errors, PD on the unactuated errors (without it the swing is an
undamped pendulum), a small integral of ``ea`` and no integral of ``eu``. The 3x13 gain matrix
is the LQR gain of the reduced dynamics linearised at the target with the nominal model
(``qa_ddot = nu``; ``qu_ddot = -Muu^-1 (Mua nu + b_u dqu + G_u + F_u)`` by central
differences), with the diagonal weights of :class:`StabilisedPIDConfig`. LQR guarantees all
closed-loop eigenvalues of that linearisation in the left half plane (a test checks it on the
full plant, linearised independently).

The sampled integrals are cumulative trapezoids including the current sample
(``I_k = I_{k-1} + Ts (x_{k-1} + x_k) / 2``), the same rule as the fractional ``I^1`` stream.
Neither PID has anti-windup (an :class:`~telecrane.controllers.limits.ActuatorLimits` wrapper
saturates the output, not the integral). One source: ``step`` (NumPy engine) and
``continuous_form`` run the compiled pieces of :func:`pid_step_nb`.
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
    check_model,
    check_positive_float,
    config_to_dict,
    kernel_form,
    set_field,
    validate_run,
)
from telecrane.crane.kernels import reduced_nb
from telecrane.crane.model import CraneModel
from telecrane.errors import ConfigError
from telecrane.paper.setup import TABLE2

# =============================================================================================
# printed PID (59)
# =============================================================================================


@dataclass(frozen=True)
class PIDConfig:
    """Configuration of the PID (59) as printed; Table 2."""

    name: ClassVar[str] = "pid"

    Kp: tuple[float, ...] = TABLE2["pid"]["Kp"]
    """Kp = diag(Kp): proportional gains on ea (1/s^2)."""
    Kd: tuple[float, ...] = TABLE2["pid"]["Kd"]
    """Kd = diag(Kd): derivative gains on dqa (1/s)."""
    Ki: tuple[tuple[float, ...], ...] = TABLE2["pid"]["Ki"]
    """Ki (3x2): integral gains on int eu, eu = [e_s, e_theta] (1/s^3 per m or rad)."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        set_field(self, "Kp", as_vector(cls, "Kp", self.Kp, 3))
        set_field(self, "Kd", as_vector(cls, "Kd", self.Kd, 3))
        set_field(self, "Ki", as_matrix(cls, "Ki", self.Ki, (3, 2)))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON/TOML-able) with the registry ``name``."""
        return config_to_dict(self)


class PIDParams(NamedTuple):
    """Numba-compatible parameters of both compiled PIDs: ``nu = -Kx @ [ea, eu, dqa, dqu, I]``.

    The printed PID is the special case with ``Kx = [Kp, 0, Kd, 0, Ki]`` and ``I = int eu``.
    """

    p: np.ndarray
    qd: np.ndarray
    Kx: np.ndarray  # (3, 10 + n_int)
    Ts: float
    int_lo: int  # index into f = [ea, eu] of the first integrated signal (0: ea, 3: eu)


class PIDCompiledState(NamedTuple):
    """Numba-compatible state of the compiled PIDs."""

    k: np.ndarray  # int64 (1,)
    integral: np.ndarray  # (n_int,)
    prev: np.ndarray  # (n_int,)
    work: np.ndarray  # (40,)
    Meq: np.ndarray  # (3, 3)

    def copy(self) -> PIDCompiledState:
        """Independent deep copy."""
        return _copy_tuple(self)


class _PIDBase(Controller):
    """Shared machinery of the two PIDs (subclasses provide ``_gains``)."""

    def _gains(self, model: CraneModel, ref: np.ndarray) -> tuple[np.ndarray, int, int]:
        raise NotImplementedError

    def compile(
        self, model: CraneModel, ref: ArrayLike, x0: ArrayLike, Ts: float, n_steps: int
    ) -> CompiledController:
        """Return a :class:`CompiledController` running :func:`pid_step_nb`."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        Kx, int_lo, n_int = self._gains(model, ref)
        params = PIDParams(
            np.asarray(model.packed, dtype=np.float64),
            np.array(ref),
            np.array(Kx),
            Ts,
            int_lo,
        )
        state = PIDCompiledState(
            np.zeros(1, dtype=np.int64),
            np.zeros(n_int),
            np.zeros(n_int),
            np.zeros(40),
            np.zeros((3, 3)),
        )
        return CompiledController(pid_step_nb, params, state)

    def continuous_form(self, model: CraneModel, ref: ArrayLike, x0: ArrayLike) -> ContinuousForm:
        """``z`` = the integral state (PID: int eu (2,); StabilisedPID: int ea (3,));
        :func:`pid_continuous_nb`."""
        ref, x0 = validate_run(ref, x0)
        cc = self.compile(model, ref, x0, 1.0, 1)
        return kernel_form(pid_continuous_nb, cc, np.zeros(cc.state.integral.shape[0]))


class PID(_PIDBase):
    """The PID (59) exactly as printed (linearly unstable with the Table 2 gains)."""

    config_class = PIDConfig
    name = "pid"

    def _gains(self, model: CraneModel, ref: np.ndarray) -> tuple[np.ndarray, int, int]:
        cfg = self.config
        Kx = np.zeros((3, 12))
        Kx[:, 0:3] = np.diag(cfg.Kp)
        Kx[:, 5:8] = np.diag(cfg.Kd)
        Kx[:, 10:12] = np.array(cfg.Ki)
        return Kx, 3, 2


# offsets into the scratch vector ``work`` (40,): L_nom, Jua, nu (3 each), xi = [f, dq, I]
# (23 slots: 10 plus the integrals) and the continuous form's info (6)
_LN, _JU, _NU, _XI, _INFO = 0, 3, 6, 9, 32


@numba.njit(cache=True, inline="always")
def pid_errors_nb(params, q, dq, xi) -> None:
    """``xi[:10] = [q - qd, dq]``: the errors and rates the gains act on."""
    for i in range(5):
        xi[i] = q[i] - params.qd[i]
        xi[5 + i] = dq[i]


@numba.njit(cache=True, inline="always")
def pid_input_nb(params, state, q, dq, xi, n_int, u_out, info_out) -> None:
    """``Ua = Jua^-1 [L_nom + Meq nu]`` with ``nu = -Kx xi``, ``xi = [f, dq, I]`` (in place)."""
    w = state.work
    Lnom = w[_LN : _LN + 3]
    Jua = w[_JU : _JU + 3]
    nu = w[_NU : _NU + 3]
    Meq = state.Meq
    reduced_nb(params.p, q, dq, Meq, Lnom, Jua)
    Kx = params.Kx
    for i in range(3):
        acc = 0.0
        for j in range(10 + n_int):
            acc += Kx[i, j] * xi[j]
        nu[i] = -acc
    for i in range(3):
        u_out[i] = (Lnom[i] + Meq[i, 0] * nu[0] + Meq[i, 1] * nu[1] + Meq[i, 2] * nu[2]) / Jua[i]
        info_out[i] = xi[i]
        info_out[3 + i] = 0.0


@numba.njit(cache=True)
def pid_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """Both PIDs at sample k; the integral is the cumulative trapezoid (module docstring)."""
    if k != state.k[0]:
        raise ValueError("pid_step_nb: sample index k does not follow the state's")
    xi = state.work[_XI:_INFO]
    q = x[:5]
    dq = x[5:]
    pid_errors_nb(params, q, dq, xi)
    n_int = state.integral.shape[0]
    lo = params.int_lo
    for j in range(n_int):
        sig = xi[lo + j]
        if k == 0:
            state.integral[j] = 0.0
        else:
            state.integral[j] += 0.5 * params.Ts * (state.prev[j] + sig)
        state.prev[j] = sig
        xi[10 + j] = state.integral[j]
    pid_input_nb(params, state, q, dq, xi, n_int, u_out, info_out)
    state.k[0] = k + 1


@numba.njit(cache=True)
def pid_continuous_nb(params, state, t, x, z, u_out, dz_out) -> None:
    """Both PIDs in the continuous mode: ``I = z`` and ``dz = the integrated errors``."""
    xi = state.work[_XI:_INFO]
    q = x[:5]
    dq = x[5:]
    pid_errors_nb(params, q, dq, xi)
    n_int = z.shape[0]
    for j in range(n_int):
        dz_out[j] = xi[params.int_lo + j]
        xi[10 + j] = z[j]
    pid_input_nb(params, state, q, dq, xi, n_int, u_out, state.work[_INFO : _INFO + 6])


# =============================================================================================
# stabilised PID (ours)
# =============================================================================================


@dataclass(frozen=True)
class StabilisedPIDConfig:
    """Configuration of the stabilised PID (ours, not the paper's): LQR weights.

    The cost is ``int (xi^T Q xi + nu^T R nu) dt`` with ``xi = [ea, eu, dqa, dqu, int ea]`` and
    ``Q = diag(q_ea, q_eu, q_dqa, q_dqu, q_int)``, ``R = diag(r)`` (``nu`` in rad/s^2 or m/s^2).
    """

    name: ClassVar[str] = "pid-stabilised"

    q_ea: tuple[float, ...] = (1.0, 1.0, 1.0)
    """Weights of the actuated position errors (1/rad^2 or 1/m^2)."""
    q_eu: tuple[float, ...] = (1.0, 1.0)
    """Weights of the unactuated errors [e_s, e_theta]."""
    q_dqa: tuple[float, ...] = (1.0, 1.0, 1.0)
    """Weights of the actuated rates (s^2/rad^2 or s^2/m^2)."""
    q_dqu: tuple[float, ...] = (1.0, 1.0)
    """Weights of the unactuated rates."""
    q_int: tuple[float, ...] = (0.1, 0.1, 0.1)
    """Weights of the integrals of ea (small: the integral only removes model offsets; with
    0.1 the slowest closed-loop pole is about -0.32 1/s at the paper's target)."""
    r: tuple[float, ...] = (1.0, 1.0, 1.0)
    """Weights of the virtual accelerations nu (s^4/rad^2 or s^4/m^2)."""
    eps: float = 1e-6
    """Relative step of the central differences of the linearisation (-)."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        for name, n in (("q_ea", 3), ("q_eu", 2), ("q_dqa", 3), ("q_dqu", 2), ("q_int", 3)):
            set_field(self, name, as_vector(cls, name, getattr(self, name), n, nonnegative=True))
        set_field(self, "r", as_vector(cls, "r", self.r, 3, positive=True))
        set_field(self, "eps", check_positive_float(cls, "eps", self.eps))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON/TOML-able) with the registry ``name``."""
        return config_to_dict(self)


def _qu_ddot(model: CraneModel, q: np.ndarray, dq: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Unactuated accelerations when ``qa_ddot = nu`` (rows 4-5 of M qdd + h = Q, Q_u = 0)."""
    M = model.mass_matrix(q)
    b, G, F = model.terms(q, dq)
    h = np.asarray(b) * dq + np.asarray(G) + np.asarray(F)
    return np.linalg.solve(M[3:, 3:], -(M[3:, :3] @ nu) - h[3:])


def reduced_linearization(
    model: CraneModel, ref: ArrayLike, eps: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """Linearisation ``(A (13, 13), B (13, 3))`` of the feedback-linearised reduced dynamics.

    State ``xi = [ea (3), eu (2), dqa (3), dqu (2), int ea (3)]`` at the target ``ref`` with zero
    rates, input ``nu = qa_ddot`` (the actuated part is exact after ``Ua = Jua^-1[L_nom + Meq
    nu]``; the unactuated part by central differences of relative step ``eps``).
    """
    qd = np.asarray(ref, dtype=float)
    z = np.zeros(5)
    Jx = np.zeros((2, 10))
    for i in range(10):
        hstep = eps * max(1.0, abs(qd[i])) if i < 5 else eps
        xp = np.concatenate([qd, z])
        xm = xp.copy()
        xp[i] += hstep
        xm[i] -= hstep
        Jx[:, i] = (
            _qu_ddot(model, xp[:5], xp[5:], np.zeros(3))
            - _qu_ddot(model, xm[:5], xm[5:], np.zeros(3))
        ) / (2 * hstep)
    Jn = np.zeros((2, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = eps
        Jn[:, j] = (_qu_ddot(model, qd, z, e) - _qu_ddot(model, qd, z, -e)) / (2 * eps)
    A = np.zeros((13, 13))
    B = np.zeros((13, 3))
    A[0:5, 5:10] = np.eye(5)
    A[8:10, 0:10] = Jx
    B[5:8, :] = np.eye(3)
    B[8:10, :] = Jn
    A[10:13, 0:3] = np.eye(3)
    return A, B


class StabilisedPID(_PIDBase):
    """A stabilised PID of our own (name ``"pid-stabilised"``): LQR-tuned PD + small I on ea."""

    config_class = StabilisedPIDConfig
    name = "pid-stabilised"

    def gains(self, model: CraneModel, ref: ArrayLike) -> np.ndarray:
        """The 3x13 gain ``K`` of ``nu = -K [ea, eu, dqa, dqu, int ea]`` (LQR at the target)."""
        import scipy.linalg

        cfg = self.config
        A, B = reduced_linearization(model, ref, cfg.eps)
        Q = np.diag(np.concatenate([cfg.q_ea, cfg.q_eu, cfg.q_dqa, cfg.q_dqu, cfg.q_int]))
        R = np.diag(cfg.r)
        try:
            P = scipy.linalg.solve_continuous_are(A, B, Q, R)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ConfigError(
                f"StabilisedPID: the LQR design failed ({exc}); the weights {cfg} give no "
                f"stabilising solution; make every q_* weight positive."
            ) from exc
        return np.linalg.solve(R, B.T @ P)

    def _gains(self, model: CraneModel, ref: np.ndarray) -> tuple[np.ndarray, int, int]:
        return self.gains(model, ref), 0, 3
