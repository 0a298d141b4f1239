"""``telecrane explore``: an interactive explorer of the closed loop in the browser.

A Bokeh server application (optional extra ``explore``: ``pip install 'telecrane[explore]'``).
Two controllers (A and B) run side by side on one scenario; every control reruns both with the
compiled engine and redraws the five outputs with their targets, the three forces, the
estimates Lhat, the metrics table and the crane drawings at the time slider's time. The URL
carries the setting; each side's scenario downloads as a resolved TOML file that
``telecrane simulate FILE`` reruns to the same numbers.

Modules: :mod:`~telecrane.explore.settings` (the controls, the URL, setting -> scenario; no
Bokeh), :mod:`~telecrane.explore.compute` (one run -> plotted series, metrics, poses; the
latest-only runner; no Bokeh), :mod:`~telecrane.explore.app` (the page),
:mod:`~telecrane.explore.crane_view` (the crane drawings), :mod:`~telecrane.explore.server`.
Only the last two, ``app`` and :mod:`~telecrane.explore.jupyter` import Bokeh. In a Jupyter
notebook cell, :func:`notebook` shows the same application in the cell's output (a Bokeh
server in the kernel)::

    from telecrane.explore import notebook
    notebook()  # notebook_url="host:port" when the notebook is not at localhost:8888
"""

from __future__ import annotations

from typing import Any

__all__ = ["INSTALL_HINT", "app", "notebook", "serve"]

#: One line for a missing extra.
INSTALL_HINT = "the explorer needs Bokeh: pip install 'telecrane[explore]' (or pip install bokeh)"


def app(doc: Any) -> None:
    """Fill a Bokeh document with the explorer (see :func:`telecrane.explore.app.app`)."""
    from telecrane.explore.app import app as _app

    _app(doc)


def notebook(
    notebook_url: str = "localhost:8888",
    port: int = 0,
    *,
    address: str = "127.0.0.1",
    inline: bool = True,
) -> None:
    """Show the explorer in this Jupyter cell (:func:`telecrane.explore.jupyter.notebook`)."""
    from telecrane.explore.jupyter import notebook as _notebook

    _notebook(notebook_url, port, address=address, inline=inline)


def serve(port: int = 8765, open_browser: bool = True, warm: bool = True) -> None:
    """Serve the explorer on 127.0.0.1 (see :func:`telecrane.explore.server.serve`)."""
    from telecrane.explore.server import serve as _serve

    _serve(port=port, open_browser=open_browser, warm=warm)
