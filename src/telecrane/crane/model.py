"""The 5-DOF telescopic boom crane (Section 2 and the Appendix of Tuan & Duong 2022).

This module is the readable NumPy reference; `telecrane.crane.kernels` holds the compiled twins
(tested to agree to 1e-12). Equations (docs/model.md, section 3)::

    M(q) qdd + b .* qdot + G(q) + F(q, qdot) = Q(q, u, wind, fault)          (1)-(5)
    Meq qdd_a + Ba qdot_a + Beq qdot_u + Geq + Feq = Jua Ua + Weq + Delta beta Phi   (9)-(14)

State ``x = [phi, psi, q, s, theta, phi_dot, psi_dot, q_dot, s_dot, theta_dot]``:

=========  =====================================  ====  ===================================
symbol     meaning                                unit  sign / range
=========  =====================================  ====  ===================================
phi        hoisting-drum angle                    rad   > 0 winds the rope in (shortens s)
psi        boom luff angle above the horizontal   rad   (-pi/2, pi/2), 30 deg at start
q          boom extension (top-section travel)    m     > 0 extends the boom
s          rope length from the tip to payload    m     > 0 (checked)
theta      payload swing from the vertical        rad   > 0 outward (away from the pivot)
=========  =====================================  ====  ===================================

Inputs ``u = [Mh, Fl, Fe]``: drum torque [N m], luffing-cylinder force [N], telescopic-cylinder
force [N]. Wind ``[wB, wC, wp]`` [N] on the base section, top section and payload (+x: the
horizontal direction of the boom, outward).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from telecrane.crane import kernels as _k
from telecrane.crane.params import CraneParams, ModelOptions, SpringReferences
from telecrane.crane.statics import spring_references, static_deformations
from telecrane.errors import ConfigError, ModelError

__all__ = [
    "CraneModel",
    "Reduced",
    "check_rope_length",
    "spring_references",
    "static_deformations",
]

STATE_NAMES = ("phi", "psi", "q", "s", "theta", "phi_dot", "psi_dot", "q_dot", "s_dot", "theta_dot")
STATE_UNITS = ("rad", "rad", "m", "m", "rad", "rad/s", "rad/s", "m/s", "m/s", "rad/s")
INPUT_NAMES = ("Mh", "Fl", "Fe")
INPUT_UNITS = ("N m", "N", "N")


def check_rope_length(s: float, name: str = "q") -> None:
    """Raise :class:`ModelError` unless the rope length ``s = name[3]`` is > 0 m."""
    if not s > 0.0:
        raise ModelError(
            f"{name}[3] (rope length s): expected s > 0 m, got {s!r}; the payload "
            "model (m55 = mp s^2) is singular at s = 0; keep the target and state s > 0."
        )


class Reduced(NamedTuple):
    """Reduced (actuated) dynamics (9)-(13) at one state, with ``K = Mau Muu^-1``."""

    Meq: np.ndarray
    """(3, 3) Maa - Mau Muu^-1 Mua, eq. (10); closed form diag(Jh, Jt+Jb+mb lb^2/4+mt Lt^2, mt)"""
    Ba: np.ndarray
    """(3,) diagonal of Ba = diag(b1, b2, b3)"""
    Beq: np.ndarray
    """(3, 2) -Mau Muu^-1 Bu, eq. (11)"""
    Geq: np.ndarray
    """(3,) Ga - Mau Muu^-1 Gu, eq. (12)"""
    Feq: np.ndarray
    """(3,) Fa - Mau Muu^-1 Fu, eq. (13)"""
    Jua: np.ndarray
    """(3,) diagonal of the input map Jua = diag(1, cos psi, 1) (or the geometric arm)"""
    L_nom: np.ndarray
    """(3,) Ba qdot_a + Beq qdot_u + Geq + Feq: the nominal lumped term of eq. (44) without H"""

    def copy(self) -> Reduced:
        return Reduced(*(np.array(a, copy=True) for a in self))


def _as_vector(name: str, v: ArrayLike, n: int) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{name}: expected {n} real numbers, got {v!r}.") from exc
    if a.shape != (n,):
        raise ModelError(
            f"{name}: expected shape ({n},), got shape {a.shape}; pass a 1-D array of {n} floats."
        )
    if not math.isfinite(a.sum()):  # fast path: the sum is finite iff all are (short of overflow)
        bad = [i for i in range(n) if not math.isfinite(a[i])]
        raise ModelError(
            f"{name}: expected finite values, got {a.tolist()} (non-finite at indices {bad}); "
            "a NaN or inf in the state usually means the simulation diverged earlier."
        )
    return a


@dataclass(frozen=True)
class CraneModel:
    """The crane plant: M(q) qdd + b .* qdot + G(q) + F(q, qdot) = Q (eqs. 1-5, Appendix).

    Parameters
    ----------
    params
        Physical parameters (Table 1).
    options
        Readings of the paper (docs/model.md, section 5).
    references
        Spring rest positions and rope pre-tension; by default derived from ``params`` and
        ``options.spring_ref`` (:func:`spring_references`). Pass them
        explicitly to keep a perturbed plant (e.g. a heavier payload) on the references of
        the nominal crane, so that it sags instead of starting in its own equilibrium.

    Notes
    -----
    Every public method validates its inputs (shape, finiteness, rope length s > 0) and raises
    :class:`telecrane.errors.ModelError`; the compiled kernels in
    :mod:`telecrane.crane.kernels` take :attr:`packed` and do no checking.
    """

    params: CraneParams = field(default_factory=CraneParams)
    options: ModelOptions = field(default_factory=ModelOptions)
    references: SpringReferences | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.params, CraneParams):
            raise ConfigError(
                f"CraneModel.params: expected a CraneParams, got {type(self.params).__name__}."
            )
        if not isinstance(self.options, ModelOptions):
            raise ConfigError(
                f"CraneModel.options: expected a ModelOptions, got {type(self.options).__name__}."
            )
        if self.references is None:
            object.__setattr__(
                self, "references", spring_references(self.params, self.options.spring_ref)
            )
        else:
            ref = SpringReferences(*[float(v) for v in self.references])
            if not all(math.isfinite(v) for v in ref) or ref.s0 <= 0.0:
                raise ConfigError(
                    f"CraneModel.references: expected finite values with s0 > 0, got {ref}."
                )
            object.__setattr__(self, "references", ref)

    # ----------------------------------------------------------------- packing
    @cached_property
    def _packed(self) -> np.ndarray:
        p, o, r = self.params, self.options, self.references
        assert r is not None
        v = np.zeros(_k.N_PACKED)
        v[_k.I_MP], v[_k.I_LT], v[_k.I_LB], v[_k.I_MT], v[_k.I_MB] = p.mp, p.lt, p.lb, p.mt, p.mb
        v[_k.I_JT], v[_k.I_JB], v[_k.I_KP], v[_k.I_BP], v[_k.I_KL] = p.Jt, p.Jb, p.kp, p.bp, p.kl
        v[_k.I_BL], v[_k.I_KE], v[_k.I_BE], v[_k.I_RH], v[_k.I_JH] = p.bl, p.ke, p.be, p.Rh, p.Jh
        v[_k.I_A], v[_k.I_D], v[_k.I_N], v[_k.I_K] = p.a, p.d, p.n, p.k
        v[_k.I_GAMMA], v[_k.I_LAM], v[_k.I_G] = p.gamma, p.lam, p.g
        v[_k.I_B2C] = 1.0 if o.b2_corrected else 0.0
        v[_k.I_LUFFGEO] = 1.0 if o.luff_input == "geometric" else 0.0
        v[_k.I_WINDGEO] = 1.0 if o.wind_map == "geometric" else 0.0
        v[_k.I_PHI0], v[_k.I_PSI0], v[_k.I_Q0], v[_k.I_S0] = r.phi0, r.psi0, r.q0, r.s0
        v[_k.I_LLS], v[_k.I_LES], v[_k.I_T0] = r.lls, r.les, r.T0
        v[_k.I_LL0] = self.cylinder_length(r.psi0)
        return v

    @property
    def packed(self) -> np.ndarray:
        """Packed float64 parameter vector (fresh copy) for the kernels; layout in `kernels`."""
        return self._packed.copy()

    # ----------------------------------------------------------------- validation
    def _check_q(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        a = _as_vector(name, q, 5)
        check_rope_length(a[3], name)
        return a

    def check_x(self, x: ArrayLike) -> np.ndarray:
        """``x`` as a float array (10,), or a clear :class:`ModelError` (shape, finite, s > 0)."""
        a = _as_vector("x", x, 10)
        if not a[3] > 0.0:
            self._check_q(a[:5], "x[:5]")  # raises the rope-length error
        return a

    _check_x = check_x  # the former private name (kept for callers outside telecrane.crane)

    # ----------------------------------------------------------------- geometry
    def cylinder_length(self, psi: float) -> float:
        """ll(psi) = sqrt(n^2 + d^2 - 2 n d cos(gamma - lam + psi)) [m] (docs/model.md#item-2)."""
        p = self.params
        beta = p.gamma - p.lam + psi
        return math.sqrt(p.n**2 + p.d**2 - 2.0 * p.n * p.d * math.cos(beta))

    def cylinder_arm(self, psi: float) -> float:
        """dll/dpsi = n d sin(gamma - lam + psi) / ll(psi) [m]."""
        p = self.params
        return p.n * p.d * math.sin(p.gamma - p.lam + psi) / self.cylinder_length(psi)

    def rope_stretch(self, q: np.ndarray) -> float:
        """xi = Rh (phi - phi0) + a (s - s0) + (q - q0) [m] relative to the references."""
        r, p = self.references, self.params
        assert r is not None
        return p.Rh * (q[0] - r.phi0) + p.a * (q[3] - r.s0) + (q[2] - r.q0)

    # ----------------------------------------------------------------- dynamics
    def mass_matrix(self, q: ArrayLike) -> np.ndarray:
        """M(q) (5, 5), symmetric positive definite (Appendix: m11..m55)."""
        q = self._check_q(q)
        p = self.params
        _, psi, qq, s, th = q
        L = 0.5 * (p.lt + p.lb) + qq
        Lt = 0.5 * p.lb + qq
        S, C = math.sin(th - psi), math.cos(th - psi)
        M = np.zeros((5, 5))
        M[0, 0] = p.Jh
        M[1, 1] = p.Jt + p.Jb + 0.25 * p.mb * p.lb**2 + p.mp * (L**2 + p.k**2) + p.mt * Lt**2
        M[2, 2] = p.mp + p.mt
        M[3, 3] = p.mp
        M[4, 4] = p.mp * s**2
        M[1, 2] = M[2, 1] = p.mp * p.k
        M[1, 3] = M[3, 1] = p.mp * (p.k * S - L * C)
        M[1, 4] = M[4, 1] = p.mp * s * (p.k * C + L * S)
        M[2, 3] = M[3, 2] = p.mp * S
        M[2, 4] = M[4, 2] = p.mp * s * C
        return M

    def terms(self, q: ArrayLike, dq: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(b, G, F), each (5,), with M qdd + b .* qdot + G + F = Q (Appendix).

        ``b`` holds the diagonal "damping" coefficients b1..b5; b2 and b5 carry the
        Coriolis-type parts [mp lt + (mp + mt) lb + 2 (mp + mt) q] qdot and 2 mp s sdot.
        """
        q = self._check_q(q)
        dq = _as_vector("dq", dq, 5)
        p, o, r = self.params, self.options, self.references
        assert r is not None
        _, psi, qq, s, th = q
        dphi, dpsi, dqq, ds, dth = dq
        mp, mt, lt, lb, k, g, a, Rh = p.mp, p.mt, p.lt, p.lb, p.k, p.g, p.a, p.Rh
        L = 0.5 * (lt + lb) + qq
        Lt = 0.5 * lb + qq
        S, C = math.sin(th - psi), math.cos(th - psi)
        arm = self.cylinder_arm(psi)
        ll = self.cylinder_length(psi)
        xi = self.rope_stretch(q)
        q_coef = 2.0 * (mp + mt) if o.b2_corrected else 2.0 * mt + mp
        b = np.array(
            [
                p.bp * Rh**2,
                (mp * lt + (mp + mt) * lb + q_coef * qq) * dqq + p.bl * arm**2,
                p.bp + p.be,
                p.bp * a**2,
                2.0 * mp * s * ds,
            ]
        )
        G = np.array(
            [
                Rh * r.T0,
                (mp * L + 0.5 * p.mb * lb + mt * Lt) * g * math.cos(psi),
                (mp + mt) * g * math.sin(psi) + r.T0,
                a * r.T0 - mp * g * math.cos(th),
                mp * g * s * math.sin(th),
            ]
        )
        ll0 = self.cylinder_length(r.psi0)
        F = np.array(
            [
                p.bp * Rh * (a * ds + dqq) + p.kp * Rh * xi,
                2 * mp * ds * dth * (L * S + k * C)
                + mp * s * dth**2 * (L * C - k * S)
                + mp * k * g * math.sin(psi)
                + p.kl * (r.lls + ll - ll0) * arm,
                p.ke * (r.les + qq - r.q0)
                + p.kp * xi
                + p.bp * (Rh * dphi + a * ds)
                - (mp * L + mt * Lt) * dpsi**2
                + mp * (2 * ds * dth * C - s * dth**2 * S),
                p.bp * a * (Rh * dphi + dqq)
                + p.kp * a * xi
                - mp * (k * dpsi**2 + 2 * dqq * dpsi) * C
                - mp * L * dpsi**2 * S
                - mp * s * dth**2,
                mp * s * dpsi * ((2 * dqq + k * dpsi) * S - L * dpsi * C),
            ]
        )
        return b, G, F

    def input_map(self, q: ArrayLike) -> np.ndarray:
        """Jua (3,), the diagonal of the input map: [1, cos psi, 1] or [1, dll/dpsi, 1]."""
        q = self._check_q(q)
        if self.options.luff_input == "geometric":
            return np.array([1.0, self.cylinder_arm(q[1]), 1.0])
        return np.array([1.0, math.cos(q[1]), 1.0])

    def wind_force(self, q: ArrayLike, wind: ArrayLike) -> np.ndarray:
        """Generalised force (5,) of the wind ``[wB, wC, wp]`` [N] (eqs. 2-5 or geometric)."""
        q = self._check_q(q)
        wB, wC, wp = _as_vector("wind", wind, 3)
        p = self.params
        _, psi, qq, s, th = q
        if self.options.wind_map == "geometric":
            L = 0.5 * (p.lt + p.lb) + qq
            Lt = 0.5 * p.lb + qq
            # virtual work of horizontal forces at x_B = lb/2 cos psi, x_C = Lt cos psi and
            # x_p = L cos psi + k sin psi + s sin theta
            return np.array(
                [
                    0.0,
                    -wB * 0.5 * p.lb * math.sin(psi)
                    - wC * Lt * math.sin(psi)
                    + wp * (p.k * math.cos(psi) - L * math.sin(psi)),
                    (wC + wp) * math.cos(psi),
                    wp * math.sin(th),
                    wp * s * math.cos(th),
                ]
            )
        return np.array([0.0, -wB * math.sin(psi), wC * math.cos(psi), 0.0, wp * s * math.cos(th)])

    def generalized_force(
        self,
        q: ArrayLike,
        dq: ArrayLike,
        u: ArrayLike,
        wind: ArrayLike | None = None,
        fault: ArrayLike | None = None,
    ) -> np.ndarray:
        """Q (5,) = [Jua u + fault, 0, 0] + wind map (eqs. 1-5 right-hand sides).

        Parameters
        ----------
        q, dq
            Coordinates and rates (5,).
        u
            [Mh, Fl, Fe] (3,) in N m, N, N.
        wind
            [wB, wC, wp] (3,) in N, or None for no wind.
        fault
            Additive generalised force (3,) on (phi, psi, q), e.g. Delta beta(t) Phi of eq. (6),
            or None.
        """
        q = self._check_q(q)
        _as_vector("dq", dq, 5)
        u = _as_vector("u", u, 3)
        Q = np.zeros(5)
        Q[:3] = self.input_map(q) * u
        if wind is not None:
            Q += self.wind_force(q, wind)
        if fault is not None:
            Q[:3] += _as_vector("fault", fault, 3)
        return Q

    def accelerations(self, q: ArrayLike, dq: ArrayLike, Q: ArrayLike) -> np.ndarray:
        """qdd (5,) = M(q)^-1 (Q - b .* qdot - G - F) (dense solve; the reference path)."""
        q = self._check_q(q)
        dq = _as_vector("dq", dq, 5)
        Q = _as_vector("Q", Q, 5)
        b, G, F = self.terms(q, dq)
        return np.linalg.solve(self.mass_matrix(q), Q - b * dq - G - F)

    def rhs(self, t: float, x: ArrayLike, u: ArrayLike, params: object = None) -> np.ndarray:
        """dx/dt (10,) for inputs u = [Mh, Fl, Fe], no disturbance (python-control order).

        ``params`` is accepted (and must be None or empty) so that the method plugs into
        ``control.nlsys`` directly.
        """
        if params:
            raise ConfigError(
                f"CraneModel.rhs: parameters are fixed by the model, got params={params!r}; "
                "build a new CraneModel with dataclasses.replace instead."
            )
        x = self.check_x(x)
        q, dq = x[:5], x[5:]
        Q = self.generalized_force(q, dq, u)
        return np.concatenate([dq, self.accelerations(q, dq, Q)])

    def rhs_compiled(
        self, t: float, x: ArrayLike, u: ArrayLike, params: object = None
    ) -> np.ndarray:
        """Same as :meth:`rhs` through the Numba kernels (validated, allocates the output)."""
        x = self.check_x(x)
        u = _as_vector("u", u, 3)
        p = self._packed
        Q = np.empty(5)
        _k.generalized_force_nb(p, x[:5], x[5:], u, _ZERO3, _ZERO3, Q)
        out = np.empty(10)
        _k.rhs_nb(p, x, Q, out)
        if params:
            raise ConfigError(
                f"CraneModel.rhs_compiled: parameters are fixed by the model, got {params!r}."
            )
        return out

    # ----------------------------------------------------------------- reduced
    def reduced(self, q: ArrayLike, dq: ArrayLike) -> Reduced:
        """Reduced dynamics (9)-(13) at (q, dq), computed from M, B, G, F (no closed forms)."""
        q = self._check_q(q)
        dq = _as_vector("dq", dq, 5)
        M = self.mass_matrix(q)
        b, G, F = self.terms(q, dq)
        K = M[:3, 3:] / np.diag(M)[3:]  # Mau Muu^-1 (Muu is diagonal)
        Meq = M[:3, :3] - K @ M[3:, :3]
        Ba = b[:3]
        Beq = -K * b[3:]
        Geq = G[:3] - K @ G[3:]
        Feq = F[:3] - K @ F[3:]
        L_nom = Ba * dq[:3] + Beq @ dq[3:] + Geq + Feq
        return Reduced(Meq, Ba.copy(), Beq, Geq, Feq, self.input_map(q), L_nom)

    def holding_inputs(self, x: ArrayLike) -> np.ndarray:
        """Inputs Ua (3,) = [Mh, Fl, Fe] that hold the actuated coordinates at rest at ``x``.

        From the reduced dynamics (9): with qdot = 0 the actuated accelerations vanish when
        ``Jua Ua = Geq + Feq`` (no wind). At the initial state of Section 4.1 with the 'initial'
        spring references the unactuated coordinates are at rest too, and
        ``Ua0 = [294.3 N m, 220735.52 N, 8093.25 N]`` (printed luff map; 36153.8 N for Fl with
        the geometric map). Where the unactuated coordinates are not at rest (e.g. the 'nominal'
        spring references, whose rope starts stretched by -0.1955 m) no holding input exists;
        the inputs returned then zero the actuated accelerations at t = 0 only, and s, theta
        still accelerate (docs/model.md#item-4). Only the positions ``x[:5]`` are used.
        """
        x = self.check_x(x)
        red = self.reduced(x[:5], np.zeros(5))
        return red.L_nom / red.Jua

    def weq(self, q: ArrayLike, wind: ArrayLike) -> np.ndarray:
        """Weq (3,) = Jwa Wa - Mau Muu^-1 Jwu Wu, eq. (14), for the wind ``[wB, wC, wp]`` [N]."""
        q = self._check_q(q)
        M = self.mass_matrix(q)
        W = self.wind_force(q, wind)
        K = M[:3, 3:] / np.diag(M)[3:]
        return W[:3] - K @ W[3:]

    # ----------------------------------------------------------------- energy
    def positions(self, q: ArrayLike) -> dict[str, np.ndarray]:
        """Points (2,) of the crane in the boom plane, pivot at the origin (docs/model.md, 2)."""
        from telecrane.crane.kinematics import points

        return points(self.params, self._check_q(q))

    def energy(self, x: ArrayLike) -> float:
        """Total energy [J]: kinetic + gravity + rope (T0 xi + kp xi^2/2) + cylinder springs.

        Gravity is measured from the boom pivot's height. Conserved when bp = bl = be = 0,
        u = 0, no wind and b2 corrected (the b2 and b5 Coriolis parts are not damping).
        """
        x = self.check_x(x)
        q, dq = x[:5], x[5:]
        p, r = self.params, self.references
        assert r is not None
        kinetic = 0.5 * dq @ self.mass_matrix(q) @ dq
        _, psi, qq, s, th = q
        L = 0.5 * (p.lt + p.lb) + qq
        Lt = 0.5 * p.lb + qq
        y_payload = L * math.sin(psi) - p.k * math.cos(psi) - s * math.cos(th)
        gravity = p.g * ((0.5 * p.mb * p.lb + p.mt * Lt) * math.sin(psi) + p.mp * y_payload)
        xi = self.rope_stretch(q)
        rope = r.T0 * xi + 0.5 * p.kp * xi**2
        tele = 0.5 * p.ke * (r.les + qq - r.q0) ** 2
        luff = 0.5 * p.kl * (r.lls + self.cylinder_length(psi) - self.cylinder_length(r.psi0)) ** 2
        return float(kinetic + gravity + rope + tele + luff)

    # ----------------------------------------------------------------- control
    def linearize(
        self, x: ArrayLike, u: ArrayLike, eps: float = 1e-6
    ) -> tuple[np.ndarray, np.ndarray]:
        """Jacobians (A (10, 10), B (10, 3)) of :meth:`rhs` at (x, u) by central differences.

        Steps are ``eps * max(1, |x_i|)`` for states and ``eps * max(1, |u_j|)`` for inputs
        (truncation error O(eps^2), rounding O(1e-16/eps)).
        """
        x = self.check_x(x)
        u = _as_vector("u", u, 3)
        A = np.empty((10, 10))
        B = np.empty((10, 3))
        for i in range(10):
            h = eps * max(1.0, abs(x[i]))
            xp, xm = x.copy(), x.copy()
            xp[i] += h
            xm[i] -= h
            A[:, i] = (self.rhs(0.0, xp, u) - self.rhs(0.0, xm, u)) / (2 * h)
        for j in range(3):
            h = eps * max(1.0, abs(u[j]))
            up, um = u.copy(), u.copy()
            up[j] += h
            um[j] -= h
            B[:, j] = (self.rhs(0.0, x, up) - self.rhs(0.0, x, um)) / (2 * h)
        return A, B

    def to_nlsys(self, name: str = "crane", compiled: bool = True, **kwargs: Any) -> Any:
        """The plant as a ``control.NonlinearIOSystem`` (states x, inputs u, outputs x).

        ``compiled=True`` uses the Numba kernels (:meth:`rhs_compiled`), otherwise :meth:`rhs`.
        Extra keyword arguments go to ``control.nlsys``.

        At a trial state outside the model's domain (rope length ``s <= 0``, or a non-finite
        state or input) the dynamics return NaN instead of raising, so the integrator rejects
        the step that produced it and one bad trial does not lose the whole
        ``control.input_output_response`` (which, if the solver then gives up, keeps the
        partial result with ``ignore_errors=True``). :meth:`rhs` itself still raises.
        """
        control = _import_control()
        fn = self.rhs_compiled if compiled else self.rhs

        def dynamics(t: float, x: ArrayLike, u: ArrayLike, params: Any) -> np.ndarray:
            x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
            if x.shape == (10,) and not (np.all(np.isfinite(x)) and x[3] > 0.0):
                return np.full(10, np.nan)
            if u.shape == (3,) and not np.all(np.isfinite(u)):
                return np.full(10, np.nan)
            return fn(t, x, u)

        return control.nlsys(
            dynamics,
            None,
            inputs=list(INPUT_NAMES),
            states=list(STATE_NAMES),
            outputs=list(STATE_NAMES),
            name=name,
            **kwargs,
        )

    def to_statespace(self, x: ArrayLike, u: ArrayLike, eps: float = 1e-6) -> Any:
        """``control.StateSpace`` of the linearisation at (x, u) (outputs = all states)."""
        control = _import_control()
        A, B = self.linearize(x, u, eps)
        return control.ss(
            A, B, np.eye(10), np.zeros((10, 3)),
            inputs=list(INPUT_NAMES), states=list(STATE_NAMES), outputs=list(STATE_NAMES),
        )  # fmt: skip


_ZERO3 = np.zeros(3)


def _import_control() -> Any:
    try:
        import control
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "python-control is needed for this adapter; install it with "
            "`pip install 'telecrane[control]'` (or `pip install control`)."
        ) from exc
    return control
