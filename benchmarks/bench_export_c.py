"""The exported C laws: cost per sample against the compiled Python step, in one run.

Run on demand (not part of the test suite)::

    python benchmarks/bench_export_c.py [--t-end 45] [--repeat 3] [--controllers nfoc,foc,...]

For each controller the paper's scenario (wind + faults, alpha = 0.9 for nfoc/foc) is run once
by telecrane (compiled engine) to record the states x_k. Then both steps are driven over the same
recorded states by a loop in their own language, so no interpreter sits between samples:

* C: ``telecrane export c`` output built with the strict flags (``-std=c99 ... -O2``; also
  ``-O3``, ``-O2 -march=native`` and, to show what fused multiply-adds change,
  ``-O2 -march=native -ffp-contract=fast``), driven by a small C loop (one ctypes call for the
  whole run);
* Python: the compiled step ``CompiledController.step_fn`` driven by an ``@njit`` loop.

Best of ``--repeat`` runs, per sample, in process CPU time (``time.process_time``: steadier
than wall time on a shared machine); the 1-minute load average is printed beside the figures.
For every C build the largest deviation of u from the recorded Python run is reported
(|du| relative to the channel's peak). Also reported: sizeof(state) in bytes (double and
``-DTC_FLOAT``), the float32 build's cost, and its deviation from the double build on the run
(largest |du| relative to the channel's peak, per channel: over all samples, and over the
samples where both builds give every sliding variable the same sign; where they do not, the
discontinuous switching term eta sgn(e) itself jumps, and those samples are counted).
Target (issue 12): C step <= 2 us per sample at alpha = 0.9.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

from telecrane.export.build import STRICT_FLAGS, CCompilerError, build_shared
from telecrane.export.c_controller import c_name, generate
from telecrane.scenario import paper_scenario
from telecrane.simulation import prepare, simulate

DP = ctypes.POINTER(ctypes.c_double)

_DRIVER = """#include "telecrane_{cname}.h"
unsigned long bench_sizeof(void);
long bench_run(const double *T, const double *X, long n, double *U, double *E);
unsigned long bench_sizeof(void) {{ return (unsigned long)sizeof(TC_CTRL_STATE); }}
long bench_run(const double *T, const double *X, long n, double *U, double *E)
{{
    TC_CTRL_STATE s;
    long k;
    TC_CTRL_INIT(&s);
    for (k = 0; k < n; ++k) {{
        if (TC_CTRL_STEP(&s, T[k], X + 10 * k, U + 3 * k) != TC_OK) {{
            return k;
        }}
        if (E) {{
            TC_CTRL_INFO(&s, E + 6 * k);
        }}
    }}
    return n;
}}
"""


@numba.njit
def _loop(step_fn, params, state, T, X, U, INFO):
    for k in range(X.shape[0]):
        step_fn(params, state, k, T[k], X[k], U[k], INFO[k])


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(DP)


def _build(scn, tmp: Path, defines: tuple[str, ...], flags: tuple[str, ...] = STRICT_FLAGS):
    cname = c_name(scn.controller.name)
    files = generate(scn, tmp)
    drv = tmp / "bench_driver.c"
    drv.write_text(_DRIVER.format(cname=cname))
    srcs = [f for f in files if f.suffix == ".c" and f.name != "main.c"] + [drv]
    tag = "_".join(defines) or "double"
    so = build_shared(srcs, tmp / f"bench_{tag}.so", defines=defines, flags=flags)
    lib = ctypes.CDLL(str(so))
    lib.bench_sizeof.restype = ctypes.c_ulong
    lib.bench_run.restype = ctypes.c_long
    lib.bench_run.argtypes = [DP, DP, ctypes.c_long, DP, DP]
    return lib


def _time_c(lib, T, X, repeat: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Best CPU time per sample (info not read), then one run recording u and info."""
    n = len(T)
    U = np.empty((n, 3))
    E = np.empty((n, 6))
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        done = lib.bench_run(_ptr(T), _ptr(X), n, _ptr(U), None)
        best = min(best, time.process_time() - t0)
        if done != n:
            raise RuntimeError(f"C step refused sample {done}")
    lib.bench_run(_ptr(T), _ptr(X), n, _ptr(U), _ptr(E))
    return best / n, U, E


def _time_python(scn, T, X, repeat: int) -> float:
    st = prepare(scn)
    n = len(T)
    U = np.empty((n, 3))
    INFO = np.empty((n, 6))

    def fresh():
        return st.ctrl.compile(st.nominal, st.ref, st.x0, float(scn.Ts), st.n)

    c = fresh()
    _loop(c.step_fn, c.params, c.state, T[:2], X[:2], U[:2], INFO[:2])  # JIT outside the timing
    best = np.inf
    for _ in range(repeat):
        c = fresh()
        t0 = time.process_time()
        _loop(c.step_fn, c.params, c.state, T, X, U, INFO)
        best = min(best, time.process_time() - t0)
    return best / n


#: the double builds timed: name -> flags
BUILDS = {
    "c": STRICT_FLAGS,
    "c_O3": (*STRICT_FLAGS[:-1], "-O3"),
    "c_native": (*STRICT_FLAGS, "-march=native"),
    "c_native_fma": (*STRICT_FLAGS, "-march=native", "-ffp-contract=fast"),
}


def _time_builds(scn, d: Path, T, X, u_ref, repeat: int) -> tuple[dict, np.ndarray, np.ndarray]:
    """Per build of :data:`BUILDS`: us per sample and max |du| / peak against ``u_ref``."""
    out: dict = {}
    peak = np.max(np.abs(u_ref), axis=0)
    U = E = np.empty(0)
    for name, flags in BUILDS.items():
        try:
            lib = _build(scn, d / name, (), flags)
        except CCompilerError:  # e.g. -march=native on a compiler without it
            out[f"{name}_us"] = out[f"{name}_vs_python"] = None
            continue
        us, Ub, Eb = _time_c(lib, T, X, repeat)
        out[f"{name}_us"] = 1e6 * us
        out[f"{name}_load"] = os.getloadavg()[0]
        out[f"{name}_vs_python"] = float(np.max(np.abs(Ub - u_ref) / peak))
        if name == "c":
            U, E, out["state_bytes"] = Ub, Eb, int(lib.bench_sizeof())
    return out, U, E


def bench(controller: str, t_end: float, repeat: int, switching: str = "sign") -> dict:
    alpha = 0.9 if controller in ("nfoc", "nfoc-robust", "foc") else None
    kw = {"switching": switching} if controller in ("nfoc", "foc", "smc") else {}
    scn = paper_scenario(controller, alpha=alpha, disturbance="wind+faults", t_end=t_end, **kw)
    res = simulate(scn)
    T = np.ascontiguousarray(res.t)
    X = np.ascontiguousarray(res.x)
    with tempfile.TemporaryDirectory() as d:
        row, U, E = _time_builds(scn, Path(d), T, X, res.u, repeat)
        lib_f = _build(scn, Path(d) / "float", ("TC_FLOAT",))
        f_us, U_f, E_f = _time_c(lib_f, T, X, repeat)
        size_f = int(lib_f.bench_sizeof())
    py_us = _time_python(scn, T, X, repeat)
    py_load = os.getloadavg()[0]
    peak = np.max(np.abs(res.u), axis=0)
    # where float32 and double take a different sign of a sliding variable the law itself
    # jumps by the switching term (eta sgn e): those samples are counted and set apart
    same_sign = np.all(np.sign(E_f[:, :3]) == np.sign(E[:, :3]), axis=1)
    if controller in ("pid", "pid-stabilised"):
        same_sign[:] = True  # no switching term
    dev_f = np.abs(U_f - U)
    return {
        "controller": controller,
        "switching": kw.get("switching"),
        "alpha": alpha,
        "samples": len(T),
        "status": res.status,
        **row,
        "python_us": 1e6 * py_us,
        "python_load": py_load,
        "ratio_python_over_c": py_us / (1e-6 * row["c_us"]),
        "c_float_us": 1e6 * f_us,
        "state_bytes_float": size_f,
        "c_vs_python_max_abs_du_over_peak": (np.max(np.abs(U - res.u), axis=0) / peak).tolist(),
        "float_max_abs_du_over_peak": (np.max(dev_f, axis=0) / peak).tolist(),
        "float_sign_flip_samples": int(np.sum(~same_sign)),
        "float_max_abs_du_over_peak_same_sign": (np.max(dev_f[same_sign], axis=0) / peak).tolist(),
    }


def _fmt(v: float | None, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=45.0, help="horizon of the recorded run [s]")
    ap.add_argument("--repeat", type=int, default=3, help="best of N timings")
    ap.add_argument(
        "--controllers",
        default="nfoc,nfoc-robust,foc,smc,pid-stabilised",
        help="comma-separated names",
    )
    ap.add_argument(
        "--switching", default="sign", help="switching function of nfoc/foc/smc (sign, tanh, ...)"
    )
    ap.add_argument("--json", type=Path, default=None, help="also write the rows to this file")
    args = ap.parse_args()
    rows = [bench(c, args.t_end, args.repeat, args.switching) for c in args.controllers.split(",")]
    head = (
        f"{'controller':<16}{'samples':>8}{'C us':>7}{'-O3':>6}{'native':>7}{'+FMA':>6}"
        f"{'numba us':>9}{'ratio':>6}{'C f32':>7}{'state B':>8}{'f32 B':>7}{'load':>5}{'/py':>4}"
        f"  C-python |du|/peak (O2 native +FMA); f32 |du|/peak (all; sgn e equal: n flips)"
    )
    print(head)
    for r in rows:
        name = r["controller"] + (f" a={r['alpha']:g}" if r["alpha"] else "")
        dev = " ".join(_fmt(r[f"{b}_vs_python"], ".0e") for b in ("c", "c_native", "c_native_fma"))
        dev += "; " + " ".join(f"{v:.1e}" for v in r["float_max_abs_du_over_peak"])
        dev += "; " + " ".join(f"{v:.1e}" for v in r["float_max_abs_du_over_peak_same_sign"])
        dev += f": {r['float_sign_flip_samples']}"
        print(
            f"{name:<16}{r['samples']:>8}{r['c_us']:>7.2f}{_fmt(r['c_O3_us'], '6.2f')}"
            f"{_fmt(r['c_native_us'], '7.2f')}{_fmt(r['c_native_fma_us'], '6.2f')}"
            f"{r['python_us']:>9.2f}{r['ratio_python_over_c']:>6.2f}{r['c_float_us']:>7.2f}"
            f"{r['state_bytes']:>8}{r['state_bytes_float']:>7}{r['c_load']:>5.1f}"
            f"{r['python_load']:>4.1f}  {dev}"
        )
    print("target (issue 12): C step <= 2 us per sample for nfoc at alpha = 0.9")
    print("load: 1-minute load average after the C -O2 timing / after the numba timing")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
