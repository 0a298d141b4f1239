"""Shared helpers of the C-export tests: compile once per session, load through ctypes."""

from __future__ import annotations

import atexit
import ctypes
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

from telecrane.export.build import (
    STRICT_FLAGS,
    build_shared,
    c_compiler,
    csrc_dir,
    plant_sources,
)

DP = ctypes.POINTER(ctypes.c_double)


def require_cc() -> str:
    """The C compiler, or skip the calling test with the reason."""
    cc = c_compiler()
    if cc is None:
        pytest.skip("no C compiler (cc, gcc or clang) on PATH: the C export cannot be compiled")
    return cc


def ptr(a: np.ndarray):
    """ctypes double* of a C-contiguous float64 array (kept alive by the caller)."""
    assert a.dtype == np.float64 and a.flags.c_contiguous
    return a.ctypes.data_as(DP)


def load_crane(tmp: Path) -> ctypes.CDLL:
    """Build ``tc_crane.c`` and ``tc_plant.c`` (double) into a shared library and load it."""
    lib = ctypes.CDLL(str(build_shared(plant_sources(), tmp / "libtc_plant.so")))
    names = (
        "tc_crane_mass_matrix",
        "tc_crane_terms",
        "tc_crane_generalized_force",
        "tc_crane_rhs",
        "tc_crane_reduced",
        "tc_crane_weq",
        "tc_wind_force",
        "tc_fault_force",
        "tc_plant_f",
        "tc_plant_rk4_step",
    )
    for name in names:
        getattr(lib, name).restype = None
    lib.tc_wind_force.argtypes = [DP, ctypes.c_double, DP]
    lib.tc_fault_force.argtypes = [DP, ctypes.c_double, DP, DP, DP, DP]
    lib.tc_plant_f.argtypes = [DP, DP, DP, ctypes.c_double, DP, DP, DP]
    lib.tc_plant_rk4_step.argtypes = [DP, DP, DP, ctypes.c_double, DP, DP, ctypes.c_double]
    return lib


_SIZEOF_C = """#include "telecrane_{cname}.h"
unsigned long tc_test_sizeof(void);
unsigned long tc_test_sizeof(void) {{ return (unsigned long)sizeof(TC_CTRL_STATE); }}
"""


class CController:
    """A generated controller loaded through ctypes (state in a caller-owned buffer)."""

    def __init__(self, lib: ctypes.CDLL, cname: str) -> None:
        self.lib = lib
        self.cname = cname
        lib.tc_test_sizeof.restype = ctypes.c_ulong
        self.size = int(lib.tc_test_sizeof())
        self._step = getattr(lib, f"tc_{cname}_step")
        self._step.argtypes = [ctypes.c_void_p, ctypes.c_double, DP, DP]
        self._step.restype = ctypes.c_int
        self._init = getattr(lib, f"tc_{cname}_init")
        self._init.argtypes = [ctypes.c_void_p]
        self._info = getattr(lib, f"tc_{cname}_info")
        self._info.argtypes = [ctypes.c_void_p, DP]
        self._copy = getattr(lib, f"tc_{cname}_copy")
        self._copy.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        self.state = self.new_state()
        self.u = np.zeros(3)
        self.info_buf = np.zeros(6)

    def new_state(self) -> ctypes.Array:
        """A fresh initialised state buffer."""
        buf = (ctypes.c_char * self.size)()
        self._init(buf)
        return buf

    def step(self, t: float, x: np.ndarray, state: ctypes.Array | None = None) -> int:
        """One step into ``self.u``; returns the C return code."""
        xx = np.ascontiguousarray(x, dtype=np.float64)
        return int(self._step(self.state if state is None else state, t, ptr(xx), ptr(self.u)))

    def info(self) -> np.ndarray:
        self._info(self.state, ptr(self.info_buf))
        return self.info_buf.copy()

    def copy_state(self) -> ctypes.Array:
        dst = (ctypes.c_char * self.size)()
        self._copy(dst, self.state)
        return dst


_OBJECTS: dict[tuple[tuple[str, ...], str], Path] = {}
_OBJ_DIR: list[Path] = []


def _fixed_object(name: str, defines: tuple[str, ...]) -> Path:
    """The fixed csrc file ``name`` compiled once per session (strict flags, -fPIC).

    Only the generated ``telecrane_<cname>.c`` differs between cases, so each case compiles
    that one file and links these (the generated copies of the fixed files are identical to
    csrc: :func:`build_controller` checks it).
    """
    key = (defines, name)
    if key not in _OBJECTS:
        cc = require_cc()
        if not _OBJ_DIR:
            _OBJ_DIR.append(Path(tempfile.mkdtemp(prefix="tc_objs_")))
            atexit.register(shutil.rmtree, _OBJ_DIR[0], True)
        tag = "_".join(defines) or "double"
        obj = _OBJ_DIR[0] / f"{Path(name).stem}_{tag}.o"
        src = csrc_dir() / name
        cmd = [cc, *STRICT_FLAGS, "-fPIC", *(f"-D{d}" for d in defines), "-c", str(src)]
        proc = subprocess.run([*cmd, "-o", str(obj)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        _OBJECTS[key] = obj
    return _OBJECTS[key]


def build_controller(scn, tmp: Path, defines: tuple[str, ...] = ()) -> CController:
    """Generate the scenario's C law into ``tmp``, build it as a shared library, load it."""
    from telecrane.export.c_controller import c_name, generate

    cname = c_name(scn.controller.name)
    files = generate(scn, tmp)
    helper = tmp / "tc_test_sizeof.c"
    helper.write_text(_SIZEOF_C.format(cname=cname))
    fixed = [f for f in files if f.suffix == ".c" and (csrc_dir() / f.name).exists()]
    for f in fixed:
        assert f.read_bytes() == (csrc_dir() / f.name).read_bytes(), f"{f.name} differs"
    gen = [tmp / f"telecrane_{cname}.c", helper]
    tag = "_".join(d.lower() for d in defines) or "double"
    so = tmp / f"lib{cname}_{tag}.so"
    objs = [str(_fixed_object(f.name, tuple(defines))) for f in fixed]
    cmd = [
        require_cc(), *STRICT_FLAGS, "-fPIC", "-shared", f"-I{tmp}",
        *(f"-D{d}" for d in defines), *map(str, gen), *objs, "-o", str(so), "-lm",
    ]  # fmt: skip
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return CController(ctypes.CDLL(str(so)), cname)


def short_scenario(controller: str, alpha: float | None = None, t_end: float = 2.5, **kw):
    """The paper scenario on a short horizon with the wind pulse and all three faults early.

    Wind on [0.5, 1.5) s; faults from 1.0 s (drum), 0.8-1.6 s (luff), 1.2 s (extension), so a
    2.5 s run exercises every disturbance path of the oracle and the plant.
    """
    import math

    from telecrane.disturbances import ActuatorFaults, WindPulse
    from telecrane.scenario import paper_scenario

    faults = kw.pop("faults", ActuatorFaults(t_on=(1.0, 0.8, 1.2), t_off=(math.inf, 1.6, math.inf)))
    return paper_scenario(
        controller,
        alpha=alpha,
        disturbance="wind+faults",
        t_end=t_end,
        wind=WindPulse(t_on=0.5, t_off=1.5),
        faults=faults,
        **kw,
    )


def replay(cc: CController, res) -> tuple[np.ndarray, np.ndarray]:
    """Feed the recorded states of ``res`` into the C step; return (u (n, 3), info (n, 6))."""
    n = len(res.t)
    U = np.empty((n, 3))
    info = np.empty((n, 6))
    for k in range(n):
        rc = cc.step(float(res.t[k]), res.x[k])
        assert rc == 0, f"C step returned {rc} at sample {k}"
        U[k] = cc.u
        info[k] = cc.info()
    return U, info


def u_errors(U: np.ndarray, U_ref: np.ndarray) -> np.ndarray:
    """Relative error per sample and channel: |dU| / max(|U_ref|, 1e-3 max_k |U_ref|).

    The floor (0.1 % of the channel's largest magnitude over the run) keeps a channel that
    crosses zero from dividing by ~0.
    """
    floor = 1e-3 * np.max(np.abs(U_ref), axis=0)
    return np.abs(U - U_ref) / np.maximum(np.abs(U_ref), np.maximum(floor, 1e-300))


def compare_u(U: np.ndarray, U_ref: np.ndarray, e_ref: np.ndarray, rtol: float = 1e-12):
    """Check U against U_ref at every sample; return (max error elsewhere, switching samples).

    A sample may differ by the switching term only if one of its sliding variables is within
    round-off of zero (|e_i| <= 1e-12 max(1, max |e_i|)): such samples are counted, not failed.
    """
    err = u_errors(U, U_ref)
    bad = np.any(err > rtol, axis=1)
    tiny = np.any(np.abs(e_ref) <= 1e-12 * np.maximum(1.0, np.max(np.abs(e_ref), axis=0)), axis=1)
    switching = bad & tiny
    hard = bad & ~tiny
    worst = float(np.max(err[~switching])) if np.any(~switching) else 0.0
    assert not np.any(hard), (
        f"C u differs from Python's at {int(hard.sum())} samples (first k = "
        f"{int(np.argmax(hard))}); largest relative difference {worst:.3e} > {rtol:g}"
    )
    return worst, int(switching.sum())
