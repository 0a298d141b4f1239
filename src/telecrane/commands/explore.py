"""``telecrane explore``: the interactive explorer in the browser (a local Bokeh server).

Examples::

    telecrane explore                 # http://127.0.0.1:8765/, opens the browser
    telecrane explore --port 9000 --no-browser

Needs the optional extra ``explore`` (Bokeh); without it the command prints one line with the
install hint and exits with status 2. Ctrl-C stops the server (status 0).
"""

from __future__ import annotations

import argparse
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "explore",
        help="interactive explorer in the browser: two controllers, live plots, crane drawing",
        description=(
            "Serve the interactive explorer on http://127.0.0.1:PORT/ (a Bokeh server): "
            "choose two controllers and the scenario (wind, faults, mismatch, Ts, noise); "
            "every change reruns both and redraws the outputs, forces, Lhat, metrics and the "
            "crane. Needs the extra: pip install 'telecrane[explore]'."
        ),
    )
    p.add_argument("--port", type=int, default=8765, help="TCP port on 127.0.0.1 (8765)")
    p.add_argument(
        "--no-browser", dest="browser", action="store_false", help="do not open a browser tab"
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    prefix = "telecrane explore: error:"
    if not 1 <= args.port <= 65535:
        print(f"{prefix} --port: expected 1 <= port <= 65535, got {args.port}", file=sys.stderr)
        return 2
    try:
        import bokeh  # noqa: F401
    except ImportError:
        from telecrane.explore import INSTALL_HINT

        print(f"{prefix} {INSTALL_HINT}", file=sys.stderr)
        return 2
    from telecrane.explore import serve

    try:
        serve(port=args.port, open_browser=args.browser)
    except OSError as exc:
        print(
            f"{prefix} cannot serve on 127.0.0.1:{args.port} ({exc.strerror or exc}); "
            "choose another port with --port",
            file=sys.stderr,
        )
        return 2
    return 0
