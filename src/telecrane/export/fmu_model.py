"""The variables of the telecrane FMUs: one table per kind, with start values from a scenario.

One table per FMU kind (:func:`variables`) is the single source of the ``modelDescription.xml``
and of the C header ``tc_fmu_vars.h`` that the generic FMI wrappers ``csrc/fmi2_cs.c`` and
``csrc/fmi3_cs.c`` compile with (both written by :mod:`telecrane.export.fmu_xml`): value
references, causality, start values and the C names of the variable blocks the model code reads
(``TC_VR_CRANE``, ``TC_VR_X``, ...). Start values come from a :class:`telecrane.scenario.Scenario`;
the descriptions and units of the Table 1 values, the wind and the faults are read from the
field docstrings of :class:`~telecrane.crane.params.CraneParams`,
:class:`~telecrane.disturbances.WindPulse` and :class:`~telecrane.disturbances.ActuatorFaults`.

Kinds: ``"plant"`` (inputs Mh, Fl, Fe; outputs the ten states), ``"controller"`` (inputs the
ten states; outputs Mh, Fl, Fe) and ``"closed-loop"`` (no inputs; outputs states and forces).
"""

from __future__ import annotations

import ast
import functools
import inspect
import itertools
import re
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np

__all__ = ["KINDS", "FmuVariable", "variables"]

#: The FMU kinds of :func:`telecrane.export.fmu.build_fmu`.
KINDS = ("plant", "controller", "closed-loop")

Causality = Literal["parameter", "calculatedParameter", "input", "output", "local"]

# unit text of the field docstrings -> FMI unit (None: dimensionless)
_DOC_UNITS = {
    "kg": "kg",
    "m": "m",
    "kg m^2": "kg.m2",
    "N/m": "N/m",
    "N s/m": "N.s/m",
    "-": None,
    "rad": "rad",
    "m/s^2": "m/s2",
    "N/m^2": "N/m2",
    "m^2": "m2",
    "s": "s",
    "1/s": "1/s",
    "N m / m": "N",
    "N m s / m": "N.s",
    "N": "N",
}

_STATES = (
    ("phi", "rad", "hoisting-drum angle (> 0 winds the rope in)"),
    ("psi", "rad", "boom luff angle above the horizontal"),
    ("q", "m", "boom extension (top-section travel)"),
    ("s", "m", "rope length from the boom tip to the payload (> 0)"),
    ("theta", "rad", "payload swing from the vertical (> 0 outward)"),
)
_INPUTS = (
    ("Mh", "N.m", "hoisting-drum torque"),
    ("Fl", "N", "luffing-cylinder force"),
    ("Fe", "N", "telescopic-cylinder force"),
)
_OPTIONS = (
    (
        "b2_corrected",
        "b2_corrected",
        "b2 with the Lagrange coefficient 2 (mp + mt) q (docs/model.md#item-1; "
        "false: the printed 2 mt + mp)",
    ),
    (
        "spring_ref_nominal",
        "spring_ref",
        "spring references 'nominal' (printed phi0, psi0, q0, "
        "s0; false: 'initial', the springs rest at x(0))",
    ),
    (
        "luff_input_geometric",
        "luff_input",
        "luffing input map Fl dll/dpsi (false: the printed Fl cos psi)",
    ),
    (
        "wind_map_geometric",
        "wind_map",
        "geometric wind map (docs/model.md#item-24; false: the printed one of eqs. 2-5)",
    ),
)
_SECTIONS = ("base", "top", "payload")
_AXES = ("phi", "psi", "q")


@dataclass(frozen=True)
class FmuVariable:
    """One scalar variable of an FMU (``ScalarVariable`` of FMI 2.0)."""

    name: str
    """variable name (flat naming convention)"""
    type: Literal["Real", "Boolean"]
    """FMI base type"""
    causality: Causality
    """FMI causality"""
    variability: Literal["constant", "fixed", "continuous"]
    """FMI variability"""
    start: float | bool | None
    """start value (None: calculated by the FMU)"""
    unit: str | None
    """FMI unit name (a key of :data:`UNITS`) or None"""
    description: str
    """one line with the symbol, meaning and SI unit"""
    block: str | None = None
    """C macro naming the value reference of this variable, the first of a contiguous block"""

    @property
    def initial(self) -> str | None:
        """FMI ``initial`` attribute (None: not written, the default of the causality)."""
        if self.causality in ("parameter", "input"):
            return None
        if self.causality == "local":
            return "exact"
        return "calculated"


@functools.cache
def _field_docs(cls: type) -> dict[str, str]:
    """Field name -> docstring (whitespace collapsed) of a dataclass, from its source."""
    body = ast.parse(inspect.getsource(cls)).body[0].body  # type: ignore[attr-defined]
    out = {}
    for a, b in itertools.pairwise(body):
        if (
            isinstance(a, ast.AnnAssign)
            and isinstance(a.target, ast.Name)
            and isinstance(b, ast.Expr)
            and isinstance(b.value, ast.Constant)
            and isinstance(b.value.value, str)
        ):
            out[a.target.id] = " ".join(b.value.value.split())
    return out


def _doc_units(doc: str) -> list[str | None]:
    """FMI units of a field docstring's first ``[...]`` (one per comma-separated entry)."""
    m = re.search(r"\[([^\]]+)\]", doc)
    if m is None:
        return [None]
    return [_DOC_UNITS[u.strip()] for u in m.group(1).split(",")]


def _real(name, causality, start, unit, description, block=None, variability=None):
    var = variability or {"input": "continuous", "output": "continuous", "local": "constant"}.get(
        causality, "fixed"
    )
    s = None if start is None else float(start)
    return FmuVariable(name, "Real", causality, var, s, unit, description, block)


def _bool(name, start, description, block=None):
    return FmuVariable(name, "Boolean", "parameter", "fixed", bool(start), None, description, block)


def _state_vars(causality: Causality, start: np.ndarray | None, what: str) -> list[FmuVariable]:
    out = []
    for i, (name, unit, meaning) in enumerate(_STATES):
        v = None if start is None else start[i]
        out.append(
            _real(
                name,
                causality,
                v,
                unit,
                f"{meaning} [{unit}] ({what})",
                "TC_VR_X" if i == 0 else None,
            )
        )
    for i, (name, unit, _) in enumerate(_STATES):
        v = None if start is None else start[5 + i]
        out.append(
            _real(f"{name}_dot", causality, v, f"{unit}/s", f"d{name}/dt [{unit}/s] ({what})")
        )
    return out


def _input_vars(causality: Causality, start: np.ndarray | None, what: str) -> list[FmuVariable]:
    out = []
    for i, (name, unit, meaning) in enumerate(_INPUTS):
        v = None if start is None else start[i]
        out.append(
            _real(
                name,
                causality,
                v,
                unit,
                f"{meaning} [{unit.replace('.', ' ')}] ({what})",
                "TC_VR_U" if i == 0 else None,
            )
        )
    return out


def _crane_vars(scn: Any) -> list[FmuVariable]:
    from telecrane.crane.params import CraneParams

    docs = _field_docs(CraneParams)
    out = []
    for i, f in enumerate(fields(CraneParams)):
        doc = docs[f.name]
        out.append(
            _real(
                f.name,
                "parameter",
                getattr(scn.plant, f.name),
                _doc_units(doc)[0],
                f"Table 1: {doc}",
                "TC_VR_CRANE" if i == 0 else None,
            )
        )
    return out


def _wind_vars(wind: Any) -> list[FmuVariable]:
    from telecrane.disturbances import WindPulse

    docs = _field_docs(WindPulse)
    out = [_real("wind_qw", "parameter", wind.qw, "N/m2", f"eq. (62): {docs['qw']}", "TC_VR_WIND")]
    for name in ("A", "k", "c", "n", "chi"):
        unit = _doc_units(docs[name])[0]
        meaning = docs[name].split(":", 1)[1].split("(")[0].split("[")[0].strip()
        for i, sec in enumerate(_SECTIONS):
            out.append(
                _real(
                    f"wind_{name}_{sec}",
                    "parameter",
                    getattr(wind, name)[i],
                    unit,
                    f"eq. (62): {name}_{sec}, {meaning} of the {sec}",
                )
            )
    for name in ("t_on", "t_off", "scale"):
        unit = _doc_units(docs[name])[0]
        out.append(
            _real(
                f"wind_{name}", "parameter", getattr(wind, name), unit, f"wind pulse: {docs[name]}"
            )
        )
    return out


def _fault_vars(faults: Any) -> list[FmuVariable]:
    from telecrane.disturbances import ActuatorFaults

    docs = _field_docs(ActuatorFaults)
    out = []
    first = "TC_VR_FAULT"
    for name in ("delta", "rate", "t_on", "t_off"):
        unit = _doc_units(docs[name])[0]
        for i, ax in enumerate(_AXES):
            out.append(
                _real(
                    f"fault_{name}_{ax}",
                    "parameter",
                    getattr(faults, name)[i],
                    unit,
                    f"eq. (8), fault on {ax}: {docs[name]}",
                    first,
                )
            )
            first = None
    out.append(
        _real(
            "fault_luff_loss", "parameter", faults.luff_loss, None, f"eq. (8): {docs['luff_loss']}"
        )
    )
    for name in ("phi1_coef", "phi3_coef"):
        units = _doc_units(docs[name])
        for i in range(3):
            label = f"c{name[3]}{i + 1}"
            out.append(
                _real(
                    f"fault_{label}",
                    "parameter",
                    getattr(faults, name)[i],
                    units[i],
                    f"eq. (8): {label} of Phi{name[3]} ({docs[name]})",
                )
            )
    return out


def _plant_params(scn: Any) -> list[FmuVariable]:
    """Every parameter of the plant (shared by the plant and the closed-loop FMU)."""
    from telecrane.disturbances import ActuatorFaults, WindPulse

    o = scn.model_options
    flags = {
        "b2_corrected": o.b2_corrected,
        "spring_ref": o.spring_ref == "nominal",
        "luff_input": o.luff_input == "geometric",
        "wind_map": o.wind_map == "geometric",
    }
    x0 = scn.resolved_x0()
    wind = scn.wind if scn.wind is not None else WindPulse()
    faults = scn.faults if scn.faults is not None else ActuatorFaults()
    out = _crane_vars(scn)
    for i, (name, key, doc) in enumerate(_OPTIONS):
        out.append(
            _bool(name, flags[key], f"model reading: {doc}", "TC_VB_OPTS" if i == 0 else None)
        )
    out.append(
        _bool(
            "equilibrium_start",
            scn.x0 is None,
            "start at the paper's static equilibrium "
            "x(0) of Section 4.1 computed from the parameters (false: x0_*)",
            "TC_VB_EQUILIBRIUM",
        )
    )
    for i, v in enumerate(_state_vars("parameter", x0, "initial value")):
        blk = "TC_VR_X0" if i == 0 else None
        out.append(
            _real(
                f"x0_{v.name}",
                "parameter",
                v.start,
                v.unit,
                f"initial {v.description.split(' (')[0]}, used when equilibrium_start is false",
                blk,
            )
        )
    out.append(
        _real(
            "h",
            "parameter",
            scn.Ts / scn.substeps,
            "s",
            "internal RK4 step [s] (the "
            "communication step is split into ceil(H / h) equal RK4 steps)",
            "TC_VR_H",
        )
    )
    out.append(_bool("wind_on", scn.wind is not None, "apply the wind pulse (62)", "TC_VB_WIND_ON"))
    out.extend(_wind_vars(wind))
    out.append(
        _bool(
            "faults_on", scn.faults is not None, "apply the actuator faults (8)", "TC_VB_FAULTS_ON"
        )
    )
    out.append(
        _bool(
            "fault_efficiency80",
            faults.luff_fault_mode == "efficiency80",
            "luffing fault read as a loss of fault_luff_loss of Fl (docs/model.md#item-8; "
            "false: the printed Delta2 beta2 Phi2)",
            "TC_VB_EFF80",
        )
    )
    out.extend(_fault_vars(faults))
    return out + _calculated_vars()


def _calculated_vars() -> list[FmuVariable]:
    """Holding inputs and static deformations, computed by the FMU from its parameters."""
    calc = "calculatedParameter"
    out = [
        _real(f"{name}_hold", calc, None, unit,
              f"{meaning} that holds the crane at rest at the initial state "
              f"[{unit.replace('.', ' ')}]", "TC_VR_HOLD" if i == 0 else None)
        for i, (name, unit, meaning) in enumerate(_INPUTS)
    ]  # fmt: skip
    out.append(_real("q_bar", calc, None, "m", "static deformation of the telescopic cylinder, "
                     "eq. (64) [m]", "TC_VR_QBAR"))  # fmt: skip
    out.append(_real("s_bar", calc, None, "m", "static stretch of the rope, eq. (63) [m]",
                     "TC_VR_SBAR"))  # fmt: skip
    return out


def _holding(scn: Any) -> np.ndarray:
    from telecrane.crane.model import CraneModel
    from telecrane.crane.operating_point import holding_inputs

    return holding_inputs(
        CraneModel(params=scn.plant, options=scn.model_options), scn.resolved_x0()
    )


def _ts_var(scn: Any) -> FmuVariable:
    return _real(
        "Ts",
        "local",
        scn.Ts,
        "s",
        "controller period [s]: the law is sampled at Ts "
        "(communication steps must be multiples of Ts)",
        "TC_VR_TS",
    )


def variables(scn: Any, kind: str) -> list[FmuVariable]:
    """The variables of the FMU ``kind`` (one of :data:`KINDS`) with start values from ``scn``.

    Parameters
    ----------
    scn
        The scenario (:class:`telecrane.scenario.Scenario`): plant parameters, model readings,
        initial state, wind, faults, Ts and substeps give the start values.
    kind
        ``"plant"``, ``"controller"`` or ``"closed-loop"``.

    Returns
    -------
    list of FmuVariable
        In value-reference order within each base type.
    """
    if kind == "plant":
        return [
            *_input_vars("input", _holding(scn), "input, held over each communication step"),
            *_state_vars("output", None, "output"),
            *_plant_params(scn),
        ]
    if kind == "controller":
        return [
            *_state_vars("input", scn.resolved_x0(), "measured input"),
            *_input_vars("output", None, "output of the control law"),
            _ts_var(scn),
        ]
    if kind == "closed-loop":
        return [
            *_state_vars("output", None, "output"),
            *_input_vars("output", None, "output of the control law"),
            *_plant_params(scn),
            _ts_var(scn),
        ]
    from telecrane.errors import ConfigError

    raise ConfigError(f"FMU kind: expected one of {', '.join(KINDS)}, got {kind!r}.")
