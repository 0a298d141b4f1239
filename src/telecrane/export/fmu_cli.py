"""``telecrane export fmu``: the parser and the action of the FMU subcommand.

Examples::

    telecrane export fmu --what plant --out crane.fmu
    telecrane export fmu --what controller --controller nfoc --alpha 0.9 --out nfoc.fmu
    telecrane export fmu --what closed-loop my_scenario.toml --out loop.fmu
    telecrane export fmu --what plant --fmi-version 3 --out crane3.fmu

:func:`register` adds ``fmu`` to the subparsers of ``telecrane export``
(:mod:`telecrane.commands.export`); heavy imports happen in :func:`run`. The scenario is
resolved as by ``telecrane export c`` and ``telecrane simulate`` (the same helper). Exit status
0 when the FMU is written, 2 for a usage or configuration error (one line, no traceback).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from telecrane.commands.simulate import add_case_options

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fmu`` subcommand (with ``func=run``) to the ``export`` subparsers."""
    p = subparsers.add_parser(
        "fmu",
        help="write an FMI 2.0 or 3.0 co-simulation FMU of the plant, a controller or the loop",
        description=(
            "Write an FMI 2.0 (or, with --fmi-version 3, FMI 3.0) co-simulation FMU (sources "
            "inside and a binary for this platform) of the crane plant, of a controller or of "
            "the closed loop, with start values from SCENARIO.toml or the paper's scenario. "
            "Exit status 0: written, 2: usage or configuration error."
        ),
    )
    p.add_argument(
        "scenario",
        nargs="?",
        default=None,
        metavar="SCENARIO.toml",
        help="a scenario file or shipped name (telecrane.config.load_scenario); omit for the "
        "paper's",
    )
    p.add_argument(
        "--what",
        required=True,
        help="plant (inputs Mh, Fl, Fe), controller (inputs the ten states) or closed-loop",
    )
    p.add_argument("--out", required=True, metavar="FILE.fmu", help="the FMU to write")
    add_case_options(p)
    p.add_argument(
        "--t-end",
        dest="t_end",
        type=float,
        default=None,
        help="horizon [s] of the law's tables (45)",
    )
    p.add_argument("--ts", dest="Ts", type=float, default=None, help="controller period [s] (1e-3)")
    p.add_argument(
        "--fmi-version",
        dest="fmi_version",
        default="2",
        metavar="{2,3}",
        help="FMI 2.0 (default) or FMI 3.0 co-simulation",
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing FILE.fmu")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build the FMU that ``args`` describe; print one line naming it."""
    from telecrane.commands.export import _scenario
    from telecrane.errors import ConfigError
    from telecrane.export.build import CCompilerError
    from telecrane.export.fmu import KINDS, build_fmu

    if args.what not in KINDS:
        raise ConfigError(f"--what: expected one of {', '.join(KINDS)}, got {args.what!r}.")
    if args.fmi_version not in ("2", "3"):
        raise ConfigError(f"--fmi-version: expected 2 or 3, got {args.fmi_version!r}.")
    version = int(args.fmi_version)
    out = Path(args.out)
    if out.suffix != ".fmu":
        raise ConfigError(f"--out: expected a file name ending in .fmu, got {args.out!r}.")
    if out.exists() and not args.force:
        raise FileExistsError(f"--out: {args.out} exists; pass --force to overwrite it.")
    if not out.parent.is_dir():
        raise ConfigError(f"--out: the folder {str(out.parent)!r} does not exist; create it.")
    scn = _scenario(args)
    try:
        path = build_fmu(scn, args.what, out, fmi_version=version)
    except CCompilerError as exc:
        first = str(exc).splitlines()[0]
        raise ConfigError(f"cannot build the FMU binary: {first}") from exc
    print(f"wrote {path} ({args.what} FMU of scenario {scn.name!r}, FMI {version}.0 co-simulation)")
    return 0
