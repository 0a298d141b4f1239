"""FMI 2.0 and 3.0 co-simulation FMUs of the crane, its controller and the closed loop (issue 12).

:func:`build_fmu` writes one ``.fmu`` (a zip) for a :class:`telecrane.scenario.Scenario`::

    modelDescription.xml                 variables, units, start values (fmu_model.py)
    sources/*.c, *.h                     every C source: a source FMU (FMI 2.0: <SourceFiles>
                                         listed; FMI 3.0: sources/buildDescription.xml)
    binaries/linux64/<id>.so             the same sources built here with the C compiler
                                         (FMI 3.0: binaries/x86_64-linux/<id>.so)
    resources/scenario.toml              the resolved scenario of the start values (it rebuilds
                                         the FMU: telecrane export fmu ... scenario.toml)

The C code: ``csrc/fmi2_cs.c`` (the generic FMI 2.0 wrapper, its declarations in
``csrc/tc_fmi2.h``, written from the standard) or ``csrc/fmi3_cs.c`` and
``csrc/fmi3_unsupported.c`` (FMI 3.0, declarations in ``csrc/tc_fmi3.h``), each only its
version's API surface on the shared core ``csrc/tc_fmu_core.[ch]`` (instance set-up, start
values, state machine, value access, stepping, FMU state) and the same model interface
``csrc/tc_fmu_model.h``; ``csrc/tc_fmu_params.[ch]`` (parameters ->
packed vectors, initial equilibrium, holding inputs), ``csrc/tc_fmu_parts.h`` (plant and
controller halves) and one model file per kind (``fmu_plant.c``, ``fmu_controller.c``,
``fmu_closed_loop.c``); the crane (``tc_crane.[ch]``), wind, faults and RK4 (``tc_plant.[ch]``)
and the control laws (:func:`telecrane.export.c_controller.generate`) are those of
``telecrane export c``, each tested against its Python twin.

Numerics: the plant FMU splits a communication step H into ``ceil(H / h)`` equal classical RK4
steps with the inputs held (so H = h = 1 ms is exactly one step of telecrane's sampled-data
simulation, :func:`telecrane.simulation.plant.rk4_step_nb`); the controller FMU steps its law
once per communication step, which must equal the law's period Ts; the closed-loop FMU runs
the loop of :func:`telecrane.simulation.simulate` inside (law at ``t_k = k Ts``, input held,
``Ts / h`` RK4 substeps), any communication step that is a multiple of Ts.
"""

from __future__ import annotations

import hashlib
import platform
import shutil
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from typing import Any

from telecrane.export.build import STRICT_FLAGS, build_shared, csrc_dir
from telecrane.export.fmu_model import KINDS, variables
from telecrane.export.fmu_xml import (
    build_description_xml3,
    model_description_xml,
    model_description_xml3,
    vars_header,
)

__all__ = ["FMI_VERSIONS", "KINDS", "build_fmu", "platform_dir"]

#: The FMI versions :func:`build_fmu` writes.
FMI_VERSIONS = (2, 3)
#: The FMI-version independent core the wrappers share (instance, state machine, values, steps).
_CORE = ("tc_fmu_model.h", "tc_fmu_parts.h", "tc_fmu_core.h", "tc_fmu_core.c")
#: The FMI layer per version (the rest of the sources are shared).
_COMMON = {
    2: ("tc_fmi2.h", *_CORE, "fmi2_cs.c"),
    3: ("tc_fmi3.h", *_CORE, "fmi3_cs.c", "fmi3_unsupported.c"),
}
_PLANT = (
    "tc_real.h",
    "tc_crane.h",
    "tc_crane.c",
    "tc_plant.h",
    "tc_plant.c",
    "tc_fmu_params.h",
    "tc_fmu_params.c",
)
_MODEL_FILE = {
    "plant": "fmu_plant.c",
    "controller": "fmu_controller.c",
    "closed-loop": "fmu_closed_loop.c",
}
#: Export only the fmi2 functions (tc_fmi2.h marks them), so that two FMUs in one process never
#: bind each other's internal functions.
_HIDDEN = () if sys.platform.startswith("win") else ("-fvisibility=hidden",)
#: Fixed zip timestamps: the same scenario gives the same archive layout and texts.
_ZIP_TIME = (2020, 1, 1, 0, 0, 0)


def platform_dir(fmi_version: int = 2) -> tuple[str, str]:
    """(FMI platform folder, shared-library suffix) of this machine.

    FMI 2.0: e.g. ("linux64", ".so"); FMI 3.0: the platform tuple, e.g. ("x86_64-linux", ".so").
    """
    bits = "64" if sys.maxsize > 2**32 else "32"
    if sys.platform.startswith("linux"):
        system, old, suffix = "linux", f"linux{bits}", ".so"
    elif sys.platform == "darwin":
        system, old, suffix = "darwin", f"darwin{bits}", ".dylib"
    elif sys.platform.startswith("win"):
        system, old, suffix = "windows", f"win{bits}", ".dll"
    else:
        raise RuntimeError(f"FMU binaries: unsupported platform {sys.platform!r}.")
    if fmi_version == 2:
        return old, suffix
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "x64": "x86_64", "arm64": "aarch64", "i686": "x86", "i386": "x86"}
    return f"{arch.get(machine, machine)}-{system}", suffix


def _controller_sources(scn: Any, where: Path) -> tuple[str, list[Path]]:
    """(C name of the law, its generated header, sources) from the C export of the law."""
    from telecrane.export import c_controller

    files = [Path(f) for f in c_controller.generate(scn, where)]
    srcs = [f for f in files if f.suffix in (".c", ".h") and f.name != "main.c"]
    headers = [f for f in srcs if f.suffix == ".h" and f.name.startswith("telecrane_")]
    if len(headers) != 1:
        raise RuntimeError(
            f"c_controller.generate gave {[f.name for f in files]}: expected one "
            "telecrane_<name>.h with the TC_CTRL_* aliases."
        )
    return headers[0].name, srcs


def _identifier(scn: Any, kind: str) -> str:
    if kind == "plant":
        return "telecrane_plant"
    name = str(scn.controller.name).replace("-", "_")
    alpha = getattr(scn.controller, "alpha", None)
    tag = "" if alpha is None else "_a" + f"{float(alpha):g}".replace(".", "p")
    return f"telecrane_{name}{tag}_{kind.replace('-', '_')}"


def _describe(scn: Any, kind: str) -> str:
    if kind == "plant":
        return (
            "telecrane: the 5-DOF telescopic boom crane (Tuan & Duong 2022) with wind (62) and "
            "actuator faults (8); inputs held, classical RK4 inside"
        )
    law = f"{scn.controller.name} (alpha = {getattr(scn.controller, 'alpha', 1.0):g})"
    if kind == "controller":
        return f"telecrane: the sampled control law {law} at Ts = {scn.Ts:g} s"
    return f"telecrane: the crane under the sampled control law {law}, Ts = {scn.Ts:g} s"


def _sources(scn: Any, what: str, src: Path, fmi_version: int) -> str | None:
    """Copy every C source of the FMU into ``src``; return the law's header (None: plant)."""
    names = list(_COMMON[fmi_version]) + ([] if what == "controller" else list(_PLANT))
    for name in [*names, _MODEL_FILE[what]]:
        shutil.copyfile(csrc_dir() / name, src / name)
    if what == "plant":
        return None
    gen = src.parent / "law"
    gen.mkdir()
    ctrl_header, law = _controller_sources(scn, gen)
    for f in law:
        if not (src / f.name).exists():
            shutil.copyfile(f, src / f.name)
    return ctrl_header


def _description(scn: Any, vs: list, what: str, ident: str, guid: str, c_files: list[str],
                 fmi_version: int) -> tuple[str, list[tuple[str, bytes]]]:  # fmt: skip
    """(modelDescription.xml, extra archive entries: FMI 3.0's sources/buildDescription.xml)."""
    from telecrane import __version__

    common = {
        "model_identifier": ident,
        "description": _describe(scn, what),
        "t_end": scn.t_end,
        "step": scn.Ts,
        "version": __version__,
    }
    if fmi_version == 2:
        return model_description_xml(vs, guid=guid, sources=c_files, **common), []
    build = build_description_xml3(ident, c_files)
    return model_description_xml3(vs, token=guid, **common), [
        ("sources/buildDescription.xml", build.encode())
    ]


def build_fmu(
    scn: Any = None, what: str = "plant", out: Path | str = "crane.fmu", fmi_version: int = 2
) -> Path:
    """Write an FMI 2.0 (or 3.0) co-simulation FMU of ``what`` for the scenario ``scn``.

    Parameters
    ----------
    scn
        The scenario (:class:`telecrane.scenario.Scenario`); None = the paper's crane and NFOC
        law (``paper_scenario()``), without wind and faults. Its plant parameters, model
        readings, initial state, disturbances, Ts and substeps give the start values; the
        controller (controller and closed-loop FMUs) is its C export, made for the nominal
        model.
    what
        ``"plant"``, ``"controller"`` or ``"closed-loop"``.
    out
        Path of the ``.fmu`` to write (its folder must exist).
    fmi_version
        2 (FMI 2.0, default) or 3 (FMI 3.0: the same variables and C model behind the FMI 3.0
        functions of ``csrc/fmi3_cs.c``).

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    telecrane.errors.ConfigError
        If ``what``, ``out`` or ``fmi_version`` is not valid.
    telecrane.export.build.CCompilerError
        If no C compiler is found or the build fails.
    """
    from telecrane.config import dump_scenario
    from telecrane.errors import ConfigError

    if what not in KINDS:
        raise ConfigError(f"FMU kind: expected one of {', '.join(KINDS)}, got {what!r}.")
    if fmi_version not in FMI_VERSIONS:
        raise ConfigError(f"FMI version: expected 2 or 3, got {fmi_version!r}.")
    out = Path(out)
    if out.suffix != ".fmu":
        raise ConfigError(f"FMU path: expected a file name ending in .fmu, got {str(out)!r}.")
    if not out.parent.is_dir():
        raise ConfigError(f"FMU path: the folder {str(out.parent)!r} does not exist; create it.")
    if scn is None:
        from telecrane.scenario import paper_scenario

        scn = paper_scenario()
    vs = variables(scn, what)
    ident = _identifier(scn, what)
    plat, suffix = platform_dir(fmi_version)
    with tempfile.TemporaryDirectory(prefix="telecrane-fmu-") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        ctrl_header = _sources(scn, what, src, fmi_version)
        c_files = sorted(f.name for f in src.iterdir() if f.suffix == ".c")
        digest = hashlib.sha256(repr(vs).encode())
        for f in sorted(src.iterdir()):
            digest.update(f.name.encode() + f.read_bytes())
        guid = "{" + str(uuid.UUID(digest.hexdigest()[:32])) + "}"
        (src / "tc_fmu_vars.h").write_text(
            vars_header(vs, guid=guid, model_identifier=ident, Ts=scn.Ts, ctrl_header=ctrl_header)
        )
        xml, extra = _description(scn, vs, what, ident, guid, c_files, fmi_version)
        lib = Path(tmp) / f"{ident}{suffix}"
        build_shared(
            [src / f for f in c_files],
            lib,
            include_dirs=[src],
            flags=(*STRICT_FLAGS, *_HIDDEN),
        )
        entries: list[tuple[str, bytes]] = [("modelDescription.xml", xml.encode())]
        entries += [(f"sources/{f.name}", f.read_bytes()) for f in sorted(src.iterdir())]
        entries += extra
        entries.append((f"binaries/{plat}/{ident}{suffix}", lib.read_bytes()))
        toml = dump_scenario(scn, Path(tmp) / "scenario.toml", f"start values of {ident}.fmu")
        entries.append(("resources/scenario.toml", toml.read_bytes()))
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
            for name, data in entries:
                zf.writestr(zipfile.ZipInfo(name, _ZIP_TIME), data, zipfile.ZIP_DEFLATED)
    return out
