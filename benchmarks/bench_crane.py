"""Cost of one evaluation of the crane's right-hand side (the innermost call of a simulation).

Run: ``python benchmarks/bench_crane.py [--calls N]``. Prints a table of the cost per call of

* the NumPy reference ``CraneModel.rhs`` (validated, dense solve): the baseline;
* ``CraneModel.rhs_compiled`` (validated Python wrapper around the kernels);
* ``kernels.rhs_nb`` called from Python with preallocated arrays (dispatch cost included);
* ``generalized_force_nb`` + ``rhs_nb`` inside one @njit loop (what the simulator's fused loop
  pays per stage), and ``reduced_nb`` (what a controller pays per sample);
* a whole 45 s RK4 run at 1 ms inside @njit (4 stages per step), per stage,

with ratios against the baseline measured in the same run. Compile time is excluded (warm-up).
The target of the brief is <= 2 us per kernel call from a jitted loop on the 2-core machine.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from telecrane.crane import CraneModel
from telecrane.crane import kernels as K
from telecrane.crane import operating_point as sc
from telecrane.disturbances import ActuatorFaults, WindPulse, fault_force_nb, wind_force_nb


@numba.njit(cache=True)
def _loop_rhs(p, x, u, wind, fault, n, Q, out):
    acc = 0.0
    for i in range(n):
        x[8] = 1e-3 * (i % 7)  # keep the compiler from hoisting the call out of the loop
        K.generalized_force_nb(p, x[:5], x[5:], u, wind, fault, Q)
        K.rhs_nb(p, x, Q, out)
        acc += out[6]
    return acc


@numba.njit(cache=True)
def _loop_reduced(p, x, n, Meq, Lnom, Jua):
    acc = 0.0
    for i in range(n):
        x[8] = 1e-3 * (i % 7)
        K.reduced_nb(p, x[:5], x[5:], Meq, Lnom, Jua)
        acc += Lnom[1]
    return acc


@numba.njit(cache=True)
def _rk4_run(p, pw, pf, x0, u, h, n_steps):
    x = x0.copy()
    xs = np.empty(10)
    k1 = np.empty(10)
    k2 = np.empty(10)
    k3 = np.empty(10)
    k4 = np.empty(10)
    Q = np.empty(5)
    w = np.empty(3)
    f = np.empty(3)
    t = 0.0
    for _ in range(n_steps):
        for stage in range(4):
            c = 0.0 if stage == 0 else (0.5 * h if stage < 3 else h)
            for j in range(10):
                if stage == 0:
                    xs[j] = x[j]
                elif stage == 1:
                    xs[j] = x[j] + c * k1[j]
                elif stage == 2:
                    xs[j] = x[j] + c * k2[j]
                else:
                    xs[j] = x[j] + c * k3[j]
            ts = t + c
            wind_force_nb(pw, ts, w)
            fault_force_nb(pf, ts, xs[:5], xs[5:], u, f)
            K.generalized_force_nb(p, xs[:5], xs[5:], u, w, f, Q)
            if stage == 0:
                K.rhs_nb(p, xs, Q, k1)
            elif stage == 1:
                K.rhs_nb(p, xs, Q, k2)
            elif stage == 2:
                K.rhs_nb(p, xs, Q, k3)
            else:
                K.rhs_nb(p, xs, Q, k4)
        for j in range(10):
            x[j] += (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        t += h
    return x


def _best(fn, repeats: int = 5) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20_000, help="calls per Python-level timing")
    args = ap.parse_args(argv)
    n_py = args.calls
    n_nb = 50 * n_py

    model = CraneModel()
    p = model.packed
    x = sc.initial_state(model.params)
    x[5:] = [0.1, 0.02, 0.05, -0.1, 0.03]
    u = sc.holding_inputs(model, sc.initial_state(model.params))
    wind = WindPulse().amplitudes
    fault = np.zeros(3)
    Q, out = np.empty(5), np.empty(10)
    Meq, Lnom, Jua = np.empty((3, 3)), np.empty(3), np.empty(3)

    # warm-up (compilation or cache load)
    model.rhs_compiled(0.0, x, u)
    _loop_rhs(p, x.copy(), u, wind, fault, 10, Q, out)
    _loop_reduced(p, x.copy(), 10, Meq, Lnom, Jua)
    pw, pf = WindPulse().packed, ActuatorFaults().packed
    _rk4_run(p, pw, pf, sc.initial_state(model.params), u, 1e-3, 10)

    def py_numpy():
        for _ in range(n_py):
            model.rhs(0.0, x, u)

    def py_compiled():
        for _ in range(n_py):
            model.rhs_compiled(0.0, x, u)

    def py_kernel():
        for _ in range(n_py):
            K.rhs_nb(p, x, Q, out)

    rows = []
    t_base = _best(py_numpy, 3) / n_py
    rows.append(("CraneModel.rhs (NumPy reference, validated)", t_base))
    rows.append(("CraneModel.rhs_compiled (validated wrapper)", _best(py_compiled) / n_py))
    rows.append(("kernels.rhs_nb called from Python", _best(py_kernel) / n_py))
    xl = x.copy()
    t = _best(lambda: _loop_rhs(p, xl, u, wind, fault, n_nb, Q, out)) / n_nb
    rows.append(("generalized_force_nb + rhs_nb in an @njit loop", t))
    t = _best(lambda: _loop_reduced(p, xl, n_nb, Meq, Lnom, Jua)) / n_nb
    rows.append(("reduced_nb in an @njit loop", t))
    x0 = sc.initial_state(model.params)
    n_steps = 45_000
    t_run = _best(lambda: _rk4_run(p, pw, pf, x0, u, 1e-3, n_steps), 3)
    rows.append(("45 s RK4 run at 1 ms in @njit (per stage, wind+faults)", t_run / (4 * n_steps)))

    print(f"crane rhs cost per call (numba {numba.__version__}, best of repeats)")
    print(f"{'path':58s} {'us/call':>10s} {'vs NumPy':>10s}")
    for name, sec in rows:
        print(f"{name:58s} {sec * 1e6:10.3f} {t_base / sec:10.1f}x")
    print(f"whole 45 s RK4 run (45,000 steps): {t_run * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
