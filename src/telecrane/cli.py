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
COMMANDS = (
    "simulate",
    "reproduce",
    "sweep",
    "tune",
    "explore",
    "compare",
    "animate",
    "export",
    "completion",
)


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
    return _run(args)


def _run(args: argparse.Namespace) -> int:
    """Call the command; map every user, OS and interrupt error to one line and its status.

    Exit statuses are those of :mod:`telecrane.exit_codes`: 0 ok, 1 diverged (a command's own
    result), 2 bad input or an OS error, 3 a bug of telecrane (traceback kept), 130 Ctrl-C.
    """
    from telecrane import exit_codes
    from telecrane.outdir import os_error_line

    prefix = f"telecrane {args.command}"
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(
            f"{prefix}: interrupted (Ctrl-C); results completed so far are kept, partial "
            "ones were discarded",
            file=sys.stderr,
        )
        return exit_codes.INTERRUPTED
    except UnicodeDecodeError as exc:
        # UnicodeDecodeError is a ValueError without a file name: say what it means.
        print(
            f"{prefix}: error: a file is not UTF-8 text ({exc}); save it as UTF-8",
            file=sys.stderr,
        )
        return exit_codes.USAGE
    except (CLIError, ValueError) as exc:
        # Configuration and usage errors carry messages written for the user.
        print(f"{prefix}: error: {exc}", file=sys.stderr)
        return exit_codes.USAGE
    except OSError as exc:
        # FileNotFoundError, PermissionError, NotADirectoryError, disk full, ...: messages
        # built by telecrane (no errno) are printed as they are, system ones with the path.
        text = str(exc) if exc.errno is None else os_error_line(exc)
        print(f"{prefix}: error: {text}", file=sys.stderr)
        return exit_codes.USAGE
    except MemoryError:
        print(
            f"{prefix}: error: out of memory; shorten the run (--t-end), store fewer samples, "
            "or use fewer parallel workers",
            file=sys.stderr,
        )
        return exit_codes.USAGE
    except Exception:
        # A bug of telecrane: keep the traceback, but never exit 1 (that means "diverged").
        import traceback

        traceback.print_exc()
        print(
            f"{prefix}: internal error (a bug of telecrane), please report it with the "
            "traceback above",
            file=sys.stderr,
        )
        return exit_codes.INTERNAL


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
