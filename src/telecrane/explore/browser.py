"""Driving the explorer from a real browser: the server process, Chromium and the page.

Shared by the browser tests (``tests/explore``) and the on-demand latency benchmark and
screenshot script (``benchmarks/bench_explore_latency.py``). Chromium is Debian's
(``/usr/bin/chromium``), driven by Playwright through ``executable_path`` (Playwright never
downloads a browser here), headless, with the network features a closed machine does not
have switched off (:data:`CHROMIUM_ARGS`).

The page is read through BokehJS (``Bokeh.documents[0].get_model_by_name(...)``): the named
models listed in :mod:`telecrane.explore.app`. ``run_counter`` grows by one in the same
combined document change that redraws the plots, so "the plots are redrawn" is "the counter
moved, then one animation frame passed".
"""

from __future__ import annotations

import contextlib
import os
import queue
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "CHROMIUM",
    "CHROMIUM_ARGS",
    "ExplorerProcess",
    "drag_slider",
    "free_port",
    "launch_chromium",
    "model_data",
    "model_text",
    "run_count",
    "wait_for_runs",
]

#: Debian's Chromium (``apt-get install chromium``).
CHROMIUM = Path("/usr/bin/chromium")
#: Flags of a headless Chromium on a machine without network or sandbox.
CHROMIUM_ARGS: tuple[str, ...] = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class ExplorerProcess:
    """``python -m telecrane explore --port P --no-browser`` as a child process.

    Use as a context manager: entering waits (at most ``start_timeout`` s) for the line that
    says the server is serving; leaving terminates the process (killing it after 10 s).
    ``log`` holds everything the process printed.
    """

    def __init__(self, port: int | None = None, start_timeout: float = 60.0) -> None:
        self.port = free_port() if port is None else port
        self.url = f"http://127.0.0.1:{self.port}/"
        self.start_timeout = start_timeout
        self.proc: subprocess.Popen | None = None
        self.log: list[str] = []
        self._lines: queue.Queue[str] = queue.Queue()

    def _read(self) -> None:
        assert self.proc is not None and self.proc.stdout is not None
        for line in self.proc.stdout:
            self.log.append(line)
            self._lines.put(line)

    def __enter__(self) -> ExplorerProcess:
        cmd = [sys.executable, "-m", "telecrane", "explore", "--port", str(self.port)]
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            [*cmd, "--no-browser"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True, env=env,
        )  # fmt: skip
        threading.Thread(target=self._read, daemon=True).start()
        deadline = time.monotonic() + self.start_timeout
        while time.monotonic() < deadline:
            try:
                line = self._lines.get(timeout=0.2)
            except queue.Empty:
                if self.proc.poll() is not None:
                    break
                continue
            if "serving http://" in line:
                return self
        self.__exit__(None, None, None)
        raise RuntimeError(
            f"telecrane explore did not start within {self.start_timeout:g} s; its output:\n"
            + "".join(self.log)
        )

    def __exit__(self, *exc: Any) -> None:
        if self.proc is None:
            return
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self.proc = None


@contextlib.contextmanager
def launch_chromium(playwright: Any) -> Iterator[Any]:
    """A headless Debian Chromium under Playwright (``playwright.chromium``); closed on exit."""
    browser = playwright.chromium.launch(
        executable_path=str(CHROMIUM), headless=True, args=list(CHROMIUM_ARGS)
    )
    try:
        yield browser
    finally:
        browser.close()


_MODEL = "Bokeh.documents.length && Bokeh.documents[0].get_model_by_name({name!r})"


def model_text(page: Any, name: str) -> str | None:
    """``text`` of a named Div of the page (None before the document exists)."""
    model = _MODEL.format(name=name)
    js = f"() => {{ const m = window.Bokeh && {model}; return m ? m.text : null; }}"
    return page.evaluate(js)


def run_count(page: Any) -> int:
    """How many redraws the page has had (its ``run_counter``; 0 before the first)."""
    text = model_text(page, "run_counter")
    return int(text) if text else 0


def wait_for_runs(page: Any, count: int, timeout: float) -> float:
    """Wait until the page has had ``count`` redraws and one more animation frame.

    Returns the page's ``performance.now()`` at that frame [ms] (the plots are drawn by then).
    """
    js = (
        "async (n) => { const count = () => { const m = window.Bokeh && "
        + _MODEL.format(name="run_counter")
        + "; return m ? parseInt(m.text) : 0; };"
        " while (count() < n) { await new Promise(r => requestAnimationFrame(r)); }"
        " await new Promise(r => requestAnimationFrame(r));"
        " return performance.now(); }"
    )
    page.set_default_timeout(timeout * 1000)
    return float(page.evaluate(js, count))


def model_data(page: Any, name: str, columns: list[str]) -> dict[str, list]:
    """Columns of a named ColumnDataSource of the page, as lists (floats exact)."""
    js = (
        "(cols) => { const m = " + _MODEL.format(name=name) + "; const out = {};"
        " for (const c of cols) { out[c] = Array.from(m.data[c]); } return out; }"
    )
    return page.evaluate(js, columns)


def drag_slider(page: Any, tag: str, dx: float) -> float:
    """Drag the handle of the slider with CSS class ``tc-<tag>`` by ``dx`` pixels; release it.

    Returns the page's ``performance.now()`` of the ``mouseup`` event [ms] (recorded by a
    listener in the page, so the round trip of the driver is not counted).
    """
    page.evaluate(
        "() => { window.__tcRelease = null; document.addEventListener('mouseup',"
        " () => { window.__tcRelease = performance.now(); }, {capture: true, once: true}); }"
    )
    handle = page.locator(f".tc-{tag} .noUi-handle").first
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx, y, steps=6)
    page.mouse.up()
    return float(page.evaluate("() => window.__tcRelease"))
