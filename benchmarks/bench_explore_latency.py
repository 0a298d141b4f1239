"""Latency of the explorer: a released slider -> redrawn plots, in a real browser (on demand).

    python benchmarks/bench_explore_latency.py [--repeat 5] [--slider unc_mp] [--dx 40]
        [--screenshot docs/figures/explorer.png]

Starts ``telecrane explore`` on a free port, opens the default page (45 s run, A = NFOC
alpha 0.9, B = SMC, wind and faults) in headless Debian Chromium (Playwright,
``/usr/bin/chromium``), then drags the payload-mass slider ``--repeat`` times (alternately
40 px right and left: +35 % and 0 %) and measures, in the page's clock, from the ``mouseup``
to the end of the last plot paint of the redraw (:func:`telecrane.explore.browser.
measure_releases`); each side's server run time is printed beside it.

Baseline measured in the same run and process tree: :func:`telecrane.explore.compute.run_pair`
of the same settings in this process (the two simulations, decimation, metrics and TOML, with
no server, websocket or browser). The difference latency - baseline is the page's overhead.
Target (issue 13): latency <= 1 s for the 45 s run on 2 cores. The machine's load average is
printed beside the numbers, since the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path


def _screenshot(page, path: Path) -> None:
    page.evaluate("() => { Bokeh.documents[0].get_model_by_name('time_slider').value = 22.0; }")
    page.wait_for_timeout(1500)
    path.parent.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(path), full_page=True)
    print(f"screenshot: {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="slider releases to time (5)")
    ap.add_argument("--slider", default="unc_mp", help="the slider's tag (unc_mp: payload)")
    ap.add_argument("--dx", type=float, default=40.0, help="drag distance [px] (40: +35 %%)")
    ap.add_argument("--screenshot", type=Path, default=None, help="write a full-page PNG here")
    args = ap.parse_args()

    from playwright.sync_api import sync_playwright

    from telecrane.explore.browser import (
        ExplorerProcess,
        launch_chromium,
        measure_releases,
        wait_for_runs,
    )
    from telecrane.explore.compute import run_pair
    from telecrane.explore.settings import default_setting, update_value

    load0 = os.getloadavg()
    with ExplorerProcess(start_timeout=120.0) as server, sync_playwright() as pw:
        with launch_chromium(pw) as browser:
            page = browser.new_page(viewport={"width": 1600, "height": 1500})
            t0 = time.perf_counter()
            page.goto(server.url)
            wait_for_runs(page, 1, 600.0)
            first = time.perf_counter() - t0
            measure_releases(page, args.slider, args.dx, 2)  # untimed: both values once
            rows = measure_releases(page, args.slider, args.dx, args.repeat)
            load1 = os.getloadavg()
            if args.screenshot is not None:
                page.goto(server.url)
                wait_for_runs(page, 1, 120.0)
                _screenshot(page, args.screenshot)
    # baseline: the same two runs in this process (the compute of the page, nothing else)
    setting = default_setting()
    run_pair(setting)
    base = []
    key = args.slider.replace("_", ".", 1)  # the tag of a setting key: "unc_mp" -> "unc.mp"
    for r in rows:
        update_value(setting, key, r["value"])
        t0 = time.perf_counter()
        run_pair(setting)
        base.append(time.perf_counter() - t0)
    lat = [r["latency"] for r in rows]
    med, ref = statistics.median(lat), statistics.median(base)
    print(f"first page (server start, compile or cache load, first run): {first:.2f} s")
    for r in rows:
        print(
            f"  {args.slider} = {r['value']:g}: latency {r['latency']:.3f} s "
            f"(server runs: A {r['seconds_a']:.3f} s, B {r['seconds_b']:.3f} s)"
        )
    print(f"latency released slider -> redrawn plots, {len(lat)} releases: median {med:.3f} s,")
    print(f"  best {min(lat):.3f} s, worst {max(lat):.3f} s (target <= 1 s)")
    print(f"baseline run_pair in-process: median {ref:.3f} s; latency - baseline {med - ref:.3f} s")
    print(f"load average (1, 5, 15 min) at start {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
          f"after the releases {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
