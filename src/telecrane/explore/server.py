"""Serving the explorer: a Bokeh server on 127.0.0.1 with the page at ``/``."""

from __future__ import annotations

import sys
import threading
from typing import Any

__all__ = ["DEFAULT_PORT", "make_server", "serve", "warm_up"]

#: Port of ``telecrane explore`` unless ``--port`` says otherwise.
DEFAULT_PORT = 8765


def warm_up() -> None:
    """Load (or compile) the compiled loops of the default controllers with a 0.05 s run.

    Run in a background thread at start, so that the first page does not wait for numba.
    """
    from telecrane.explore.compute import run_pair
    from telecrane.explore.settings import default_setting

    setting = default_setting()
    setting["t_end"] = 0.05
    run_pair(setting)


def make_server(port: int = DEFAULT_PORT, address: str = "127.0.0.1") -> Any:
    """A started-later :class:`bokeh.server.server.Server` with the explorer at ``/``.

    Only ``127.0.0.1`` and ``localhost`` on ``port`` may open its websocket.
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server

    from telecrane.explore.app import app

    origins = [f"127.0.0.1:{port}", f"localhost:{port}"]
    return Server(
        {"/": Application(FunctionHandler(app))},
        port=port,
        address=address,
        allow_websocket_origin=origins,
        num_procs=1,
    )


def serve(port: int = DEFAULT_PORT, open_browser: bool = True, warm: bool = True) -> None:
    """Serve the explorer on ``http://127.0.0.1:port/`` until interrupted (Ctrl-C).

    Raises
    ------
    OSError
        If the port cannot be bound (in use, or not permitted).
    """
    server = make_server(port)
    server.start()
    url = f"http://127.0.0.1:{port}/"
    print(f"telecrane explore: serving {url} (Ctrl-C stops it)", flush=True)
    if warm:
        threading.Thread(target=warm_up, name="telecrane-explore-warm", daemon=True).start()
    if open_browser:
        server.io_loop.add_callback(server.show, "/")
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        print("telecrane explore: stopped", file=sys.stderr)
    finally:
        server.stop()
