"""Per-sample cost of every controller: compiled step vs its NumPy reference step.

Run on demand (not part of the test suite)::

    /work/venv/bin/python benchmarks/bench_controllers.py [--n 45000] [--n-numpy 2000]

The compiled steps are driven by a minimal @njit loop over a recorded smooth state trajectory
(the state and inputs of the paper's scenario scale, near the target so the RBF nodes are
active); the loop's own cost is measured separately (a do-nothing step) and reported. The NumPy
steps run over ``--n-numpy`` samples (cost per sample; the NumPy path's cost grows with the
history length only for the exact history). The exact-history NFOC is O(k) per sample, so its
compiled cost is reported as the mean over the first ``--n-exact`` samples and labelled.
Target (brief): compiled NFOC, alpha = 0.9, fast history, under 20 us per sample.
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np

from telecrane.controllers import ActuatorLimits, make_controller
from telecrane.crane import CraneModel
from telecrane.crane.operating_point import initial_state, target

TS = 1e-3


@numba.njit(cache=True)
def _noop_step(params, state, k, t, x, u_out, info_out):
    u_out[0] = x[0]


@numba.njit
def _loop(step_fn, params, state, Ts, X, U, INFO):
    for k in range(X.shape[0]):
        step_fn(params, state, k, k * Ts, X[k], U[k], INFO[k])


def _trajectory(ref: np.ndarray, n: int) -> np.ndarray:
    t = np.arange(n) * TS
    A = np.array([0.3, 0.2, 0.25, 0.2, 0.1])
    w = np.array([0.7, 1.1, 0.9, 1.3, 1.7])
    ph = w[None, :] * t[:, None]
    return np.ascontiguousarray(np.hstack([ref + A * np.sin(ph), A * w * np.cos(ph)]))


def _time_compiled(ctrl, model, ref, x0, X, repeat: int = 3) -> float:
    n = X.shape[0]
    U = np.empty((n, 3))
    INFO = np.empty((n, 6))
    cc = ctrl.compile(model, ref, x0, TS, n)
    _loop(cc.step_fn, cc.params, cc.copy().state, TS, X[:2], U[:2], INFO[:2])  # compile
    best = np.inf
    for _ in range(repeat):
        c = ctrl.compile(model, ref, x0, TS, n)
        t0 = time.perf_counter()
        _loop(c.step_fn, c.params, c.state, TS, X, U, INFO)
        best = min(best, time.perf_counter() - t0)
    return best / n


def _time_numpy(ctrl, model, ref, x0, X) -> float:
    n = X.shape[0]
    st = ctrl.init(model, ref, x0, TS, n)
    st, _, _ = ctrl.step(st, 0, 0.0, X[0])  # warm up
    t0 = time.perf_counter()
    for k in range(1, n):
        st, _, _ = ctrl.step(st, k, k * TS, X[k])
    return (time.perf_counter() - t0) / (n - 1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=45_000, help="compiled samples (fast history)")
    ap.add_argument("--n-numpy", type=int, default=2_000, help="NumPy samples")
    ap.add_argument("--n-exact", type=int, default=10_000, help="compiled samples, exact history")
    args = ap.parse_args()

    model = CraneModel()
    x0 = np.asarray(initial_state(model.params), dtype=float)
    ref = np.asarray(target(model.params), dtype=float)
    X = _trajectory(ref, args.n)

    # loop overhead
    U = np.empty((args.n, 3))
    INFO = np.empty((args.n, 6))
    dummy = np.zeros(1)
    _loop(_noop_step, dummy, dummy, TS, X[:2], U[:2], INFO[:2])
    t0 = time.perf_counter()
    _loop(_noop_step, dummy, dummy, TS, X, U, INFO)
    overhead = (time.perf_counter() - t0) / args.n

    cases = [
        ("nfoc a=0.9 fast", make_controller("nfoc", alpha=0.9), args.n),
        ("nfoc a=0.95 fast", make_controller("nfoc", alpha=0.95), args.n),
        ("nfoc a=1", make_controller("nfoc", alpha=1.0), args.n),
        ("nfoc a=0.9 exact", make_controller("nfoc", alpha=0.9, history="exact"), args.n_exact),
        ("nfoc-robust a=0.9", make_controller("nfoc-robust", alpha=0.9), args.n),
        ("nfoc-robust a=0.95", make_controller("nfoc-robust", alpha=0.95), args.n),
        ("nfoc-robust a=1", make_controller("nfoc-robust", alpha=1.0), args.n),
        ("foc a=0.9 fast", make_controller("foc", alpha=0.9), args.n),
        ("smc", make_controller("smc"), args.n),
        ("pid", make_controller("pid"), args.n),
        ("pid-stabilised", make_controller("pid-stabilised"), args.n),
        (
            "nfoc a=0.9 + limits",
            ActuatorLimits(u_max=1e7, du_max=1e9).wrap(make_controller("nfoc", alpha=0.9)),
            args.n,
        ),
    ]
    print(f"numba {numba.__version__}; loop overhead {overhead * 1e6:.3f} us/sample (included)")
    print(f"{'controller':22s} {'samples':>8s} {'compiled us':>12s} {'numpy us':>10s} "
          f"{'numpy/compiled':>15s}")  # fmt: skip
    compiled = {}
    for name, ctrl, n in cases:
        tc = _time_compiled(ctrl, model, ref, x0, X[:n])
        tn = _time_numpy(ctrl, model, ref, x0, X[: args.n_numpy])
        compiled[name] = tc
        print(f"{name:22s} {n:8d} {tc * 1e6:12.3f} {tn * 1e6:10.1f} {tn / tc:15.1f}")
    print("(nfoc-robust's Python step copies the state and calls the compiled kernel)")
    ratio = compiled["nfoc-robust a=0.9"] / compiled["nfoc a=0.9 fast"]
    print(f"nfoc-robust / printed nfoc at alpha = 0.9, same run: {ratio:.2f}")
    print("targets: nfoc a=0.9 fast under 20 us/sample (aim ~5 us); nfoc-robust a=0.9 <= 10 us")


if __name__ == "__main__":
    main()
