"""PID (59) as printed, and a stabilised PID of our own (not from the paper).

``PID`` (name ``"pid"``), eq. (59) with Table 2 gains and spec item 23::

    Ua = Jua^-1 [ L_nom - Meq (Kp ea + Kd dqa + Ki int_0^t eu dt) ]

``Ki`` is the 3x2 matrix of Table 2, so the integral acts on the *unactuated* errors only.
Linearised at the target this closed loop is unstable (an eigenvalue with real part about
+0.2, spec section 5): it is kept as printed and diverges.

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
saturates the output, not the integral).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numba
import numpy as np

from telecrane.controllers.base import (
    CompiledController,
    ContinuousForm,
    Controller,
    _copy_tuple,
    as_matrix,
    as_vector,
    check_k,
    check_model,
    check_positive_float,
    config_to_dict,
    set_field,
    validate_run,
    validate_x,
)
from telecrane.crane.kernels import reduced_nb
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


class PIDState(NamedTuple):
    """State of the PIDs (NumPy path).

    Attributes
    ----------
    ctx
        Immutable context (model, target, gains); shared by copies.
    k
        Index of the next sample.
    integral
        The integral state (PID: int eu (2,); StabilisedPID: int ea (3,)).
    prev
        The integrated signal at the previous sample (for the trapezoid).
    """

    ctx: Any
    k: int
    integral: np.ndarray
    prev: np.ndarray

    def copy(self) -> PIDState:
        return PIDState(self.ctx, self.k, self.integral.copy(), self.prev.copy())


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
    work: np.ndarray  # (32,)
    Meq: np.ndarray  # (3, 3)

    def copy(self) -> PIDCompiledState:
        return _copy_tuple(self)


class _PIDContext(NamedTuple):
    model: Any
    qd: np.ndarray
    Kx: np.ndarray  # (3, 10 + n_int)
    Ts: float
    int_lo: int
    n_int: int


def _pid_u(ctx: _PIDContext, model: Any, x: np.ndarray, integral: np.ndarray) -> np.ndarray:
    """``Ua = Jua^-1 [L_nom + Meq nu]`` with ``nu = -Kx [f, dq, I]``."""
    q, dq = x[:5], x[5:]
    red = model.reduced(q, dq)
    xi = np.concatenate([q - ctx.qd, dq, integral])
    nu = -ctx.Kx @ xi
    Meq = np.asarray(red.Meq, dtype=float)
    return (np.asarray(red.L_nom, dtype=float) + Meq @ nu) / np.asarray(red.Jua, dtype=float)


class _PIDBase(Controller):
    """Shared machinery of the two PIDs (subclasses provide ``_gains``)."""

    def _gains(self, model: Any, ref: np.ndarray) -> tuple[np.ndarray, int, int]:
        raise NotImplementedError

    def _context(self, model: Any, ref: np.ndarray, Ts: float) -> _PIDContext:
        Kx, int_lo, n_int = self._gains(model, ref)
        return _PIDContext(model, np.array(ref), Kx, Ts, int_lo, n_int)

    def init(self, model: Any, ref: Any, x0: Any, Ts: float, n_steps: int) -> PIDState:
        """Initial state: zero integral."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        ctx = self._context(model, ref, Ts)
        return PIDState(ctx, 0, np.zeros(ctx.n_int), np.zeros(ctx.n_int))

    def step(self, state: PIDState, k: int, t: float, x: Any):
        """Return ``(new_state, u (3,), info (6,) = [ea, 0, 0, 0])``; pure."""
        ctx = state.ctx
        check_k(state.k, k)
        x = validate_x(x)
        f = x[:5] - ctx.qd
        sig = f[ctx.int_lo : ctx.int_lo + ctx.n_int]
        if state.k == 0:
            integral = np.zeros(ctx.n_int)
        else:
            integral = state.integral + 0.5 * ctx.Ts * (state.prev + sig)
        u = _pid_u(ctx, ctx.model, x, integral)
        info = np.concatenate([f[:3], np.zeros(3)])
        return PIDState(ctx, state.k + 1, integral, sig.copy()), u, info

    def compile(self, model: Any, ref: Any, x0: Any, Ts: float, n_steps: int):
        """Return a :class:`CompiledController` running :func:`pid_step_nb`."""
        ref, x0, Ts, n_steps = validate_run(ref, x0, Ts, n_steps)
        check_model(model)
        ctx = self._context(model, ref, Ts)
        params = PIDParams(
            np.asarray(model.packed, dtype=np.float64),
            ctx.qd.copy(),
            ctx.Kx.copy(),
            Ts,
            ctx.int_lo,
        )
        state = PIDCompiledState(
            np.zeros(1, dtype=np.int64),
            np.zeros(ctx.n_int),
            np.zeros(ctx.n_int),
            np.zeros(32),
            np.zeros((3, 3)),
        )
        return CompiledController(pid_step_nb, params, state)

    def continuous_form(self, model: Any, ref: Any, x0: Any) -> ContinuousForm:
        """``z`` = the integral state (PID: int eu (2,); StabilisedPID: int ea (3,))."""
        ref, x0 = validate_run(ref, x0)
        check_model(model)
        ctx = self._context(model, ref, 1.0)

        def u_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            return _pid_u(ctx, model, validate_x(x), np.asarray(z, dtype=float))

        def dz_fn(t: float, x: np.ndarray, z: np.ndarray) -> np.ndarray:
            f = validate_x(x)[:5] - ctx.qd
            return f[ctx.int_lo : ctx.int_lo + ctx.n_int].copy()

        return ContinuousForm(np.zeros(ctx.n_int), u_fn, dz_fn)


class PID(_PIDBase):
    """The PID (59) exactly as printed (linearly unstable with the Table 2 gains)."""

    config_class = PIDConfig
    name = "pid"

    def _gains(self, model: Any, ref: np.ndarray) -> tuple[np.ndarray, int, int]:
        cfg = self.config
        Kx = np.zeros((3, 12))
        Kx[:, 0:3] = np.diag(cfg.Kp)
        Kx[:, 5:8] = np.diag(cfg.Kd)
        Kx[:, 10:12] = np.array(cfg.Ki)
        return Kx, 3, 2


@numba.njit(cache=True)
def pid_step_nb(params, state, k, t, x, u_out, info_out) -> None:
    """Compiled step of both PIDs (the twin of ``_PIDBase.step``)."""
    if k != state.k[0]:
        raise ValueError("pid_step_nb: sample index k does not follow the state's")
    w = state.work
    Lnom = w[0:3]
    Jua = w[3:6]
    nu = w[6:9]
    xi = w[9:32]
    Meq = state.Meq
    q = x[:5]
    dq = x[5:]
    reduced_nb(params.p, q, dq, Meq, Lnom, Jua)
    n_int = state.integral.shape[0]
    lo = params.int_lo
    for i in range(5):
        xi[i] = q[i] - params.qd[i]
        xi[5 + i] = dq[i]
    for j in range(n_int):
        sig = xi[lo + j]
        if k == 0:
            state.integral[j] = 0.0
        else:
            state.integral[j] += 0.5 * params.Ts * (state.prev[j] + sig)
        state.prev[j] = sig
        xi[10 + j] = state.integral[j]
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
    state.k[0] = k + 1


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


def _qu_ddot(model: Any, q: np.ndarray, dq: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Unactuated accelerations when ``qa_ddot = nu`` (rows 4-5 of M qdd + h = Q, Q_u = 0)."""
    M = model.mass_matrix(q)
    b, G, F = model.terms(q, dq)
    h = np.asarray(b) * dq + np.asarray(G) + np.asarray(F)
    return np.linalg.solve(M[3:, 3:], -(M[3:, :3] @ nu) - h[3:])


def reduced_linearization(model: Any, ref: Any, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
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

    def gains(self, model: Any, ref: Any) -> np.ndarray:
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

    def _gains(self, model: Any, ref: np.ndarray) -> tuple[np.ndarray, int, int]:
        return self.gains(model, ref), 0, 3
