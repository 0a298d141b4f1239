"""Rendering time of ``telecrane animate``: the 45 s paper run at 25 fps (1,126 frames).

Run on demand (not part of the test suite)::

    python benchmarks/bench_animate.py [--run DIR] [--fps 25] [--format gif|mp4] [--naive 40]

Without ``--run`` it simulates the paper's NFOC run (alpha = 0.9, wind + faults) into a
temporary folder first (not timed). It then times :func:`telecrane.animation.animate` end to
end (sampling, the static background, every frame, the GIF/MP4 encoding) and prints the wall
time and this process's CPU time (on a shared machine the CPU time is the steadier number).
The baseline, measured in the same run, is the naive way: a full ``canvas.draw()`` of the same
figure for each of ``--naive`` frames (the shapes moved, without the texts and traces, so it
is a lower bound of a naive renderer), extrapolated to all frames and encoding excluded; the
ratio is the gain of blitting plus Pillow overlays. Target (issue 13): 45 s at 25 fps in <= 30 s.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _simulated_run(folder: Path) -> Path:
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    res = simulate(paper_scenario(controller="nfoc", alpha=0.9, disturbance="wind+faults"))
    return res.save(folder / "nfoc-a0.9-wf")


def _naive_seconds(run_dir: Path, fps: float, n: int) -> tuple[float, int]:
    """Seconds per frame of a full redraw of the same scene (no blitting), and frames total."""
    from telecrane.animation import frame_times, load_run, sample_run
    from telecrane.animation.scene import Scene

    res = load_run(run_dir)
    times = frame_times(float(res.t[0]), float(res.t[-1]), fps, 1.0)
    xs, us = sample_run(res, times)
    scene = Scene([res], ["naive"], times, [xs], [us])
    for a in scene.animated:
        a.set_animated(False)  # drawn by canvas.draw() like any artist
    step = max(1, len(times) // n)
    idx = list(range(0, len(times), step))[:n]
    t0 = time.perf_counter()
    for i in idx:
        t = float(times[i])
        for panel in scene.panels:
            panel.update(i, t, xs[i], us[i], scene.size[1])
        scene.canvas.draw()
        scene.canvas.buffer_rgba()
    per = (time.perf_counter() - t0) / len(idx)
    scene.close()
    return per, len(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run", type=Path, default=None, help="a saved run folder (default: simulate)")
    ap.add_argument("--fps", type=float, default=25.0)
    ap.add_argument("--format", choices=("gif", "mp4"), default="gif")
    ap.add_argument("--naive", type=int, default=40, help="frames of the full-redraw baseline")
    args = ap.parse_args()

    from telecrane.animation import AnimationOptions, animate

    with tempfile.TemporaryDirectory() as tmp:
        tmpd = Path(tmp)
        run_dir = args.run if args.run is not None else _simulated_run(tmpd)
        out = tmpd / f"bench.{args.format}"
        kids0 = _children_cpu()
        cpu0, wall0 = time.process_time(), time.perf_counter()
        summary = animate(run_dir, out, AnimationOptions(fps=args.fps))
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
        kids = _children_cpu() - kids0
        size_mb = out.stat().st_size / 1e6
        naive, n_all = _naive_seconds(run_dir, args.fps, args.naive)
    w, h = summary.size
    print(f"animate: {summary.n_frames} frames of {w} x {h} px, {args.format}, {size_mb:.1f} MB")
    print(
        f"  wall {wall:.1f} s, CPU {cpu:.1f} s + {kids:.1f} s in child processes (ffmpeg) "
        f"({1e3 * wall / summary.n_frames:.1f} ms/frame wall)"
    )
    print(
        f"  baseline (full redraw per frame, {args.naive} frames): {1e3 * naive:.1f} ms/frame, "
        f"{naive * n_all:.1f} s extrapolated; ratio {naive * n_all / wall:.1f}x"
    )
    print(f"  target <= 30 s: {'met' if wall <= 30.0 else 'NOT met'} (wall)")


if __name__ == "__main__":
    main()
