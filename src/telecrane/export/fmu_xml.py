"""The files made from an FMU's variable table: ``modelDescription.xml`` and ``tc_fmu_vars.h``.

The table is :func:`telecrane.export.fmu_model.variables`. FMI 2.0: value references are the
index of a variable among those of its base type (Real, Boolean), in table order, in both
files. FMI 3.0 (:func:`model_description_xml3`, :func:`build_description_xml3`): value
references are unique over all variables, the Float64 ones first (the same numbers as FMI
2.0), then the Booleans offset by their number, then the independent variable ``time``
(``csrc/fmi3_cs.c`` maps them back).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

from telecrane.export.fmu_model import FmuVariable

__all__ = [
    "UNITS",
    "build_description_xml3",
    "model_description_xml",
    "model_description_xml3",
    "value_references",
    "value_references3",
    "vars_header",
]

#: C codes of the causalities (``tc_real_kind`` in the generated header).
_KIND_CODE = {"parameter": 0, "input": 1, "output": 2, "calculatedParameter": 3, "local": 4}

#: FMI unit name -> SI base-unit exponents (kg, m, s, rad).
UNITS: dict[str, dict[str, int]] = {
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "m2": {"m": 2},
    "s": {"s": 1},
    "1/s": {"s": -1},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.s": {"kg": 1, "m": 1, "s": -1},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "N/m": {"kg": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
    "N/m2": {"kg": 1, "m": -1, "s": -2},
}


def value_references(vs: list[FmuVariable]) -> list[int]:
    """Value reference of each variable: its index among the variables of its base type."""
    count = {"Real": 0, "Boolean": 0}
    out = []
    for v in vs:
        out.append(count[v.type])
        count[v.type] += 1
    return out


def _num(x: float) -> str:
    if math.isinf(x):
        return "INF" if x > 0 else "-INF"
    return repr(float(x))


def _common_elements(
    root: ET.Element, vs: list[FmuVariable], units: tuple[str, ...], t_end: float, step: float
) -> ET.Element:
    """The elements FMI 2.0 and 3.0 share after the co-simulation one: unit definitions (with
    ``units``), log categories, default experiment; returns the empty ``ModelVariables``."""
    _units(root, vs, units)
    lc = ET.SubElement(root, "LogCategories")
    ET.SubElement(lc, "Category", {"name": "logStatusError", "description": "errors"})
    ET.SubElement(
        root,
        "DefaultExperiment",
        {"startTime": "0.0", "stopTime": _num(t_end), "stepSize": _num(step)},
    )
    return ET.SubElement(root, "ModelVariables")


def _var_attrs(v: FmuVariable, vr: int) -> dict[str, str]:
    """The attributes of a model variable that FMI 2.0 and 3.0 share, in document order."""
    attrs = {
        "name": v.name,
        "valueReference": str(vr),
        "description": v.description,
        "causality": v.causality,
        "variability": v.variability,
    }
    if v.initial is not None:
        attrs["initial"] = v.initial
    return attrs


def _start(v: FmuVariable, start: float | bool) -> str:
    """The start value ``start`` of ``v`` as XML text."""
    return ("true" if start else "false") if v.type == "Boolean" else _num(start)


def model_description_xml(
    vs: list[FmuVariable],
    *,
    model_identifier: str,
    description: str,
    guid: str,
    sources: list[str],
    t_end: float,
    step: float,
    version: str,
) -> str:
    """The FMI 2.0 co-simulation ``modelDescription.xml`` (a source FMU with a binary).

    Outputs depend on no input, except those of the controller (direct feedthrough from the
    ten states); every output and calculated parameter is an initial unknown.
    """
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "2.0",
            "modelName": model_identifier,
            "guid": guid,
            "description": description,
            "generationTool": f"telecrane {version}",
            "variableNamingConvention": "flat",
            "numberOfEventIndicators": "0",
        },
    )
    cs = ET.SubElement(
        root,
        "CoSimulation",
        {
            "modelIdentifier": model_identifier,
            "canHandleVariableCommunicationStepSize": "true",
            "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true",
        },
    )
    sf = ET.SubElement(cs, "SourceFiles")
    for name in sources:
        ET.SubElement(sf, "File", {"name": name})
    mv = _common_elements(root, vs, (), t_end, step)
    for v, vr in zip(vs, value_references(vs)):
        sv = ET.SubElement(mv, "ScalarVariable", _var_attrs(v, vr))
        t = ET.SubElement(sv, v.type)
        if v.unit is not None:
            t.set("unit", v.unit)
        if v.start is not None:
            t.set("start", _start(v, v.start))
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    inputs = [str(i + 1) for i, v in enumerate(vs) if v.causality == "input"]
    for i, v in enumerate(vs):
        if v.causality == "output":
            dep = {
                "dependencies": " ".join(inputs),
                "dependenciesKind": " ".join("dependent" for _ in inputs),
            }
            ET.SubElement(
                outs,
                "Unknown",
                {"index": str(i + 1), **dep}
                if inputs
                else {"index": str(i + 1), "dependencies": ""},
            )
    ini = ET.SubElement(ms, "InitialUnknowns")
    for i, v in enumerate(vs):
        if v.causality in ("output", "calculatedParameter"):
            ET.SubElement(ini, "Unknown", {"index": str(i + 1)})
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def value_references3(vs: list[FmuVariable]) -> list[int]:
    """FMI 3.0 value reference of each variable: Float64 as in FMI 2.0, Booleans after them."""
    n_real = sum(v.type == "Real" for v in vs)
    return [vr + (n_real if v.type == "Boolean" else 0) for v, vr in zip(vs, value_references(vs))]


def _units(root: ET.Element, vs: list[FmuVariable], extra: tuple[str, ...] = ()) -> None:
    used = {v.unit for v in vs if v.unit is not None} | set(extra)
    ud = ET.SubElement(root, "UnitDefinitions")
    for name in sorted(used):
        base = ET.SubElement(ET.SubElement(ud, "Unit", {"name": name}), "BaseUnit")
        for k, e in UNITS[name].items():
            base.set(k, str(e))


def model_description_xml3(
    vs: list[FmuVariable],
    *,
    model_identifier: str,
    description: str,
    token: str,
    t_end: float,
    step: float,
    version: str,
) -> str:
    """The FMI 3.0 co-simulation ``modelDescription.xml`` (no event mode, fixed parameters).

    The same variables, units, start values and dependencies as :func:`model_description_xml`,
    as ``Float64`` / ``Boolean`` elements with the value references of
    :func:`value_references3`, plus the independent variable ``time``; the source files are
    listed in ``sources/buildDescription.xml`` (:func:`build_description_xml3`).
    """
    root = ET.Element(
        "fmiModelDescription",
        {
            "fmiVersion": "3.0",
            "modelName": model_identifier,
            "instantiationToken": token,
            "description": description,
            "generationTool": f"telecrane {version}",
            "variableNamingConvention": "flat",
        },
    )
    ET.SubElement(
        root,
        "CoSimulation",
        {
            "modelIdentifier": model_identifier,
            "canHandleVariableCommunicationStepSize": "true",
            "canGetAndSetFMUState": "true",
            "canSerializeFMUState": "true",
            "hasEventMode": "false",
        },
    )
    mv = _common_elements(root, vs, ("s",), t_end, step)  # "s": the unit of time
    vrs = value_references3(vs)
    time_vr = str(len(vs))
    ET.SubElement(
        mv,
        "Float64",
        {
            "name": "time",
            "valueReference": time_vr,
            "description": "simulation time",
            "causality": "independent",
            "variability": "continuous",
            "unit": "s",
        },
    )
    for v, vr in zip(vs, vrs):
        attrs = _var_attrs(v, vr)
        if v.unit is not None:
            attrs["unit"] = v.unit
        if v.start is not None:
            attrs["start"] = _start(v, v.start)
        ET.SubElement(mv, "Float64" if v.type == "Real" else "Boolean", attrs)
    ms = ET.SubElement(root, "ModelStructure")
    inputs = [str(vr) for v, vr in zip(vs, vrs) if v.causality == "input"]
    for v, vr in zip(vs, vrs):
        if v.causality == "output":
            dep = {"dependencies": " ".join(inputs)}
            if inputs:
                dep["dependenciesKind"] = " ".join("dependent" for _ in inputs)
            ET.SubElement(ms, "Output", {"valueReference": str(vr), **dep})
    for v, vr in zip(vs, vrs):
        if v.causality in ("output", "calculatedParameter"):
            ET.SubElement(ms, "InitialUnknown", {"valueReference": str(vr)})
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def build_description_xml3(model_identifier: str, sources: list[str]) -> str:
    """``sources/buildDescription.xml`` of an FMI 3.0 source FMU: the C99 files to compile."""
    root = ET.Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    bc = ET.SubElement(root, "BuildConfiguration", {"modelIdentifier": model_identifier})
    sfs = ET.SubElement(bc, "SourceFileSet", {"language": "C99"})
    for name in sources:
        ET.SubElement(sfs, "SourceFile", {"name": name})
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _c_num(x: float | None) -> str:
    if x is None:
        return "0.0"
    if math.isinf(x):
        return "HUGE_VAL" if x > 0 else "-HUGE_VAL"
    return repr(float(x))


def vars_header(
    vs: list[FmuVariable],
    *,
    guid: str,
    model_identifier: str,
    Ts: float,
    ctrl_header: str | None = None,
) -> str:
    """The C header ``tc_fmu_vars.h``: value references, start values and causality codes."""
    reals = [v for v in vs if v.type == "Real"]
    bools = [v for v in vs if v.type == "Boolean"]
    lines = [
        f"/* tc_fmu_vars.h - generated by telecrane.export.fmu for {model_identifier}.",
        " * Do not edit: the variable table lives in telecrane/export/fmu_model.py. */",
        "#ifndef TC_FMU_VARS_H",
        "#define TC_FMU_VARS_H",
        "",
        "#include <math.h>",
        "",
        f'#define TC_FMU_GUID "{guid}"',
        f'#define TC_FMU_ID "{model_identifier}"',
        f"#define TC_FMU_TS {_c_num(Ts)}",
        f"#define TC_NR {len(reals)}",
        f"#define TC_NB {len(bools)}",
        "#define TC_KIND_PARAMETER 0",
        "#define TC_KIND_INPUT 1",
    ]
    if ctrl_header is not None:
        lines.append(f'#define TC_FMU_CTRL_HEADER "{ctrl_header}"')
    for group in (reals, bools):
        for vr, v in enumerate(group):
            if v.block is not None:
                lines.append(f"#define {v.block} {vr} /* {v.name} */")
    lines.append("")
    starts = ",\n    ".join(f"{_c_num(v.start)} /* {vr} {v.name} */" for vr, v in enumerate(reals))
    kinds = ", ".join(str(_KIND_CODE[v.causality]) for v in reals)
    bstarts = ", ".join("1" if v.start else "0" for v in bools) or "0"
    lines += [
        "#ifdef TC_FMU_DEFINE_TABLES /* only in tc_fmu_core.c */",
        f"static const double tc_real_start[TC_NR] = {{\n    {starts}}};",
        f"static const unsigned char tc_real_kind[TC_NR] = {{{kinds}}};",
        f"static const int tc_bool_start[TC_NB > 0 ? TC_NB : 1] = {{{bstarts}}};",
        "#endif",
        "",
        "#endif /* TC_FMU_VARS_H */",
        "",
    ]
    return "\n".join(lines)
