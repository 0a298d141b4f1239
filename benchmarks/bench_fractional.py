"""Benchmark of telecrane.fractional against its exact twins and installed peers (on demand).

Run:  python benchmarks/bench_fractional.py [--full] [--repeat N]

Cases (targets from the project's issue #2):

1. streaming Caputo D^0.9, 45,000 steps at h = 1e-3: fast history, 1 and 100 channels
   (targets <= 5 us and <= 25 us a step), against the exact full history at 100 channels
   (target >= 25x); agreement fast vs exact printed. Optional peer: ``fracmem`` (compressed
   Grünwald-Letnikov filter, Python step, 1 channel).
2. whole-signal L1 of 45,000 points against pycaputo's L1 (target >= 100x, same error).
3. FODE D^0.9 y = -y, y(0) = 1, h = 1e-3, 45,000 steps: max error vs E_0.9(-t^0.9)
   (target <= 2e-7, < 1 s), against pycaputo's PECE (target >= 35x), and the cost per
   component (1, 10, 100).

The slow baselines (the exact history, pycaputo's L1 and PECE) are measured in full at 45,000
points with ``--full`` (a few minutes). Without it they are *estimated*, and the table says so:
each is timed at n and 2n points (n = 4,500, 3,000 and 2,250) and its 45,000-point time
extrapolated with the growth exponent measured between the two, ``t(N) = t(2n) (N/2n)^p``.
An assumed ``p = 2`` overstates pycaputo, which grows as n^1.6-1.8 at these sizes (measured in
full at 45,000 points: 2,600x for L1 and 425x for the FODE, against 4,233x and 812x from an
N^2 extrapolation).

Ratios are against baselines measured in the same run. Timings are the best of ``--repeat``.
"""

from __future__ import annotations

import argparse
import importlib.util
import time

import numba
import numpy as np

from telecrane.fractional import (
    CaputoDerivative,
    evaluate,
    mittag_leffler,
    solve_fode,
    stream,
)
from telecrane.fractional.stream import _run_nb

H = 1e-3
N = 45_000


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _baseline_time(run, n_small: int, full: bool) -> tuple[float, object, int, str]:
    """Time of ``run(N)`` for a slow baseline: measured (``full``) or extrapolated honestly.

    Returns ``(seconds at N, output of the largest run, its n, note for the table)``.
    Without ``full``, ``run`` is timed at ``n_small`` and ``2 n_small`` and the time at ``N``
    extrapolated with the exponent measured between them (never an assumed one).
    """
    if full:
        t0 = time.perf_counter()
        out = run(N)
        return time.perf_counter() - t0, out, N, "measured in full at 45,000"
    t0 = time.perf_counter()
    run(n_small)
    t1 = time.perf_counter() - t0
    t0 = time.perf_counter()
    out = run(2 * n_small)
    t2 = time.perf_counter() - t0
    p = float(np.log(t2 / t1) / np.log(2.0))
    est = t2 * (N / (2 * n_small)) ** p
    note = f"ESTIMATE: timed at n={n_small} and {2 * n_small}, grows as n^{p:.2f}, extrapolated"
    return est, out, 2 * n_small, note


def _signal(n: int, c: int) -> np.ndarray:
    t = np.arange(n) * H
    rng = np.random.default_rng(0)
    phase = rng.uniform(0, 2 * np.pi, c)
    f = np.sin(3 * t[:, None] + phase) + 0.3 * np.sign(np.sin(11 * t[:, None] + phase))
    return np.ascontiguousarray(f)


@numba.njit(cache=True)
def _decay_nb(t, y):
    return -y


def bench_stream(rows, full: bool, repeat: int) -> None:
    op = CaputoDerivative(0.9)
    per_step = {}
    for c in (1, 100):
        f = _signal(N, c)
        s = stream(op, H, c, N, history="fast", tol=1e-12)
        _run_nb(s.params, s.init(), f[:10])  # compile / load cache
        t_fast, out_fast = _best(lambda s=s, f=f: _run_nb(s.params, s.init(), f), repeat)
        per_step[c] = t_fast / N * 1e6
        rows.append(
            (f"stream Caputo 0.9 fast, {c} ch", t_fast / N * 1e6, "us/step", None, None,
             f"{s.n_exp} exponentials; target <= {5 if c == 1 else 25} us")
        )  # fmt: skip
        ref = evaluate(op, f, H)
        rel = np.max(np.abs(out_fast - ref)) / np.max(np.abs(ref))
        rows.append((f"  fast vs exact sum, {c} ch", rel, "rel", None, None, "target <= 1e-10"))
    # exact history at 100 channels
    c = 100
    f = _signal(N, c)
    se = stream(op, H, c, N, history="exact")
    _run_nb(se.params, se.init(), f[:10])
    t_ex_full, out_ex, n_run, note = _baseline_time(
        lambda n: _run_nb(se.params, se.init(), f[:n]), 4_500, full
    )
    sf = stream(op, H, c, N, history="fast")
    t_fast, out_fast = _best(lambda: _run_nb(sf.params, sf.init(), f), repeat)
    rows.append(
        ("stream exact history, 100 ch", t_ex_full / N * 1e6, "us/step", t_fast / N * 1e6,
         t_ex_full / t_fast, f"exact/fast; {note}; target >= 25x")
    )  # fmt: skip
    rel = np.max(np.abs(out_fast[:n_run] - out_ex)) / np.max(np.abs(out_ex))
    rows.append((f"  fast vs exact stream ({n_run} steps)", rel, "rel", None, None, ""))
    # Python-level pure step (copies the state) for reference
    s1 = stream(op, H, 1, N)
    st = s1.init()
    t0 = time.perf_counter()
    for k in range(2000):
        st, _ = s1.step(st, f[k, :1])
    rows.append(
        ("Stream.step (Python, pure), 1 ch", (time.perf_counter() - t0) / 2000 * 1e6, "us/step",
         None, None, "copies the state each call")
    )  # fmt: skip
    if importlib.util.find_spec("fracmem") is not None:
        import fracmem

        x = f[:, 0].copy()
        filt = fracmem.CompressedFractionalFilter.from_analytic(
            alpha=0.9, h=H, L=32, p=16, definition="caputo", j_max=N
        )
        filt.reset_stream()
        n_peer = 5000
        t0 = time.perf_counter()
        y_peer = np.array([filt.step(v) for v in x[:n_peer]])
        t_peer = (time.perf_counter() - t0) / n_peer
        exact_gl = fracmem.caputo_derivative(x[:n_peer], 0.9, H, fracmem.gl_weights(0.9, n_peer))
        rel_peer = np.max(np.abs(y_peer - exact_gl)) / np.max(np.abs(exact_gl))
        rows.append(
            ("peer fracmem step (GL, L=32, p=16), 1 ch", t_peer * 1e6, "us/step",
             per_step[1], t_peer * 1e6 / per_step[1],
             f"peer col: ours fast 1 ch; peer's rel. err vs its exact GL {rel_peer:.1e}")
        )  # fmt: skip
    else:
        rows.append(("peer fracmem", None, "", None, None, "not installed"))


def bench_whole_signal(rows, full: bool, repeat: int) -> None:
    op = CaputoDerivative(0.9)
    t = np.arange(N) * H
    f = np.sin(t)
    exact = t**0.1 * mittag_leffler(-(t**2), 2.0, 1.1)
    t_ours, ours = _best(lambda: evaluate(op, f, H), repeat)
    err_ours = np.max(np.abs(ours - exact))
    if importlib.util.find_spec("pycaputo") is None:
        rows.append(("whole-signal L1, 45,000", t_ours * 1e3, "ms", None, None, "pycaputo absent"))
        return
    from pycaputo.differentiation import caputo as pcc
    from pycaputo.differentiation import diff
    from pycaputo.grid import make_uniform_points

    def peer(n: int):
        p = make_uniform_points(n, 0.0, (n - 1) * H)
        return diff(pcc.L1(0.9), np.sin(p.x), p)

    t_peer, theirs, n_peer, note = _baseline_time(peer, 3_000, full)
    err_peer = np.max(np.abs(theirs[1:] - exact[1:n_peer]))
    err_ours_n = np.max(np.abs(ours[1:n_peer] - exact[1:n_peer]))
    diff_ = np.max(np.abs(theirs[1:] - ours[1:n_peer]))
    rows.append(
        ("whole-signal L1 Caputo 0.9, n=45,000", t_ours * 1e3, "ms", t_peer * 1e3,
         t_peer / t_ours, f"pycaputo L1 {note}; target >= 100x")
    )  # fmt: skip
    rows.append(
        (f"  max error vs closed form (n={n_peer})", err_ours_n, "abs", err_peer, None,
         f"ours / pycaputo; |ours - pycaputo| = {diff_:.1e}; ours at 45,000: {err_ours:.1e}")
    )  # fmt: skip


def bench_fode(rows, full: bool, repeat: int) -> None:
    a = 0.9
    solve_fode(_decay_nb, 1.0, a, H, 10)
    t_nb, sol = _best(lambda: solve_fode(_decay_nb, 1.0, a, H, N), repeat)
    err = np.max(np.abs(sol.y - mittag_leffler(-(sol.t**a), a)))
    t_py, sol_py = _best(lambda: solve_fode(lambda t, y: -y, 1.0, a, H, N), 1)
    assert np.array_equal(sol.y, sol_py.y)
    peer_t = None
    if importlib.util.find_spec("pycaputo") is not None:
        from pycaputo import fracevolve
        from pycaputo.controller import make_fixed_controller
        from pycaputo.derivatives import CaputoDerivative as D
        from pycaputo.fode import caputo as pfc

        def peer(n: int):
            stepper = pfc.PECE(
                ds=(D(a),),
                control=make_fixed_controller(H, tstart=0.0, nsteps=n),
                source=lambda t, y: -y,
                y0=(np.array([1.0]),),
                corrector_iterations=1,
            )
            return fracevolve(stepper, dtinit=H)

        peer_t, theirs, n_peer, note = _baseline_time(peer, 2_250, full)
        d = np.max(np.abs(np.asarray(theirs.y).ravel() - sol.y[: n_peer + 1]))
        rows.append(
            ("FODE PECE D^0.9 y=-y, 45,000 steps (njit f)", t_nb, "s", peer_t, peer_t / t_nb,
             f"pycaputo PECE {note}; target >= 35x, < 1 s")
        )  # fmt: skip
        rows.append((f"  |ours - pycaputo| over {n_peer} steps", d, "abs", None, None, ""))
    else:
        rows.append(("FODE PECE 45,000 steps (njit f)", t_nb, "s", None, None, "pycaputo absent"))
    rows.append(("  FODE max error vs E_0.9(-t^0.9)", err, "abs", None, None, "target <= 2e-7"))
    rows.append(("  FODE, Python f", t_py, "s", None, None, "same result bit for bit"))
    base = None
    for d in (1, 10, 100):
        y0 = np.ones(d)
        t_d, _ = _best(lambda y0=y0: solve_fode(_decay_nb, y0, a, H, N), repeat)
        base = base or t_d
        rows.append((f"  FODE {d} components", t_d, "s", None, t_d / base, "ratio vs 1 comp."))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--full", action="store_true", help="run the O(n^2) baselines in full")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    peers = [m for m in ("pycaputo", "fracmem") if importlib.util.find_spec(m) is not None]
    print(f"peers installed: {', '.join(peers) or 'none'}; numba {numba.__version__}")
    rows: list = []
    bench_stream(rows, args.full, args.repeat)
    bench_whole_signal(rows, args.full, args.repeat)
    bench_fode(rows, args.full, args.repeat)
    print(f"{'case':46s} {'ours':>10s} {'unit':8s} {'peer/base':>10s} {'ratio':>8s}  notes")
    for name, ours, unit, peer, ratio, note in rows:
        o = "-" if ours is None else f"{ours:10.3g}"
        p = "" if peer is None else f"{peer:10.3g}"
        r = "" if ratio is None else f"{ratio:8.1f}"
        print(f"{name:46s} {o:>10s} {unit:8s} {p:>10s} {r:>8s}  {note}")


if __name__ == "__main__":
    main()
