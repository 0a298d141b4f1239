"""Dask start-up: LocalCluster start, and the first simulation on each worker (warm or cold cache).

    python benchmarks/bench_dask_startup.py            # warm and cold numba caches
    python benchmarks/bench_dask_startup.py --warm-only

For each cache state it times (1) ``LocalCluster(n_workers=2, processes=True)`` plus its
``Client`` until the workers are up, (2) the first ``run_case`` on each worker (imports, numba
cache load or compilation, the run), (3) a second call of the same case (the run alone, the
baseline of the same session). "cold" gives the workers empty ``NUMBA_CACHE_DIR`` and
``TELECRANE_CACHE_DIR`` folders, so every kernel compiles as on a fresh machine. The case is
the paper scenario (NFOC alpha = 0.95, wind + faults) cut to a 1 s horizon, so the run itself
is short and the first call measures the start-up. Needs ``telecrane[dask]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time


def _case() -> dict:
    import dataclasses

    from telecrane.scenario import paper_scenario

    scn = paper_scenario(controller="nfoc", alpha=0.95, disturbance="wind+faults")
    return dataclasses.replace(scn, t_end=1.0).to_dict()


def measure(cold: bool) -> dict[str, float]:
    from dask.distributed import Client, LocalCluster

    from telecrane.simulation import run_case

    env = {}
    tmp = None
    if cold:
        tmp = tempfile.TemporaryDirectory()
        env = {"NUMBA_CACHE_DIR": f"{tmp.name}/numba", "TELECRANE_CACHE_DIR": f"{tmp.name}/loops"}
    case = _case()
    t0 = time.perf_counter()
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, env=env, dashboard_address=None
    )
    client = Client(cluster)
    client.wait_for_workers(2)
    t_cluster = time.perf_counter() - t0
    workers = list(client.scheduler_info()["workers"])
    out = {"cluster start [s]": t_cluster}
    for label in ("first call", "second call"):
        t0 = time.perf_counter()
        futs = [client.submit(run_case, case, 0, workers=[w], pure=False) for w in workers]
        res = client.gather(futs)
        out[f"{label}, wall over both workers [s]"] = time.perf_counter() - t0
        out[f"{label}, max in-worker simulate [s]"] = max(r["wall_time"] for r in res)
        assert all(r["status"] == "ok" for r in res), res
    client.close()
    cluster.close()
    if tmp is not None:
        tmp.cleanup()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--warm-only", action="store_true", help="skip the cold-cache cluster")
    args = ap.parse_args()
    states = ["warm"] if args.warm_only else ["warm", "cold"]
    measure(False)  # fill the caches of this user first, so "warm" is warm
    for state in states:
        print(f"--- {state} cache")
        for k, v in measure(state == "cold").items():
            print(f"{k:45s} {v:8.2f}")


if __name__ == "__main__":
    main()
