"""Disturbances of Section 4.1 and 4.3: wind pulse (62), actuator faults (8), parameter uncertainty.

They are composable objects that the simulator applies; none is hard-coded into the equations of
:mod:`telecrane.crane`. Each has a NumPy method (the reference) and a packed float64 vector for
the compiled kernels :func:`wind_force_nb` and :func:`fault_force_nb`; an absent disturbance is
a packed vector too (``WindPulse.none()``, ``ActuatorFaults.none()``), so a compiled loop needs
no branch on None.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any, Literal

import numba
import numpy as np

from telecrane.crane.params import CraneParams
from telecrane.errors import ConfigError, ModelError
from telecrane.paper.setup import SECTION_4_2_FAULTS, SECTION_4_2_WIND, SECTION_4_3_CASES

__all__ = [
    "DISTURBANCES",
    "PAPER_UNCERTAINTY_CASES",
    "ActuatorFaults",
    "ParameterUncertainty",
    "WindPulse",
    "fault_force_nb",
    "wind_force_nb",
]


def _triple(cls: str, name: str, v: Any, *, positive: bool = False, nonneg: bool = False):
    try:
        t = tuple(float(x) for x in v)
    except TypeError as exc:
        raise ConfigError(f"{cls}.{name}: expected 3 numbers, got {v!r}.") from exc
    if len(t) != 3 or not all(math.isfinite(x) for x in t):
        raise ConfigError(f"{cls}.{name}: expected 3 finite numbers, got {v!r}.")
    if positive and not all(x > 0 for x in t):
        raise ConfigError(f"{cls}.{name}: expected 3 values > 0, got {t}.")
    if nonneg and not all(x >= 0 for x in t):
        raise ConfigError(f"{cls}.{name}: expected 3 values >= 0, got {t}.")
    return t


# --------------------------------------------------------------------------- wind


#: The disturbance presets of the paper's Section 4 (``paper_scenario(disturbance=...)``, scenario
#: files' ``[preset]``, sweeps, tuning, the Gymnasium env): no disturbance, the wind pulse (62)
#: alone, or the wind pulse and the actuator faults (8).
DISTURBANCES: tuple[str, ...] = ("none", "wind", "wind+faults")


@dataclass(frozen=True)
class WindPulse:
    """Wind loads (62) ``w_i = A_i k_i c_i n_i chi_i qw`` as a rectangular pulse in time.

    ``[wB, wC, wp] = [w1, w2, w3]`` act on the base section, the top section and the payload
    (docs/model.md#item-24) while ``t_on <= t < t_off``, and are zero otherwise. Table 1 values give
    ``[312.075, 99.0, 4.921875] N``. The generalised forces follow the model's ``wind_map``.
    """

    qw: float = SECTION_4_2_WIND["qw"]
    """q_w: wind intensity (dynamic pressure) [N/m^2]."""
    A: tuple[float, float, float] = SECTION_4_2_WIND["A"]
    """A_i: areas of wind resistance (base, top, payload) [m^2]."""
    k: tuple[float, float, float] = SECTION_4_2_WIND["k"]
    """k_i: height coefficients of the wind pressure [-]."""
    c: tuple[float, float, float] = SECTION_4_2_WIND["c"]
    """c_i: aerodynamic coefficients [-]."""
    n: tuple[float, float, float] = SECTION_4_2_WIND["n"]
    """n_i: overload coefficients [-]."""
    chi: tuple[float, float, float] = SECTION_4_2_WIND["chi"]
    """chi_i: structural tightness coefficients [-]."""
    t_on: float = SECTION_4_2_WIND["t_on"]
    """start of the pulse [s] (inclusive)."""
    t_off: float = SECTION_4_2_WIND["t_off"]
    """end of the pulse [s] (exclusive)."""
    scale: float = 1.0
    """multiplier of all three forces [-] (0 switches the wind off; negative reverses it)."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        for name in ("A", "k", "c", "n", "chi"):
            object.__setattr__(self, name, _triple(cls, name, getattr(self, name), nonneg=True))
        for name in ("qw", "t_on", "t_off", "scale"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or math.isnan(v):
                raise ConfigError(f"{cls}.{name}: expected a real number, got {v!r}.")
        if not self.qw >= 0.0 or math.isinf(self.qw):
            raise ConfigError(f"{cls}.qw: expected a finite intensity >= 0 N/m^2, got {self.qw}.")
        for name in ("t_on", "t_off", "scale"):
            if math.isinf(getattr(self, name)):
                raise ConfigError(
                    f"{cls}.{name}: expected a finite number, got {getattr(self, name)}; give a "
                    "window in seconds (a run ends at t_end anyway) and a finite scale."
                )
        with np.errstate(over="ignore"):
            finite = bool(np.all(np.isfinite(self.amplitudes)))
        if not finite:
            raise ConfigError(
                f"{cls}: the forces scale * qw * A * k * c * n * chi overflow to "
                "inf N; expected finite forces, reduce qw, A or scale."
            )
        if not self.t_off >= self.t_on:
            raise ConfigError(
                f"{cls}: expected t_on <= t_off, got t_on={self.t_on}, t_off={self.t_off}; "
                "give the window as [t_on, t_off) in seconds."
            )

    @classmethod
    def none(cls) -> WindPulse:
        """No wind (zero forces at all times)."""
        return cls(scale=0.0)

    @property
    def amplitudes(self) -> np.ndarray:
        """[wB, wC, wp] (3,) [N] while the pulse is on (eq. 62)."""
        return (
            self.scale
            * self.qw
            * np.array(
                [self.A[i] * self.k[i] * self.c[i] * self.n[i] * self.chi[i] for i in range(3)]
            )
        )

    def forces(self, t: float) -> np.ndarray:
        """[wB, wC, wp] (3,) [N] at time t [s]: the amplitudes on [t_on, t_off), else 0."""
        if self.t_on <= t < self.t_off:
            return self.amplitudes
        return np.zeros(3)

    @property
    def packed(self) -> np.ndarray:
        """[wB, wC, wp, t_on, t_off] (5,) float64 for :func:`wind_force_nb`."""
        return np.concatenate([self.amplitudes, [self.t_on, self.t_off]])


@numba.njit(cache=True)
def wind_force_nb(pw, t, out):
    """out (3,) = [wB, wC, wp] at time t from ``WindPulse.packed``; zero outside [t_on, t_off)."""
    on = pw[3] <= t < pw[4]
    for i in range(3):
        out[i] = pw[i] if on else 0.0


# --------------------------------------------------------------------------- faults

_F_DELTA, _F_RATE, _F_TON, _F_TOFF = 0, 3, 6, 9
_F_LOSS, _F_MODE, _F_LUFFGEO, _F_N, _F_D, _F_BETA0 = 12, 13, 14, 15, 16, 17
_F_PHI1, _F_PHI3 = 18, 21
_F_SIZE = 24


@dataclass(frozen=True)
class ActuatorFaults:
    """Actuator faults (8): an additive generalised force ``Delta_i beta_i(t) Phi_i`` on qa.

    ``beta_i(t) = 1 - exp(-a_i (t - t_on_i))`` on ``t_on_i <= t <= t_off_i``, zero outside.
    Fault functions (Table 1, docs/model.md#item-10, docs/model.md#item-11)::

        Phi1 = c11 sin(phi) s + c12 cos(phidot) s + c13 cos(phidot) sdot     t >= 30 s
        Phi2 = -luff_loss * Fl                                               25 <= t <= 30 s
        Phi3 = c31 cos(q) s + c32 sin(qdot) s + c33 cos(qdot) sdot           t >= 32 s

    ``luff_fault_mode='literal'`` (default, docs/model.md#item-8) adds Delta2 beta2 Phi2 to Q2 as
    printed (a change of Fl of order 1e-5). ``'efficiency80'`` reads Phi2 as the luffing cylinder
    losing ``luff_loss`` (80 %) of its force: Fl -> (1 - luff_loss beta2) Fl, i.e. the additive
    force is ``-luff_loss beta2 Fl Jua2(psi)`` (Delta2 unused); ``luff_input`` must then match
    the model's option (use :meth:`for_model`).
    """

    delta: tuple[float, float, float] = SECTION_4_2_FAULTS["delta"]
    """Delta = diag(Delta1, Delta2, Delta3): fault gains [-] (Table 1)."""
    rate: tuple[float, float, float] = (1.0, 1.0, 1.0)
    """a_i: onset rates of beta_i [1/s] (not given in the paper; docs/model.md#item-9)."""
    t_on: tuple[float, float, float] = SECTION_4_2_FAULTS["t_on"]
    """onset times t_f of the three faults [s]."""
    t_off: tuple[float, float, float] = SECTION_4_2_FAULTS["t_off"]
    """end times of the three faults [s] (inclusive; inf = never ends)."""
    luff_loss: float = 0.8
    """the 0.8 of Phi2 = -0.8 Fl: fraction of the luffing force lost [-]."""
    luff_fault_mode: Literal["literal", "efficiency80"] = "literal"
    """reading of the luffing fault (docs/model.md#item-8)."""
    luff_input: Literal["printed", "geometric"] = "printed"
    """luffing input map used by 'efficiency80' (must equal ModelOptions.luff_input)."""
    phi1_coef: tuple[float, float, float] = (45.0, 15.0, 20.0)
    """(c11, c12, c13) of Phi1 [N m / m, N m / m, N m s / m]."""
    phi3_coef: tuple[float, float, float] = (50.0, 30.0, 15.0)
    """(c31, c32, c33) of Phi3 [N/m, N/m, N s/m]."""
    cylinder: tuple[float, float, float] = field(default=(9.0, 5.5, math.radians(40.0)))
    """(n [m], d [m], gamma - lam [rad]) of the luffing cylinder, for the geometric map."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        object.__setattr__(self, "delta", _triple(cls, "delta", self.delta))
        object.__setattr__(self, "rate", _triple(cls, "rate", self.rate, positive=True))
        for name in ("phi1_coef", "phi3_coef"):
            object.__setattr__(self, name, _triple(cls, name, getattr(self, name)))
        object.__setattr__(self, "cylinder", _triple(cls, "cylinder", self.cylinder))
        for name in ("t_on", "t_off"):
            try:
                t = tuple(float(x) for x in getattr(self, name))
            except TypeError as exc:
                raise ConfigError(f"{cls}.{name}: expected 3 times [s].") from exc
            if len(t) != 3 or any(math.isnan(x) for x in t):
                raise ConfigError(f"{cls}.{name}: expected 3 times [s], got {t}.")
            object.__setattr__(self, name, t)
        for i in range(3):
            if not math.isfinite(self.t_on[i]) or not self.t_off[i] >= self.t_on[i]:
                raise ConfigError(
                    f"{cls}: fault {i + 1}: expected finite t_on <= t_off, got "
                    f"t_on={self.t_on[i]}, t_off={self.t_off[i]}."
                )
        if not (math.isfinite(self.luff_loss) and 0.0 <= self.luff_loss <= 1.0):
            raise ConfigError(f"{cls}.luff_loss: expected a fraction in [0, 1], got "
                              f"{self.luff_loss!r}.")  # fmt: skip
        if self.luff_fault_mode not in ("literal", "efficiency80"):
            raise ConfigError(
                f"{cls}.luff_fault_mode: expected 'literal' or 'efficiency80', got "
                f"{self.luff_fault_mode!r}."
            )
        if self.luff_input not in ("printed", "geometric"):
            raise ConfigError(
                f"{cls}.luff_input: expected 'printed' or 'geometric', got {self.luff_input!r}."
            )

    @classmethod
    def none(cls) -> ActuatorFaults:
        """No faults (zero force at all times)."""
        return cls(delta=(0.0, 0.0, 0.0), luff_loss=0.0)

    def for_model(self, model: Any) -> ActuatorFaults:
        """A copy whose luffing map and cylinder geometry match ``model`` (a CraneModel)."""
        p = model.params
        return replace(
            self,
            luff_input=model.options.luff_input,
            cylinder=(p.n, p.d, p.gamma - p.lam),
        )

    def beta(self, t: float) -> np.ndarray:
        """beta_i(t) (3,) of eq. (8): 0 outside the windows, 1 - exp(-a_i (t - t_on_i)) inside."""
        out = np.zeros(3)
        for i in range(3):
            if self.t_on[i] <= t <= self.t_off[i]:
                out[i] = 1.0 - math.exp(-self.rate[i] * (t - self.t_on[i]))
        return out

    def force(self, t: float, q: Any, dq: Any, u: Any) -> np.ndarray:
        """Additive generalised force (3,) on (phi, psi, q) at time t [N m, N m, N]."""
        q = np.asarray(q, dtype=float)
        dq = np.asarray(dq, dtype=float)
        u = np.asarray(u, dtype=float)
        if q.shape != (5,) or dq.shape != (5,) or u.shape != (3,):
            raise ModelError(
                f"ActuatorFaults.force: expected q (5,), dq (5,), u (3,), got "
                f"{q.shape}, {dq.shape}, {u.shape}."
            )
        b = self.beta(t)
        s, ds = q[3], dq[3]
        c1, c3 = self.phi1_coef, self.phi3_coef
        Phi1 = (
            c1[0] * math.sin(q[0]) * s + c1[1] * math.cos(dq[0]) * s + c1[2] * math.cos(dq[0]) * ds
        )
        Phi3 = (
            c3[0] * math.cos(q[2]) * s + c3[1] * math.sin(dq[2]) * s + c3[2] * math.cos(dq[2]) * ds
        )
        if self.luff_fault_mode == "efficiency80":
            if self.luff_input == "geometric":
                n, d, b0 = self.cylinder
                beta_l = b0 + q[1]
                arm = (
                    n
                    * d
                    * math.sin(beta_l)
                    / math.sqrt(n * n + d * d - 2 * n * d * math.cos(beta_l))
                )
            else:
                arm = math.cos(q[1])
            f2 = -self.luff_loss * b[1] * u[1] * arm
        else:
            f2 = self.delta[1] * b[1] * (-self.luff_loss * u[1])
        return np.array([self.delta[0] * b[0] * Phi1, f2, self.delta[2] * b[2] * Phi3])

    @property
    def packed(self) -> np.ndarray:
        """Packed float64 vector (24,) for :func:`fault_force_nb`."""
        v = np.zeros(_F_SIZE)
        v[_F_DELTA : _F_DELTA + 3] = self.delta
        v[_F_RATE : _F_RATE + 3] = self.rate
        v[_F_TON : _F_TON + 3] = self.t_on
        v[_F_TOFF : _F_TOFF + 3] = self.t_off
        v[_F_LOSS] = self.luff_loss
        v[_F_MODE] = 1.0 if self.luff_fault_mode == "efficiency80" else 0.0
        v[_F_LUFFGEO] = 1.0 if self.luff_input == "geometric" else 0.0
        v[_F_N], v[_F_D], v[_F_BETA0] = self.cylinder
        v[_F_PHI1 : _F_PHI1 + 3] = self.phi1_coef
        v[_F_PHI3 : _F_PHI3 + 3] = self.phi3_coef
        return v


@numba.njit(cache=True)
def fault_force_nb(pf, t, q, dq, u, out):
    """out (3,): the additive generalised fault force on (phi, psi, q); see ActuatorFaults."""
    b1 = 0.0
    b2 = 0.0
    b3 = 0.0
    if pf[_F_TON] <= t <= pf[_F_TOFF]:
        b1 = 1.0 - math.exp(-pf[_F_RATE] * (t - pf[_F_TON]))
    if pf[_F_TON + 1] <= t <= pf[_F_TOFF + 1]:
        b2 = 1.0 - math.exp(-pf[_F_RATE + 1] * (t - pf[_F_TON + 1]))
    if pf[_F_TON + 2] <= t <= pf[_F_TOFF + 2]:
        b3 = 1.0 - math.exp(-pf[_F_RATE + 2] * (t - pf[_F_TON + 2]))
    s = q[3]
    ds = dq[3]
    Phi1 = (
        pf[_F_PHI1] * math.sin(q[0]) * s
        + pf[_F_PHI1 + 1] * math.cos(dq[0]) * s
        + pf[_F_PHI1 + 2] * math.cos(dq[0]) * ds
    )
    Phi3 = (
        pf[_F_PHI3] * math.cos(q[2]) * s
        + pf[_F_PHI3 + 1] * math.sin(dq[2]) * s
        + pf[_F_PHI3 + 2] * math.cos(dq[2]) * ds
    )
    if pf[_F_MODE] != 0.0:
        if pf[_F_LUFFGEO] != 0.0:
            n = pf[_F_N]
            d = pf[_F_D]
            bl = pf[_F_BETA0] + q[1]
            arm = n * d * math.sin(bl) / math.sqrt(n * n + d * d - 2.0 * n * d * math.cos(bl))
        else:
            arm = math.cos(q[1])
        out[1] = -pf[_F_LOSS] * b2 * u[1] * arm
    else:
        out[1] = pf[_F_DELTA + 1] * b2 * (-pf[_F_LOSS] * u[1])
    out[0] = pf[_F_DELTA] * b1 * Phi1
    out[2] = pf[_F_DELTA + 2] * b3 * Phi3


# --------------------------------------------------------------------------- uncertainty

_UNCERTAIN_FIELDS = tuple(
    f.name for f in fields(CraneParams) if f.name not in ("phi0", "psi0", "q0", "s0")
)


@dataclass(frozen=True)
class ParameterUncertainty:
    """Relative parameter changes, e.g. ``{"mp": +1.0, "bp": -0.2}`` (Section 4.3).

    ``apply(params)`` returns ``replace(params, name=value * (1 + change))`` for every entry;
    the result is validated by CraneParams (a change of -1 or less on a mass is an error).
    """

    changes: Mapping[str, float] = field(default_factory=dict)
    """relative change per CraneParams field name [-] (+1.0 = +100 %)."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        if not isinstance(self.changes, Mapping):
            raise ConfigError(f"{cls}.changes: expected a mapping name -> relative change.")
        clean = {}
        for name, v in self.changes.items():
            if name not in _UNCERTAIN_FIELDS:
                raise ConfigError(
                    f"{cls}: unknown parameter {name!r}; valid names: "
                    f"{', '.join(_UNCERTAIN_FIELDS)}."
                )
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise ConfigError(f"{cls}: change of {name!r} must be a finite number, got {v!r}.")
            clean[name] = float(v)
        object.__setattr__(self, "changes", dict(clean))

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.changes.items())))

    def apply(self, params: CraneParams) -> CraneParams:
        """The perturbed parameters (validated)."""
        new = {n: getattr(params, n) * (1.0 + c) for n, c in self.changes.items()}
        try:
            return replace(params, **new)
        except ConfigError as exc:
            raise ConfigError(
                f"ParameterUncertainty({self.changes}) gives invalid parameters: {exc}"
            ) from exc


PAPER_UNCERTAINTY_CASES = tuple(
    ParameterUncertainty(dict(case)) for case in SECTION_4_3_CASES.values()
)
"""The two variation cases of Section 4.3: mp = [100, -50] %, bp = [-20, 20] %,
bl = [10, -20] %, be = [-10, 5] % (first and second entries of each range)."""
