"""Speed of the FMUs of ``telecrane export fmu`` on the paper run (NFOC alpha = 0.9, wind +
faults, 45 s at Ts = 1 ms), against telecrane's compiled closed loop measured in the same run.

Run on demand (not part of the test suite; needs gcc and fmpy)::

    python benchmarks/bench_fmu.py

Times (wall and this process's CPU time; on a shared machine the CPU time is the steadier
number): building each FMU (gcc included); the closed-loop FMU over 45 s in one ``doStep``;
the plant FMU and the controller FMU connected in a Python loop through fmpy (45,000
communication steps of 1 ms, the loop of tests/export/test_fmu_loop.py). The baseline is
:func:`telecrane.simulation.simulate` (compiled engine, after a warm-up call). It also prints
the largest state difference of each FMU path against the baseline.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

STATES = ("phi", "psi", "q", "s", "theta", "phi_dot", "psi_dot", "q_dot", "s_dot", "theta_dot")
INPUTS = ("Mh", "Fl", "Fe")


def _timed(f):
    w, c = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - w, time.process_time() - c


def _slave(path: Path, name: str):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(path))
    s = FMU2Slave(
        guid=md.guid,
        unzipDirectory=extract(str(path)),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    return s, {v.name: v.valueReference for v in md.modelVariables}


def main() -> None:
    from telecrane.export.fmu import build_fmu
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    scn = paper_scenario("nfoc", 0.9, "wind+faults")
    simulate(scn)  # warm-up: numba compilation and caches
    ref, w, c0 = _timed(lambda: simulate(scn))
    print(f"baseline simulate (compiled)      wall {w:7.3f} s   cpu {c0:7.3f} s")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        paths = {}
        for what, s in (("plant", paper_scenario()), ("controller", scn), ("closed-loop", scn)):
            paths[what], w, c = _timed(lambda what=what, s=s: build_fmu(s, what, d / f"{what}.fmu"))
            print(f"build {what:<12}                wall {w:7.3f} s   cpu {c:7.3f} s (+ gcc)")

        loop, vl = _slave(paths["closed-loop"], "loop")
        loop.exitInitializationMode()
        _, w1, c1 = _timed(lambda: loop.doStep(0.0, scn.t_end))
        err = np.max(np.abs(np.array(loop.getReal([vl[n] for n in STATES])) - ref.x[-1]))
        print(f"closed-loop FMU, one doStep 45 s  wall {w1:7.3f} s   cpu {c1:7.3f} s   "
              f"|x - ref| at 45 s {err:.2e}")  # fmt: skip

        plant, vp = _slave(paths["plant"], "plant")
        plant.setBoolean([vp["wind_on"], vp["faults_on"]], [True, True])
        plant.exitInitializationMode()
        ctrl, vc = _slave(paths["controller"], "ctrl")
        ctrl.exitInitializationMode()
        px, pu = [vp[n] for n in STATES], [vp[n] for n in INPUTS]
        cx, cu = [vc[n] for n in STATES], [vc[n] for n in INPUTS]

        def run():
            X = np.empty((scn.n_steps, 10))
            for k in range(scn.n_steps):
                x = plant.getReal(px)
                ctrl.setReal(cx, x)
                u = ctrl.getReal(cu)
                X[k] = x
                if k == scn.n_steps - 1:
                    break
                plant.setReal(pu, u)
                plant.doStep(k * scn.Ts, scn.Ts)
                ctrl.doStep(k * scn.Ts, scn.Ts)
            return X

        X, w2, c2 = _timed(run)
        err = np.max(np.abs(X - ref.x))
        print(f"plant + controller FMUs via fmpy  wall {w2:7.3f} s   cpu {c2:7.3f} s   "
              f"max |x - ref| {err:.2e}")  # fmt: skip
        print(f"ratios (cpu) closed-loop FMU / simulate = {c1 / c0:.2f}, "
              f"fmpy loop / simulate = {c2 / c0:.2f}")  # fmt: skip
        for s in (loop, plant, ctrl):
            s.terminate()
            s.freeInstance()


if __name__ == "__main__":
    main()
