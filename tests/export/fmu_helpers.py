"""Shared helpers of the FMU tests: build once, open an FMU through fmpy's low-level API."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest

from .c_helpers import require_cc

STATES = ("phi", "psi", "q", "s", "theta", "phi_dot", "psi_dot", "q_dot", "s_dot", "theta_dot")
INPUTS = ("Mh", "Fl", "Fe")


def require_fmpy():
    """The fmpy module, or skip the calling test with the reason (it is in the test extra)."""
    return pytest.importorskip("fmpy", reason="fmpy is not installed: pip install -e '.[test]'")


_BUILT: dict[str, Path] = {}


def build(scn, what: str, folder: Path, fmi_version: int = 2) -> Path:
    """The FMU ``what`` of ``scn``, built into ``folder`` once per session (skips without a C
    compiler or fmpy); the same scenario, kind and FMI version in another module reuses it."""
    require_cc()
    require_fmpy()
    from telecrane.export.fmu import build_fmu

    key = json.dumps([what, fmi_version, scn.to_dict()], sort_keys=True, default=repr)
    if key not in _BUILT or not _BUILT[key].exists():
        name = f"{what}.fmu" if fmi_version == 2 else f"{what}_fmi{fmi_version}.fmu"
        _BUILT[key] = build_fmu(scn, what, folder / name, fmi_version=fmi_version)
    return _BUILT[key]


class Slave:
    """An instantiated FMU (fmpy ``FMU2Slave``) with its value references and log messages."""

    def __init__(self, path: Path, name: str = "inst"):
        from fmpy import calloc, extract, free, read_model_description
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log: list[str] = []
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=extract(str(path), tempfile.mkdtemp(dir=path.parent)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )

        def logger(env, inst, status, category, message):
            self.log.append(message.decode().replace("%%", "%"))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._cb = cb  # keep the callbacks alive as long as the instance
        self.fmu.instantiate(callbacks=cb)

    def start(self, reals: dict | None = None, bools: dict | None = None, t0: float = 0.0):
        """setupExperiment, initialization mode with the given parameters, exit."""
        self.fmu.setupExperiment(startTime=t0)
        self.fmu.enterInitializationMode()
        if reals:
            self.fmu.setReal([self.vr[k] for k in reals], [float(v) for v in reals.values()])
        if bools:
            self.fmu.setBoolean([self.vr[k] for k in bools], [bool(v) for v in bools.values()])
        self.fmu.exitInitializationMode()

    def get(self, names) -> np.ndarray:
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def set(self, names, values) -> None:
        self.fmu.setReal([self.vr[n] for n in names], [float(v) for v in values])

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def max_rel(got: np.ndarray, ref: np.ndarray) -> float:
    """max |got - ref| / (1 + |ref|) over the whole array."""
    return float(np.max(np.abs(np.asarray(got) - ref) / (1.0 + np.abs(ref))))
