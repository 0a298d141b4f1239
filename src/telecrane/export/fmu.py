"""FMI 2.0 co-simulation FMUs of the crane, its controller and the closed loop (issue 12, part 2).

:func:`build_fmu` writes one ``.fmu`` (a zip) for a :class:`telecrane.scenario.Scenario`::

    modelDescription.xml                 variables, units, start values (fmu_model.py)
    sources/*.c, *.h                     every C source: a source FMU (<SourceFiles> listed)
    binaries/linux64/<id>.so             the same sources built here with the C compiler
    resources/scenario.toml              the resolved scenario of the start values (it rebuilds
                                         the FMU: telecrane export fmu ... scenario.toml)

The C code: ``csrc/fmi2_cs.c`` (the generic FMI 2.0 wrapper, its declarations in
``csrc/tc_fmi2.h``, written from the standard), ``csrc/tc_fmu_params.[ch]`` (parameters ->
packed vectors, initial equilibrium, holding inputs), ``csrc/tc_fmu_parts.h`` (plant and
controller halves) and one model file per kind (``fmu_plant.c``, ``fmu_controller.c``,
``fmu_closed_loop.c``); the crane (``tc_crane.[ch]``), wind, faults and RK4 (``tc_plant.[ch]``)
and the control laws (:func:`telecrane.export.c_controller.generate`) are those of
``telecrane export c``, each tested against its Python twin.

Numerics: the plant FMU splits a communication step H into ``ceil(H / h)`` equal classical RK4
steps with the inputs held (so H = h = 1 ms is exactly one step of telecrane's sampled-data
simulation, :func:`telecrane.plant.rk4_step_nb`); the controller FMU steps its law once per
communication step, which must equal the law's period Ts; the closed-loop FMU runs the loop of
:func:`telecrane.simulate.simulate` inside (law at ``t_k = k Ts``, input held, ``Ts / h`` RK4
substeps), any communication step that is a multiple of Ts.
"""

from __future__ import annotations

import hashlib
import shutil
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from typing import Any

from telecrane.export.build import STRICT_FLAGS, build_shared, csrc_dir
from telecrane.export.fmu_model import KINDS, variables
from telecrane.export.fmu_xml import model_description_xml, vars_header

__all__ = ["KINDS", "build_fmu", "platform_dir"]

_COMMON = ("tc_fmi2.h", "tc_fmu_model.h", "tc_fmu_parts.h", "fmi2_cs.c")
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


def platform_dir() -> tuple[str, str]:
    """(FMI platform folder, shared-library suffix) of this machine, e.g. ("linux64", ".so")."""
    bits = "64" if sys.maxsize > 2**32 else "32"
    if sys.platform.startswith("linux"):
        return f"linux{bits}", ".so"
    if sys.platform == "darwin":
        return f"darwin{bits}", ".dylib"
    if sys.platform.startswith("win"):
        return f"win{bits}", ".dll"
    raise RuntimeError(f"FMU binaries: unsupported platform {sys.platform!r}.")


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


def build_fmu(scn: Any = None, what: str = "plant", out: Path | str = "crane.fmu") -> Path:
    """Write an FMI 2.0 co-simulation FMU of ``what`` for the scenario ``scn``.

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

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    telecrane.errors.ConfigError
        If ``what`` or ``out`` is not valid.
    telecrane.export.build.CCompilerError
        If no C compiler is found or the build fails.
    """
    from telecrane import __version__
    from telecrane.config import dump_scenario
    from telecrane.errors import ConfigError

    if what not in KINDS:
        raise ConfigError(f"FMU kind: expected one of {', '.join(KINDS)}, got {what!r}.")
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
    plat, suffix = platform_dir()
    with tempfile.TemporaryDirectory(prefix="telecrane-fmu-") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        names = list(_COMMON) + ([] if what == "controller" else list(_PLANT))
        for name in [*names, _MODEL_FILE[what]]:
            shutil.copyfile(csrc_dir() / name, src / name)
        ctrl_header = None
        if what != "plant":
            gen = Path(tmp) / "law"
            gen.mkdir()
            ctrl_header, law = _controller_sources(scn, gen)
            for f in law:
                if not (src / f.name).exists():
                    shutil.copyfile(f, src / f.name)
        c_files = sorted(f.name for f in src.iterdir() if f.suffix == ".c")
        digest = hashlib.sha256(repr(vs).encode())
        for f in sorted(src.iterdir()):
            digest.update(f.name.encode() + f.read_bytes())
        guid = "{" + str(uuid.UUID(digest.hexdigest()[:32])) + "}"
        (src / "tc_fmu_vars.h").write_text(
            vars_header(vs, guid=guid, model_identifier=ident, Ts=scn.Ts, ctrl_header=ctrl_header)
        )
        xml = model_description_xml(
            vs,
            model_identifier=ident,
            description=_describe(scn, what),
            guid=guid,
            sources=c_files,
            t_end=scn.t_end,
            step=scn.Ts,
            version=__version__,
        )
        lib = Path(tmp) / f"{ident}{suffix}"
        build_shared(
            [src / f for f in c_files],
            lib,
            include_dirs=[src],
            flags=(*STRICT_FLAGS, *_HIDDEN),
        )
        entries: list[tuple[str, bytes]] = [("modelDescription.xml", xml.encode())]
        entries += [(f"sources/{f.name}", f.read_bytes()) for f in sorted(src.iterdir())]
        entries.append((f"binaries/{plat}/{ident}{suffix}", lib.read_bytes()))
        toml = dump_scenario(scn, Path(tmp) / "scenario.toml", f"start values of {ident}.fmu")
        entries.append(("resources/scenario.toml", toml.read_bytes()))
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
            for name, data in entries:
                zf.writestr(zipfile.ZipInfo(name, _ZIP_TIME), data, zipfile.ZIP_DEFLATED)
    return out
