"""Find the system C compiler and build the exported C sources (tests, benchmarks, FMU).

The C sources shipped with telecrane live in ``telecrane/export/csrc`` (:func:`csrc_dir`);
:func:`build_shared` compiles a list of them into a shared library for ``ctypes``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

__all__ = [
    "STRICT_FLAGS",
    "CCompilerError",
    "build_shared",
    "c_compiler",
    "crane_sources",
    "csrc_dir",
    "plant_sources",
]

STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")
"""The flags every exported source must compile under (issue 12)."""


class CCompilerError(RuntimeError):
    """No C compiler was found, or a compilation failed (the message carries its output)."""


def csrc_dir() -> Path:
    """Directory of the C sources shipped with telecrane (``tc_real.h``, ``tc_crane.[ch]``, ...)."""
    return Path(__file__).resolve().parent / "csrc"


def crane_sources() -> list[Path]:
    """The crane model in C: ``tc_real.h``, ``tc_crane.h``, ``tc_crane.c`` (in this order)."""
    d = csrc_dir()
    return [d / "tc_real.h", d / "tc_crane.h", d / "tc_crane.c"]


def plant_sources() -> list[Path]:
    """:func:`crane_sources` plus ``tc_plant.[ch]`` (wind, faults and the RK4 step)."""
    d = csrc_dir()
    return [*crane_sources(), d / "tc_plant.h", d / "tc_plant.c"]


def c_compiler() -> str | None:
    """The C compiler to use: ``$CC`` if set, else the first of cc, gcc, clang on PATH."""
    env = os.environ.get("CC", "").strip()
    if env:
        return env if shutil.which(env.split()[0]) else None
    for name in ("cc", "gcc", "clang"):
        if shutil.which(name):
            return name
    return None


def build_shared(
    sources: Sequence[Path | str],
    out: Path | str,
    *,
    include_dirs: Sequence[Path | str] = (),
    defines: Sequence[str] = (),
    flags: Sequence[str] = STRICT_FLAGS,
) -> Path:
    """Compile C ``sources`` (``.c`` files; headers are ignored) into the shared library ``out``.

    Parameters
    ----------
    sources
        C files; entries not ending in ``.c`` are skipped (so a file list may include headers).
    out
        Path of the library to write (``.so``; ``.dylib``/``.dll`` on other platforms).
    include_dirs
        Extra ``-I`` directories (the directory of each source is always included).
    defines
        Preprocessor definitions without the ``-D`` (e.g. ``"TC_FLOAT"``).
    flags
        Compiler flags; default :data:`STRICT_FLAGS`.

    Returns
    -------
    Path
        ``out``.

    Raises
    ------
    CCompilerError
        If no compiler is found or the compilation fails (compiler output in the message).
    """
    cc = c_compiler()
    if cc is None:
        raise CCompilerError(
            "no C compiler found: expected cc, gcc or clang on PATH (or $CC); "
            "install one, e.g. `apt-get install gcc`."
        )
    srcs = [Path(s) for s in sources if str(s).endswith(".c")]
    incs = {str(Path(s).resolve().parent) for s in srcs} | {str(Path(i)) for i in include_dirs}
    out = Path(out)
    shared = ["-dynamiclib"] if sys.platform == "darwin" else ["-shared"]
    cmd = [
        *cc.split(),
        *flags,
        "-fPIC",
        *shared,
        *(f"-I{i}" for i in sorted(incs)),
        *(f"-D{d}" for d in defines),
        *(str(s) for s in srcs),
        "-o",
        str(out),
        "-lm",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise CCompilerError(
            f"C compilation failed (exit {proc.returncode}): {' '.join(cmd)}\n"
            f"{proc.stdout}{proc.stderr}"
        )
    return out
