"""``telecrane animate RUN_DIR --out FILE.gif|.mp4``: a saved run as an animation.

Examples::

    telecrane simulate --alpha 0.9 --disturbance wind+faults --out runs/a09
    telecrane animate runs/a09 --out a09.gif
    telecrane animate runs/a09 --compare results/runs/smc-wf --out compare.mp4 --speed 2
    telecrane animate results/runs/nfoc-a0.9-wf --out short.gif --start 18 --end 34 --fps 10

RUN_DIR is a folder written by ``telecrane simulate --out`` or one of ``reproduce``'s
``runs/<id>/``. The side view is drawn to scale from the model's kinematics, with the target
pose as a dashed ghost, force arrows scaled to the actuator limits (or to the largest force shown
when the scenario sets none), the clock and the five outputs. ``.gif`` is written with Pillow;
``.mp4`` needs imageio-ffmpeg (``pip install 'telecrane[anim]'``). An existing FILE is refused
unless ``--force``. Exit status 0 when written, 2 for a usage error.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "animate",
        help="animate a saved run (crane to scale, forces, outputs) as a GIF or MP4",
        description=(
            "Render a saved run folder (telecrane simulate --out DIR, or reproduce's "
            "runs/<id>/) as an animation: the crane to scale with the target pose, force "
            "arrows, the clock and the five outputs. --compare RUN2 draws a second run "
            "beside it. FILE.gif uses Pillow; FILE.mp4 needs imageio-ffmpeg "
            "(pip install 'telecrane[anim]')."
        ),
    )
    p.add_argument("run_dir", metavar="RUN_DIR", help="a saved run folder")
    p.add_argument("--out", required=True, metavar="FILE", help="output file, .gif or .mp4")
    p.add_argument("--compare", metavar="RUN2", default=None, help="a second run, side by side")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second of video (25)")
    p.add_argument(
        "--speed", type=float, default=1.0, help="simulated seconds per video second (1)"
    )
    p.add_argument("--start", type=float, default=None, help="first time shown [s] (run start)")
    p.add_argument("--end", type=float, default=None, help="last time shown [s] (run end)")
    p.add_argument(
        "--scale", type=float, default=1.0, help="frame size factor in [0.3, 3] (1: 960 x 544)"
    )
    p.add_argument(
        "--draw",
        type=int,
        default=None,
        help="RUN_DIR is a sweep folder: re-simulate this draw (e.g. from worst_cases.csv)",
    )
    p.add_argument(
        "--controller", default=None, help="with --draw: the controller label of the sweep"
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing FILE")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from telecrane.animation import AnimationOptions, animate
    from telecrane.errors import ConfigError

    try:
        opts = AnimationOptions(
            fps=args.fps, speed=args.speed, start=args.start, end=args.end, scale=args.scale
        )
    except ConfigError as exc:  # name the options as the user typed them
        msg = str(exc).replace("AnimationOptions: ", "--start/--end: ")
        raise ConfigError(msg.replace("AnimationOptions.", "--")) from None
    out = Path(args.out)
    if out.exists() and not out.is_dir() and not args.force:
        raise FileExistsError(f"--out {out}: exists; choose another name or add --force.")
    runs: list = [args.run_dir]
    labels: list = [None]
    if args.draw is not None or args.controller is not None:
        runs[0], labels[0] = _sweep_run(args)
    if args.compare is not None:
        runs.append(args.compare)
        labels.append(None)
    summary = animate(runs, out, opts, labels=labels)  # reads folders first (clear errors)
    if not args.quiet:
        t0, t1 = summary.t_span
        w, h = summary.size
        print(
            f"wrote {summary.path} ({summary.n_frames} frames, {w} x {h} px, t = {t0:g} to "
            f"{t1:g} s at {opts.speed:g}x, {opts.fps:g} fps) in {summary.seconds:.1f} s"
        )
    return 0


def _sweep_run(args: argparse.Namespace):
    """(result, label) of ``--draw`` of the sweep folder RUN_DIR, re-simulated."""
    from telecrane.animation.sweep_case import sweep_case
    from telecrane.errors import ConfigError

    folder = Path(args.run_dir)
    if not (folder / "sweep.json").is_file():
        raise ConfigError(
            f"--draw/--controller: {folder} is not a sweep folder (no sweep.json); they pick a "
            "run of a sweep. Drop them to animate a run folder."
        )
    if args.draw is None:
        raise ConfigError("--controller: give --draw N as well (the draw to re-simulate).")
    case = sweep_case(folder, args.draw, args.controller)
    rec = case.record
    if not args.quiet:
        print(
            f"re-simulated {rec['run_id']} (seed {rec['seed']}): {case.result.status}; the "
            f"sweep recorded {rec.get('status', '?')}"
        )
    return case.result, case.label
