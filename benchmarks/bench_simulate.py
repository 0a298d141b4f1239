"""Benchmark of the closed-loop simulator (run on demand, not in the test suite).

    /work/venv/bin/python benchmarks/bench_simulate.py [--numpy-horizon 2.0] [--repeat 3]

Measures, in one run on this machine:
- the 45 s paper scenario (Ts = 1 ms, 45,001 samples) with NFOC alpha = 0.9 (26 fractional
  channels, fast history) and wind + faults on the compiled engine: best of ``--repeat`` runs
  after one warm-up run (JIT compilation or cache load is reported separately);
- the NumPy reference engine on the same case over ``--numpy-horizon`` seconds, scaled
  linearly to 45 s (the fast history makes the per-sample cost constant; the scaling is stated
  in the table);
- the per-sample cost of the compiled controller step alone, driven by the recorded states of
  the run inside a jitted loop;
- a few other controllers for context.
Target (issue): compiled 45 s run <= 1 s wall (>= 45x real time); controller step < 20 us.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numba
import numpy as np

from telecrane.scenario import paper_scenario
from telecrane.simulation import prepare, simulate


@numba.njit
def _drive(step_fn, params, state, xs, u, info):
    for k in range(xs.shape[0]):
        step_fn(params, state, k, k * 1e-3, xs[k], u, info)
    return u[0]


def controller_step_cost(scn, xs: np.ndarray, repeat: int) -> float:
    """Seconds per sample of the compiled controller step alone (best of ``repeat``)."""
    st = prepare(scn)
    best = np.inf
    for i in range(repeat + 1):
        cc = st.ctrl.compile(st.nominal, st.ref, st.x0, scn.Ts, st.n)
        u, info = np.zeros(3), np.zeros(6)
        t0 = time.perf_counter()
        _drive(cc.step_fn, cc.params, cc.state, xs, u, info)
        dt = time.perf_counter() - t0
        if i > 0:  # the first call compiles _drive for this step function
            best = min(best, dt)
    return best / xs.shape[0]


def time_compiled(scn, repeat: int) -> tuple[float, float, float, object]:
    """(first call [s], best loop wall time [s], best simulate() total [s], result)."""
    t0 = time.perf_counter()
    res = simulate(scn)
    first = time.perf_counter() - t0
    best_loop = best_total = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate(scn)
        best_total = min(best_total, time.perf_counter() - t0)
        best_loop = min(best_loop, res.wall_time)
    return first, best_loop, best_total, res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--numpy-horizon", type=float, default=2.0, help="s of the NumPy run")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    scn = paper_scenario("nfoc", alpha=0.9, disturbance="wind+faults")
    first, loop, total, res = time_compiled(scn, args.repeat)
    assert res.ok, res.message
    n = res.n

    h = args.numpy_horizon
    short = dataclasses.replace(scn, t_end=h)
    t0 = time.perf_counter()
    ref = simulate(short, engine="numpy")
    np_time = time.perf_counter() - t0
    np_scaled = np_time * (scn.t_end / h)
    fast_short = simulate(short)
    agree = float(np.max(np.abs(ref.x - fast_short.x)))

    ctrl_cost = controller_step_cost(scn, res.x.copy(), args.repeat)

    rows = [
        ("NFOC a=0.9 wind+faults, compiled, 45 s (best loop)", loop, n),
        ("  same, whole simulate() call (set-up + loop)", total, n),
        ("  same, first call in this process (JIT/cache load)", first, n),
        (f"NFOC a=0.9, NumPy engine, {h:g} s scaled x{scn.t_end / h:g} to 45 s", np_scaled, n),
    ]
    others = [
        ("NFOC a=0.95 nominal", paper_scenario("nfoc", alpha=0.95)),
        ("NFOC a=1 nominal", paper_scenario("nfoc", alpha=1.0)),
        ("SMC wind+faults", paper_scenario("smc", disturbance="wind+faults")),
        ("NFOC a=0.9 exact history, 10 s", paper_scenario("nfoc", alpha=0.9, history="exact",
                                                         t_end=10.0)),
    ]  # fmt: skip
    for label, s in others:
        _, lp, _, r = time_compiled(s, max(1, args.repeat - 1))
        rows.append((f"{label}, compiled", lp, r.n))

    print(f"numba {numba.__version__}; {n} samples of Ts = {scn.Ts:g} s")
    print(f"{'case':66s} {'wall [s]':>9s} {'us/sample':>10s} {'x real time':>11s} {'vs NumPy':>9s}")
    print("(vs NumPy: against the NumPy engine on NFOC alpha = 0.9, per sample)")
    for label, wall, m in rows:
        horizon = (m - 1) * scn.Ts
        print(
            f"{label:66s} {wall:9.3f} {1e6 * wall / m:10.2f} {horizon / wall:11.1f} "
            f"{np_scaled * (m / n) / wall:9.1f}"
        )
    print(f"compiled NFOC a=0.9 controller step alone: {1e6 * ctrl_cost:.2f} us/sample")
    print(f"compiled vs NumPy engine over {h:g} s: max|dx| = {agree:.2e}")
    print(
        f"target: 45 s run <= 1 s -> {'met' if loop <= 1.0 else 'NOT met'} ({loop:.3f} s); "
        f"controller < 20 us -> {'met' if ctrl_cost < 20e-6 else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
