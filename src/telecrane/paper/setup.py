"""The set-up of the paper's Section 4, transcribed as data: Table 1, Table 2, Sections 4.1-4.3.

Tuan & Duong, "Neural fractional-order control of telescopic truck cranes", Applied
Mathematical Modelling 108 (2022) 807-824. This module is the one place these printed facts are
written; the dataclasses that use them take their defaults from here
(:class:`telecrane.crane.CraneParams` from :data:`TABLE1`, the controllers' configurations from
:data:`TABLE2`, :class:`telecrane.disturbances.WindPulse` and
:class:`~telecrane.disturbances.ActuatorFaults` from :data:`SECTION_4_2_WIND` and
:data:`SECTION_4_2_FAULTS`, the target of :mod:`telecrane.crane` from :data:`SECTION_4_1_TARGET`,
the uncertainty cases from :data:`SECTION_4_3_CASES`). The printed *results* (Tables 3-4) are in
:mod:`telecrane.paper.published`.

Everything here is plain data (floats, tuples, dicts) and imports nothing of telecrane, so every
layer may read it. Units are SI, angles in radians; where the paper prints degrees the radian
value is computed from the printed degrees (``math.radians``). The readings of ambiguous entries
are those of ``docs/model.md`` (its items are cited as ``docs/model.md#item-N``).
"""

from __future__ import annotations

import math
from types import MappingProxyType

__all__ = [
    "SECTION_4_1_INITIAL",
    "SECTION_4_1_TARGET",
    "SECTION_4_2_FAULTS",
    "SECTION_4_2_WIND",
    "SECTION_4_3_CASES",
    "SIMULATION",
    "TABLE1",
    "TABLE2",
]

#: Table 1: physical data of the Liebherr LTF 1060 [SI units, angles in rad]. ``r`` and ``m``
#: appear in no equation; ``h0`` only in the drawing. Field meanings and units: the docstrings of
#: :class:`telecrane.crane.CraneParams`.
TABLE1: MappingProxyType[str, float] = MappingProxyType(
    {
        "mp": 300.0,  # payload mass [kg]
        "lt": 7.0,  # top (telescopic) section length [m]
        "lb": 11.0,  # base section length [m]
        "mt": 1200.0,  # top section mass [kg]
        "mb": 2200.0,  # base section mass [kg]
        "Jt": 13800.0,  # top section inertia [kg m^2]
        "Jb": 24000.0,  # base section inertia [kg m^2]
        "kp": 28000.0,  # rope stiffness [N/m]
        "bp": 120.0,  # rope damping [N s/m]
        "kl": 240000.0,  # luffing cylinder stiffness [N/m]
        "bl": 450.0,  # luffing cylinder damping [N s/m]
        "ke": 27000.0,  # telescopic cylinder stiffness [N/m]
        "be": 180.0,  # telescopic cylinder damping [N s/m]
        "Rh": 0.4,  # drum radius [m]
        "Jh": 17090.0,  # drum inertia [kg m^2]
        "a": 4.0,  # rope falls [-]
        "d": 5.5,  # KA [m]
        "n": 9.0,  # IA [m]
        "k": 0.3,  # KM [m]
        "gamma": math.radians(45.0),  # angle HAK, printed 45 deg [rad]
        "lam": math.radians(5.0),  # angle IAB, printed 5 deg [rad]
        "eta": 0.97,  # pulley efficiency [-]
        "g": 9.81,  # gravity [m/s^2]
        "h0": 3.0,  # pivot height AO [m]
        "r": 5.4,  # JA [m]
        "m": 0.3,  # ML [m]
    }
)

#: Section 4.1: the nominal configuration the crane starts from (before the static
#: deformations of eqs. (63)-(64)): drum angle phi0 [rad], luff psi0 [rad], extension q0 [m],
#: rope length s0 [m].
SECTION_4_1_INITIAL: MappingProxyType[str, float] = MappingProxyType(
    {"phi0": 0.0, "psi0": math.pi / 6.0, "q0": 1.0, "s0": 5.0}
)

#: Section 4.1: the target (psi_d [rad], q_d [m], s_d [m]); theta_d = 0 and phi_d follows from
#: the rope's rest stretch (docs/model.md#item-5).
SECTION_4_1_TARGET: tuple[float, float, float] = (math.pi / 3.0, 1.5, 3.0)

#: Section 4: the simulated horizon [s] and the controller period [s] of the sampled-data loop.
SIMULATION: MappingProxyType[str, float] = MappingProxyType({"t_end": 45.0, "Ts": 1e-3})

#: Table 2: the controllers' gains. ``nfoc`` holds the fractional law (25), (43) and its RBF
#: network (46)-(48) (the FOC oracle shares lam, rho, eta); ``smc`` the extended sliding-mode
#: controller (60)-(61); ``pid`` the PID (59). Matrices are tuples of rows; rho and Ki are 3x2
#: (docs/model.md#item-15).
TABLE2: MappingProxyType[str, MappingProxyType[str, tuple]] = MappingProxyType(
    {
        "nfoc": MappingProxyType(
            {
                "lam": (0.9, 0.35, 0.6),
                "rho": ((1.0, 0.0), (0.0, 1.1), (0.0, 0.0)),
                "eta": (12e-3, 15e-3, 14e-3),
                "beta": (2.2, 2.9, 3.1, 2.4, 3.05),
                "centres": (-0.4, -0.2, 0.0, 0.4, 0.25),
                "widths": (0.15, 0.2, 0.2, 0.15, 0.15),
            }
        ),
        "smc": MappingProxyType(
            {
                "lam": (0.8, 0.4, 0.5),
                "rho": ((1.1, 0.0), (0.0, 0.9), (0.3, 0.0)),
                "K": (250.0, 210.0, 220.0),
            }
        ),
        "pid": MappingProxyType(
            {
                "Kp": (1.2, 1.4, 1.7),
                "Kd": (1.9, 1.3, 1.6),
                "Ki": ((0.8, 0.0), (0.0, 0.9), (0.0, 0.0)),
            }
        ),
    }
)

#: Section 4.2, eq. (62): the wind pulse on the top section (qw [N], A, k, c, n, chi per
#: coordinate, on from t_on to t_off [s]).
SECTION_4_2_WIND: MappingProxyType[str, float | tuple[float, float, float]] = MappingProxyType(
    {
        "qw": 250.0,
        "A": (4.5, 2.5, 0.25),
        "k": (0.4, 0.3, 0.25),
        "c": (0.73, 0.6, 0.3),
        "n": (1.0, 1.1, 1.05),
        "chi": (0.95, 0.8, 1.0),
        "t_on": 20.0,
        "t_off": 25.0,
    }
)

#: Section 4.2, eq. (8): the actuator faults (gains Delta, onsets and ends [s] per input
#: Mh, Fl, Fe; readings docs/model.md#item-8 and docs/model.md#item-11).
SECTION_4_2_FAULTS: MappingProxyType[str, tuple[float, float, float]] = MappingProxyType(
    {
        "delta": (1.5e-5, 1.2e-5, 1.4e-5),
        "t_on": (30.0, 25.0, 32.0),
        "t_off": (math.inf, 30.0, math.inf),
    }
)

#: Section 4.3: the two variation cases of the true plant, relative changes
#: (mp = [100, -50] %, bp = [-20, 20] %, bl = [10, -20] %, be = [-10, 5] %).
SECTION_4_3_CASES: MappingProxyType[str, MappingProxyType[str, float]] = MappingProxyType(
    {
        "case1": MappingProxyType({"mp": 1.0, "bp": -0.2, "bl": 0.1, "be": -0.1}),
        "case2": MappingProxyType({"mp": -0.5, "bp": 0.2, "bl": -0.2, "be": 0.05}),
    }
)
