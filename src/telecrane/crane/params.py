"""Parameters and model readings of the telescopic boom crane (Table 1 of Tuan & Duong 2022).

`CraneParams` holds the physical data of the Liebherr LTF 1060 (Table 1) and the nominal
configuration of Section 4.1; `ModelOptions` holds the switchable *readings* of the paper
(docs/model.md#item-1 to #item-4 and #item-24); `SpringReferences` holds the rest positions of
the rope and the two cylinder springs (the paper's phi0, psi0, q0, s0, lls, les and the rope
pre-tension T0)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields
from typing import Literal, NamedTuple

from telecrane.errors import ConfigError
from telecrane.paper.setup import SECTION_4_1_INITIAL, TABLE1

__all__ = [
    "CraneParams",
    "ModelOptions",
    "SpringReferences",
    "cylinder_arm",
    "cylinder_length",
]


def _check(cls: str, name: str, value: float, ok: bool, constraint: str) -> None:
    if not ok:
        raise ConfigError(
            f"{cls}.{name}: expected {constraint}, got {value!r}; "
            f"give {name} as {constraint}, in the SI unit of the field's docstring."
        )


@dataclass(frozen=True)
class CraneParams:
    """Physical parameters of the crane (Table 1, Liebherr LTF 1060), SI units, angles in rad.

    Every field is validated in ``__post_init__``: masses, inertias, lengths and stiffnesses
    must be positive and finite, damping coefficients non-negative (zero switches a damper off,
    as the energy test does), angles within the stated ranges. Variants are made with
    :func:`dataclasses.replace` (validated again).
    """

    mp: float = TABLE1["mp"]
    """m_p: payload mass [kg]."""
    lt: float = TABLE1["lt"]
    """l_t: length of the top (telescopic) boom section [m]."""
    lb: float = TABLE1["lb"]
    """l_b: length of the base boom section [m]."""
    mt: float = TABLE1["mt"]
    """m_t: mass of the top boom section [kg]."""
    mb: float = TABLE1["mb"]
    """m_b: mass of the base boom section [kg]."""
    Jt: float = TABLE1["Jt"]
    """J_t: moment of inertia of the top section about its own centre [kg m^2]."""
    Jb: float = TABLE1["Jb"]
    """J_b: moment of inertia of the base section about its own centre [kg m^2]."""
    kp: float = TABLE1["kp"]
    """k_p: stiffness of the load-carrying rope [N/m]."""
    bp: float = TABLE1["bp"]
    """b_p: viscous damping of the load-carrying rope [N s/m]."""
    kl: float = TABLE1["kl"]
    """k_l: stiffness of the luffing cylinder [N/m]."""
    bl: float = TABLE1["bl"]
    """b_l: viscous damping of the luffing cylinder [N s/m]."""
    ke: float = TABLE1["ke"]
    """k_e: stiffness of the telescopic cylinder [N/m]."""
    be: float = TABLE1["be"]
    """b_e: viscous damping of the telescopic cylinder [N s/m]."""
    Rh: float = TABLE1["Rh"]
    """R_h: radius of the hoisting drum [m]."""
    Jh: float = TABLE1["Jh"]
    """J_h: moment of inertia of the hoisting drum [kg m^2]."""
    a: float = TABLE1["a"]
    """a: number of rope falls (reeving ratio of the hook block) [-]."""
    d: float = TABLE1["d"]
    """d = KA: distance from the boom pivot A to the cylinder's boom joint K [m]."""
    n: float = TABLE1["n"]
    """n = IA: distance from the boom pivot A to the cylinder's base joint I [m]."""
    k: float = TABLE1["k"]
    """k = KM: offset of the rope point M below the boom axis at the tip [m]."""
    gamma: float = TABLE1["gamma"]
    """gamma = angle HAK of the luffing-cylinder geometry [rad] (Table 1: 45 deg)."""
    lam: float = TABLE1["lam"]
    """lambda = angle IAB of the luffing-cylinder geometry [rad] (Table 1: 5 deg)."""
    eta: float = TABLE1["eta"]
    """eta: pulley efficiency [-], used only in the static extension q_bar of eq. (64)."""
    g: float = TABLE1["g"]
    """g: gravitational acceleration [m/s^2]."""
    h0: float = TABLE1["h0"]
    """h0 = AO: height of the boom pivot above the ground [m] (only in the drawing)."""
    r: float = TABLE1["r"]
    """r = JA [m]: Table 1 lists it; it appears in no equation (kept for completeness)."""
    m: float = TABLE1["m"]
    """m = ML [m]: Table 1 lists it; it appears in no equation (kept for completeness)."""
    phi0: float = SECTION_4_1_INITIAL["phi0"]
    """phi_0: nominal drum angle of Section 4.1 [rad]."""
    psi0: float = SECTION_4_1_INITIAL["psi0"]
    """psi_0: nominal (initial) boom luff angle of Section 4.1 [rad]."""
    q0: float = SECTION_4_1_INITIAL["q0"]
    """q_0: nominal boom extension of Section 4.1, before the static deformation q_bar [m]."""
    s0: float = SECTION_4_1_INITIAL["s0"]
    """s_0: nominal rope length of Section 4.1, before the static deformation s_bar [m]."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise ConfigError(
                    f"{cls}.{f.name}: expected a real number, got {v!r} "
                    f"({type(v).__name__}); pass a float in SI units."
                )
            _check(cls, f.name, v, math.isfinite(v), "a finite number")
            object.__setattr__(self, f.name, float(v))
        positive = (
            "mp lt lb mt mb Jt Jb kp kl ke Rh Jh a d n k g h0 r m s0".split()
        )  # fmt: skip
        for name in positive:
            v = getattr(self, name)
            _check(cls, name, v, v > 0.0, "a value > 0")
        for name in ("bp", "bl", "be"):
            v = getattr(self, name)
            _check(cls, name, v, v >= 0.0, "a damping coefficient >= 0")
        _check(cls, "eta", self.eta, 0.0 < self.eta <= 1.0, "an efficiency in (0, 1]")
        _check(cls, "gamma", self.gamma, 0.0 < self.gamma < math.pi, "0 < gamma < pi [rad]")
        _check(cls, "lam", self.lam, 0.0 <= self.lam < self.gamma, "0 <= lam < gamma [rad]")
        _check(
            cls,
            "psi0",
            self.psi0,
            -0.5 * math.pi < self.psi0 < 0.5 * math.pi,
            "-pi/2 < psi0 < pi/2 [rad] (radians, not degrees)",
        )
        _check(cls, "q0", self.q0, self.q0 > -0.5 * self.lb, "q0 > -lb/2 [m]")

    @property
    def T0(self) -> float:
        """Static rope pre-tension T0 = mp g / a [N] (gives g1, mp g/a in g3 and mp g in g4)."""
        return self.mp * self.g / self.a


class SpringReferences(NamedTuple):
    """Rest positions of the three springs and the rope pre-tension.

    The rope stretch is ``xi = Rh (phi - phi0) + a (s - s0) + (q - q0)`` with energy
    ``T0 xi + kp xi^2 / 2``; the cylinders store ``ke (les + q - q0)^2 / 2`` and
    ``kl (lls + ll(psi) - ll(psi0))^2 / 2`` (docs/model.md, section 2).
    """

    phi0: float
    """drum angle at which the rope is at its static stretch [rad]"""
    psi0: float
    """luff angle of the luffing cylinder's reference length ll(psi0) [rad]"""
    q0: float
    """extension reference of the rope and telescopic-cylinder springs [m]"""
    s0: float
    """rope-length reference of the rope spring [m]"""
    lls: float
    """static deformation of the luffing cylinder at the reference [m]"""
    les: float
    """static deformation of the telescopic cylinder at the reference [m]"""
    T0: float
    """rope pre-tension at xi = 0 [N] (mp g / a of the payload the references were set for)"""


SpringRef = Literal["initial", "nominal"]
MapChoice = Literal["printed", "geometric"]


@dataclass(frozen=True)
class ModelOptions:
    """The switchable readings of the paper (docs/model.md, section 5); the defaults are the
    resolutions listed there.

    Notes
    -----
    ``phi_d_mode`` is a property of the target (``crane.operating_point.target``) and
    ``luff_fault_mode`` one of the faults (``disturbances.ActuatorFaults``), so neither is here.
    """

    b2_corrected: bool = True
    """Item 1. True: b2 = [mp lt + (mp+mt) lb + 2 (mp+mt) q] qdot + ... (Lagrange, energy
    conserving). False: the printed (2 mt + mp) q, which leaks energy (see docs/model.md)."""
    spring_ref: SpringRef = "initial"
    """Items 3-4. 'initial': the springs rest at the initial state x(0) of Section 4.1
    (phi0, psi0, q0 - q_bar, s0 + s_bar), lls = les = 0, so the crane starts in static
    equilibrium. 'nominal': the printed phi0=0, psi0, q0=1, s0=5 with les = q_bar, lls = 0
    (the rope then starts stretched by a s_bar - q_bar = -0.1955 m)."""
    luff_input: MapChoice = "printed"
    """Input map of the luffing force. 'printed': Q2 = Fl cos(psi) (eq. 2, Jua = diag(1, cos psi,
    1)). 'geometric': Q2 = Fl dll/dpsi = Fl n d sin(gamma - lam + psi) / ll(psi), the virtual work
    of a force along the cylinder."""
    wind_map: MapChoice = "printed"
    """Item 24. 'printed': Q = [0, -wB sin psi, wC cos psi, 0, wp s cos theta] (eqs. 2-5, 14).
    'geometric': the virtual work of horizontal forces wB, wC, wp (pointing along +x, the
    horizontal direction of the boom) at the base-section centre, top-section centre and the
    payload: moment arms 0.5 lb, Lt and the payload position included."""

    def __post_init__(self) -> None:
        cls = type(self).__name__
        if not isinstance(self.b2_corrected, bool):
            raise ConfigError(
                f"{cls}.b2_corrected: expected True or False, got {self.b2_corrected!r}."
            )
        for name, allowed in (
            ("spring_ref", ("initial", "nominal")),
            ("luff_input", ("printed", "geometric")),
            ("wind_map", ("printed", "geometric")),
        ):
            v = getattr(self, name)
            if v not in allowed:
                raise ConfigError(
                    f"{cls}.{name}: expected one of {allowed}, got {v!r}; "
                    f"choose one of the documented readings."
                )


def cylinder_length(params: CraneParams, psi: float) -> float:
    """Luffing-cylinder length ll(psi) = sqrt(n^2 + d^2 - 2 n d cos(gamma - lam + psi)) [m].

    docs/model.md#item-2: the only sign that makes the kl term of eq. (2) a gradient; the cylinder
    extends as the boom rises (8.7972 m at 30 deg, 11.3332 m at 60 deg).
    """
    p = params
    beta = p.gamma - p.lam + psi
    return math.sqrt(p.n * p.n + p.d * p.d - 2.0 * p.n * p.d * math.cos(beta))


def cylinder_arm(params: CraneParams, psi: float) -> float:
    """Moment arm dll/dpsi = n d sin(gamma - lam + psi) / ll(psi) [m] (5.2875 m at 30 deg)."""
    p = params
    return p.n * p.d * math.sin(p.gamma - p.lam + psi) / cylinder_length(p, psi)
