"""Benchmark of ``telecrane sweep``: runs per second against one-run-at-a-time baselines.

The workload is the shipped example ``paper_robustness`` (the 45 s paper scenario with wind and
faults, NFOC alpha = 0.95 and SMC on every draw, 12 uncertain quantities), with ``--draws``
draws. Measured in the same run:

* ``serial-warm``: one run at a time in this process, after one warm-up run per controller
  (numba compiled, modules imported): the cost of the simulation itself;
* ``fresh-process``: one run per new Python process (what a shell loop over
  ``telecrane simulate`` pays: interpreter start, imports, numba cache load);
* ``sweep``: ``run_sweep`` on the local process pool (``--workers``, default all cores), the
  whole call including pool start-up, for each ``--chunk-sizes`` value;
* ``dask`` (with ``--dask``): the same on a ``LocalCluster`` of worker processes.

The 1,000-draw time is extrapolated from the measured rate (2,000 runs / rate) unless
``--draws 1000`` is given. On a shared machine the numbers move with the load; the ratios
are measured in one run against baselines measured in the same run.

    python benchmarks/bench_sweep.py --draws 40
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import subprocess
import sys
import tempfile
import time


def _fresh_process_run(config: dict, seed: int) -> float:
    import json

    code = (
        "import json, sys\n"
        "from telecrane.simulation import run_case\n"
        "cfg = json.loads(sys.stdin.read())\n"
        f"run_case(cfg, {seed})\n"
    )
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], input=json.dumps(config), text=True, check=True)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=40)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--serial-draws", type=int, default=8, help="draws for serial-warm")
    ap.add_argument("--fresh-runs", type=int, default=2, help="runs for fresh-process")
    ap.add_argument("--chunk-sizes", default="2", help="comma-separated, e.g. 2,8")
    ap.add_argument("--dask", action="store_true", help="also time a dask LocalCluster")
    args = ap.parse_args(argv)

    from telecrane.simulation import run_case
    from telecrane.sweep import build_tasks, load_spec, run_sweep

    spec = dataclasses.replace(load_spec("paper_robustness"), draws=args.draws)
    tasks = build_tasks(spec)
    rows = []

    # --- serial-warm: one warm-up per controller, then one run at a time
    t0 = time.perf_counter()
    for t in tasks[: len(spec.controllers)]:
        run_case(t.config, t.seed)
    warmup = time.perf_counter() - t0
    some = tasks[: 2 * args.serial_draws]
    t0 = time.perf_counter()
    n_fail = 0
    for t in some:
        n_fail += run_case(t.config, t.seed)["status"] != "ok"
    wall = time.perf_counter() - t0
    rows.append(("serial-warm", len(some), wall, n_fail, math.nan))

    # --- fresh-process: a new interpreter per run (numba's on-disk cache is warm)
    fresh = [_fresh_process_run(t.config, t.seed) for t in tasks[: args.fresh_runs]]
    rows.append(("fresh-process", len(fresh), sum(fresh), 0, math.nan))

    # --- the sweep on the local process pool
    for cs in [int(c) for c in args.chunk_sizes.split(",")]:
        with tempfile.TemporaryDirectory() as tmp:
            stamps: list[float] = []
            t0 = time.perf_counter()
            res = run_sweep(
                spec,
                tmp,
                executor="process",
                workers=args.workers,
                chunk_size=cs,
                reports=False,
                on_record=lambda r, st=stamps: st.append(time.perf_counter()),
            )
            wall = time.perf_counter() - t0
        rows.append(
            (
                f"sweep pool w={args.workers} chunk={cs}",
                res.n_run,
                wall,
                res.n_failed,
                _steady(stamps),
            )
        )

    if args.dask:
        from distributed import Client, LocalCluster

        with tempfile.TemporaryDirectory() as tmp:
            stamps = []
            t0 = time.perf_counter()
            with (
                LocalCluster(
                    n_workers=args.workers, threads_per_worker=1, dashboard_address=None
                ) as cluster,
                Client(cluster) as client,
            ):
                res = run_sweep(
                    spec,
                    tmp,
                    scheduler=client,
                    reports=False,
                    on_record=lambda r: stamps.append(time.perf_counter()),
                )
            wall = time.perf_counter() - t0
        rows.append(
            (f"dask LocalCluster w={args.workers}", res.n_run, wall, res.n_failed, _steady(stamps))
        )

    base_rate = rows[0][1] / rows[0][2]
    fresh_rate = rows[1][1] / rows[1][2]
    print(
        f"\nworkload: paper_robustness, {args.draws} draws x {len(spec.controllers)} "
        f"controllers, t_end = 45 s, Ts = 1 ms; machine: {os.cpu_count()} cores "
        f"(load average {os.getloadavg()[0]:.2f} at the end)"
    )
    print(
        "warm-up (first run of each controller in this process, compile/cache load): "
        f"{warmup:.2f} s"
    )
    head = (
        f"{'mode':34s} {'runs':>5s} {'wall [s]':>9s} {'runs/s':>8s} {'x serial':>9s} "
        f"{'x fresh':>8s} {'1000 draws [min]':>17s} {'failed':>6s} {'steady runs/s':>14s}"
    )
    print(head)
    print("-" * len(head))
    for name, n, wall, fail, steady in rows:
        rate = n / wall
        t1000 = 1000 * len(spec.controllers) / rate / 60
        print(
            f"{name:34s} {n:5d} {wall:9.2f} {rate:8.3f} {rate / base_rate:9.2f} "
            f"{rate / fresh_rate:8.2f} {t1000:17.1f} {fail:6d} {steady:14.3f}"
        )
    print(
        "runs/s = runs / wall (the sweep rows include pool start-up and each worker's warm-up); "
        "steady = rate between the 10th and the last finished run; 1000 draws: extrapolated "
        "from runs/s unless --draws 1000."
    )
    return 0


def _steady(stamps: list[float], skip: int = 10) -> float:
    """Throughput after start-up: runs finished between the ``skip``-th and the last record."""
    if len(stamps) <= skip + 1:
        return math.nan
    return (len(stamps) - 1 - skip) / (stamps[-1] - stamps[skip])


if __name__ == "__main__":
    raise SystemExit(main())
