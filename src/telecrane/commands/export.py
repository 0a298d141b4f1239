"""``telecrane export``: take the control laws (and, later, the crane) out of Python.

Targets (sub-subcommands)::

    telecrane export c --controller nfoc --alpha 0.9 [SCENARIO.toml] --out DIR

``c`` writes the scenario's control law as portable C99 (``telecrane_<name>.h/.c``, the shared
sources, an example ``main.c`` and a ``Makefile``; see :mod:`telecrane.export.c_controller`).
The scenario is resolved exactly as by ``telecrane simulate`` (the same helper): a scenario file,
or the paper's scenario with ``--controller``, ``--alpha`` and ``--disturbance``; ``--t-end`` and
``--ts`` override the horizon (the fast-history tables are built for it) and the period.

Adding a target: write ``_register_<target>(targets)`` that adds its parser to ``targets`` with
``func=<its run>``, and list it in :data:`TARGETS`. The FMU export (``telecrane export fmu``,
issue 12 part 2) plugs in here as ``_register_fmu``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from telecrane.commands.simulate import add_case_options


def _register_c(targets: argparse._SubParsersAction) -> None:
    p = targets.add_parser(
        "c",
        help="write a control law as embeddable C99 (header, source, example, Makefile)",
        description=(
            "Write the scenario's control law as portable C99 into --out DIR: "
            "telecrane_<name>.h/.c with the gains and fast-history tables baked in, the shared "
            "sources (crane model, fractional streams), an example main.c and a Makefile. "
            "Exit status 0: written, 2: usage or configuration error."
        ),
    )
    p.add_argument(
        "scenario",
        nargs="?",
        default=None,
        metavar="SCENARIO.toml",
        help="a scenario file (telecrane.config.load_scenario); omit to use the paper's",
    )
    add_case_options(p, " (baked into the foc oracle only)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--t-end", dest="t_end", type=float, default=None, help="horizon [s] the tables cover (45)"
    )
    p.add_argument("--ts", dest="Ts", type=float, default=None, help="controller period [s] (1e-3)")
    p.add_argument("--force", action="store_true", help="overwrite files in a non-empty DIR")
    p.set_defaults(func=run_c)


def _register_fmu(targets: argparse._SubParsersAction) -> None:
    from telecrane.export.fmu_cli import register as register_fmu

    register_fmu(targets)


#: Registration functions of the export targets, in the order ``--help`` lists them.
TARGETS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (_register_c, _register_fmu)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export",
        help="export a control law as C (telecrane export c ...)",
        description="Export telecrane's control laws out of Python. Targets: c, fmu.",
    )
    targets = p.add_subparsers(dest="target", metavar="TARGET")
    for reg in TARGETS:
        reg(targets)

    def _no_target(args: argparse.Namespace) -> int:
        p.print_help()
        return 2

    p.set_defaults(func=_no_target)


def _scenario(args: argparse.Namespace):
    """The scenario, resolved by ``telecrane simulate``'s own helper (one grammar)."""
    from telecrane.commands import simulate as sim

    parser = argparse.ArgumentParser(add_help=False)
    sim.register(parser.add_subparsers())
    ns = parser.parse_args(["simulate", "--out", str(args.out)])  # every simulate default
    for key in ("scenario", "controller", "alpha", "disturbance", "t_end", "Ts"):
        setattr(ns, key, getattr(args, key))
    return sim._build_scenario(ns)


def run_c(args: argparse.Namespace) -> int:
    """``telecrane export c``: resolve the scenario, check --out, write the C sources."""
    from telecrane.commands.simulate import _prepare_out
    from telecrane.export.c_controller import c_name, generate

    scn = _scenario(args)
    out = Path(args.out)
    _prepare_out(out, args.force)
    files = generate(scn, out)
    cname = c_name(scn.controller.name)
    print(f"telecrane export c: {scn.name}: wrote {len(files)} files to {out}")
    print(f"  {', '.join(f.name for f in files)}")
    print(f"  build and run the example: make -C {out} && {out / f'telecrane_{cname}_demo'}")
    return 0
