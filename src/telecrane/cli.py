"""The ``telecrane`` command line.

Each subcommand lives in its own module under :mod:`telecrane.commands` and provides two
functions: ``register(subparsers)``, which adds its parser (with ``func=run`` as default), and
``run(args) -> int``, which does the work and returns the exit status. Heavy imports belong
inside ``run`` so that ``telecrane --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from telecrane import __version__

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS = ("simulate", "reproduce", "sweep", "tune")


class CLIError(ValueError):
    """A command-line usage error; its message is printed without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="telecrane",
        description="Telescopic boom crane simulation and neural fractional-order control.",
    )
    parser.add_argument("--version", action="version", version=f"telecrane {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"telecrane.commands.{name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except (CLIError, ValueError, FileExistsError, FileNotFoundError) as exc:
        # Configuration and usage errors carry messages written for the user: print them
        # plainly. Anything else is a bug and keeps its traceback.
        print(f"telecrane {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
