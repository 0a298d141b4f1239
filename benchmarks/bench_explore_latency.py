"""Latency of the explorer: a released slider -> redrawn plots, in a real browser (on demand).

    python benchmarks/bench_explore_latency.py [--repeat 5] [--screenshot docs/figures/explorer.png]

Starts ``telecrane explore`` on a free port, opens the default page (45 s run, A = NFOC
alpha 0.9, B = SMC, wind and faults) in headless Debian Chromium (Playwright,
``/usr/bin/chromium``), then drags the payload-mass slider ``--repeat`` times (alternately
right and left) and measures, in the page's clock, from the ``mouseup`` to the animation frame
after the redraw (:mod:`telecrane.explore.browser`).

Baseline measured in the same run and process tree: :func:`telecrane.explore.compute.run_pair`
of the same settings in this process (the two simulations, decimation, metrics and TOML, with
no server, websocket or browser). The ratio latency / baseline is the page's overhead.
Target (issue 13): latency <= 1 s for the 45 s run on 2 cores. The machine's load average is
printed beside the numbers, since the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path


def _measure(page, repeat: int) -> tuple[list[float], list[float]]:
    from telecrane.explore.browser import drag_slider, run_count, wait_for_runs

    latencies, values = [], []
    for i in range(repeat):
        n = run_count(page)
        released = drag_slider(page, "unc_mp", 40.0 if i % 2 == 0 else -40.0)
        drawn = wait_for_runs(page, n + 1, 120.0)
        latencies.append((drawn - released) / 1000.0)
        values.append(page.evaluate("() => Bokeh.documents[0].get_model_by_name('unc_mp').value"))
    return latencies, values


def _screenshot(page, path: Path) -> None:
    page.evaluate("() => { Bokeh.documents[0].get_model_by_name('time_slider').value = 22.0; }")
    page.wait_for_timeout(1500)
    path.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(path), full_page=True)
    print(f"screenshot: {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="slider releases to time (5)")
    ap.add_argument("--screenshot", type=Path, default=None, help="write a full-page PNG here")
    args = ap.parse_args()

    from playwright.sync_api import sync_playwright

    from telecrane.explore.browser import ExplorerProcess, launch_chromium, wait_for_runs
    from telecrane.explore.compute import run_pair
    from telecrane.explore.settings import default_setting, update_value

    with ExplorerProcess(start_timeout=120.0) as server, sync_playwright() as pw:
        with launch_chromium(pw) as browser:
            page = browser.new_page(viewport={"width": 1600, "height": 1500})
            t0 = time.perf_counter()
            page.goto(server.url)
            wait_for_runs(page, 1, 600.0)
            first = time.perf_counter() - t0
            _measure(page, 1)  # one untimed release: the first new payload
            page.evaluate("() => 0")
            latencies, values = _measure(page, args.repeat)
            if args.screenshot is not None:
                page.goto(server.url)
                wait_for_runs(page, 1, 120.0)
                _screenshot(page, args.screenshot)
    load = os.getloadavg()
    # baseline: the same two runs in this process (warm-up first: numba cache load)
    setting = default_setting()
    run_pair(setting)
    base = []
    for v in values:
        update_value(setting, "unc.mp", v)
        t0 = time.perf_counter()
        run_pair(setting)
        base.append(time.perf_counter() - t0)
    lat, ref = statistics.median(latencies), statistics.median(base)
    print(f"first page (server start, compile or cache load, first run): {first:.2f} s")
    print(f"latency released slider -> redrawn plots, {args.repeat} releases: median {lat:.3f} s,")
    print(f"  best {min(latencies):.3f} s, worst {max(latencies):.3f} s (target <= 1 s)")
    print(
        f"baseline run_pair in-process: median {ref:.3f} s; ratio latency/baseline {lat / ref:.2f}"
    )
    print(f"load average during the run: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


if __name__ == "__main__":
    main()
