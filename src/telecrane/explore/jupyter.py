"""The explorer inside Jupyter: the same Bokeh application, served from the notebook's kernel.

:func:`notebook` starts a Bokeh server in the running kernel (on its event loop, next to the
notebook's code) with :func:`telecrane.explore.app.app` at ``/`` and publishes the output that
embeds the page in the cell: BokehJS (inline by default, so it works without a network) and
the script that loads the application from that server. The browser then talks to the kernel's
server over a websocket, exactly as with ``telecrane explore``: the same widgets, worker
threads, debounce and latest-only runs. ``tests/explore/test_explore_notebook.py`` runs it in
a live kernel (``jupyter_client``) and loads the published output in Chromium.
"""

from __future__ import annotations

__all__ = ["notebook"]

#: Where Jupyter serves its pages unless told otherwise (Bokeh's default too).
DEFAULT_NOTEBOOK_URL = "localhost:8888"


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def notebook(
    notebook_url: str = DEFAULT_NOTEBOOK_URL,
    port: int = 0,
    *,
    address: str = "127.0.0.1",
    inline: bool = True,
) -> None:
    """Show the explorer in the output of the current Jupyter cell.

    Parameters
    ----------
    notebook_url : str
        ``host:port`` (or a URL) of the page that shows the notebook: its origin is the one
        the kernel's server admits for the page's websocket, and its host the one the page
        loads the application from (Bokeh's ``show(app, notebook_url=...)``). Behind a
        JupyterHub, Bokeh reads ``$JUPYTER_BOKEH_EXTERNAL_URL`` instead.
    port : int
        Port of the server in the kernel; 0 (default) picks a free one.
    address : str
        Address the server listens on: 127.0.0.1 (default), as ``telecrane explore``; pass
        the kernel host's address when the browser runs on another machine.
    inline : bool
        True (default): BokehJS travels inside the notebook (about 4 MB; no network needed).
        False: the notebook loads it from Bokeh's CDN.

    Raises
    ------
    RuntimeError
        Outside a Jupyter kernel (plain Python or a terminal IPython): there is no cell to
        show the page in; run ``telecrane explore`` there instead.
    ImportError
        Without Bokeh (the ``explore`` extra).
    """
    if not _in_kernel():
        raise RuntimeError(
            "telecrane.explore.notebook: expected to run in a Jupyter kernel (a notebook "
            "cell), got none; outside Jupyter run `telecrane explore` and open its URL"
        )
    from bokeh.io import output_notebook, show
    from bokeh.resources import CDN, INLINE

    from telecrane.explore.app import app

    output_notebook(resources=INLINE if inline else CDN, hide_banner=True)
    show(app, notebook_url=notebook_url, port=port, address=address)
