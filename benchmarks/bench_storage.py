"""Sizes and write/read times of a result's storage formats (run on demand).

    python benchmarks/bench_storage.py            # the paper's 45 s run at Ts = 1 ms

Simulates NFOC alpha = 0.9 with wind and faults (45,001 samples) once, then saves it as Parquet
(zstd, the default), CSV (17 digits, ``--csv``) and NetCDF (``formats=("netcdf", ...)``, if
xarray is installed), each three times, and loads it back; prints the file sizes, the best
times and the ratios against the CSV baseline measured in the same run
(``docs/simulation.md`` quotes them).
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from telecrane.results import FORMATS, SimulationResult
from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate


def _best(fn, repeat: int = 3) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    res = simulate(paper_scenario("nfoc", alpha=0.9, disturbance="wind+faults"))
    print(f"run: {res.n} samples, loop {res.wall_time:.3f} s")
    root = Path(tempfile.mkdtemp(prefix="bench-storage-"))
    try:
        rows = []
        formats = [("csv",), ("parquet",)]
        try:
            import xarray  # noqa: F401

            formats.append(("parquet", "netcdf"))
        except ImportError:
            print("xarray absent: NetCDF skipped (pip install 'telecrane[netcdf]')")
        for fmts in formats:
            d = root / "-".join(fmts)
            write = _best(lambda d=d, fmts=fmts: res.save(d, formats=fmts))
            read = _best(lambda d=d: SimulationResult.load(d))
            size = (d / FORMATS[fmts[-1]]).stat().st_size
            rows.append((fmts[-1], size, write, read))
        base = rows[0]
        print(f"{'format':8} {'size':>10} {'x CSV':>7} {'save':>8} {'x CSV':>7} {'load':>8}")
        for name, size, write, read in rows:
            print(
                f"{name:8} {size / 1e6:8.2f} MB {size / base[1]:7.2f} {write:7.3f}s "
                f"{write / base[2]:7.2f} {read:7.3f}s"
            )
        print("(the netcdf row's save time includes its Parquet file)")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
