"""Driving the explorer from a real browser: the server process, Chromium and the page.

Shared by the browser tests (``tests/explore``) and the on-demand latency benchmark and
screenshot script (``benchmarks/bench_explore_latency.py``). Chromium is Debian's
(``/usr/bin/chromium``), driven by Playwright through ``executable_path`` (Playwright never
downloads a browser here), headless, with the network features a closed machine does not
have switched off (:data:`CHROMIUM_ARGS`).

The page is read through BokehJS (``Bokeh.documents[0].get_model_by_name(...)``): the named
models listed in :mod:`telecrane.explore.app`. ``run_counter`` grows by one in the same
combined document change that redraws the plots, so "the plots are redrawn" is "the counter
moved and every plot has painted since".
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
    "measure_releases",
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
        self._reader: threading.Thread | None = None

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
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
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
        if self._reader is not None:
            self._reader.join(timeout=10)  # it ends at the pipe's end of file
        if self.proc.stdout is not None:
            self.proc.stdout.close()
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
    model = _MODEL.format(name="run_counter")
    js = f"() => {{ const m = window.Bokeh && {model}; return m ? m.data.runs[0] : 0; }}"
    return int(page.evaluate(js))


# Waits in the page. The counter model is looked up once, then read at each animation frame
# (a lookup by name at every frame would itself load the page). The end of every plot paint is
# recorded by wrapping the plot views' ``_actual_paint`` (BokehJS throttles paints to one
# animation frame, and a deferred paint can land a frame later); the wait returns the end of
# the last paint after the counter moved, once no plot has painted for three frames.
_WAIT_JS = """async (n) => {
  const frame = () => new Promise(r => requestAnimationFrame(r));
  let m = null;
  while (!(m && m.data.runs[0] >= n)) {
    if (m === null && window.Bokeh && Bokeh.documents.length) {
      m = Bokeh.documents[0].get_model_by_name("run_counter");
    }
    await frame();
  }
  const changed = performance.now();
  const seen = new Set();
  const wrap = (v) => {
    if (v == null || seen.has(v)) { return; }
    seen.add(v);
    const proto = Object.getPrototypeOf(v);
    if (typeof v._actual_paint === "function" && !proto.__tcWrapped) {
      const paint = proto._actual_paint;
      proto._actual_paint = function (...args) {
        const out = paint.apply(this, args);
        window.__tcPainted = performance.now();
        return out;
      };
      proto.__tcWrapped = true;
    }
    for (const c of (v.child_views ?? [])) { wrap(c); }
  };
  for (const root of Bokeh.index) { wrap(root); }
  let quiet = 0, last = window.__tcPainted ?? 0;
  while (quiet < 3) {
    await frame();
    const now = window.__tcPainted ?? 0;
    quiet = now === last ? quiet + 1 : 0;
    last = now;
  }
  return Math.max(changed, last);
}"""


def wait_for_runs(page: Any, count: int, timeout: float) -> float:
    """Wait until the page has had ``count`` redraws and every plot has painted them.

    Returns the page's ``performance.now()`` at the end of the last plot paint after the
    counter moved [ms] (the moment the redrawn plots are on the canvas). Raises
    ``TimeoutError`` after ``timeout`` s.
    """
    page.set_default_timeout(timeout * 1000)
    ms = int(timeout * 1000)
    js = (
        "async ([n, ms]) => { const wait = " + _WAIT_JS + "; return await Promise.race([wait(n),"
        " new Promise((_, no) => setTimeout(() => no(new Error('timeout: ' + ms + ' ms')),"
        " ms))]); }"
    )
    try:
        return float(page.evaluate(js, [count, ms]))
    except Exception as exc:
        if "timeout: " in str(exc):
            raise TimeoutError(
                f"the page did not reach {count} redraws within {timeout:g} s"
            ) from exc
        raise


def measure_releases(
    page: Any, tag: str = "unc_mp", dx: float = 40.0, repeat: int = 5, timeout: float = 120.0
) -> list[dict[str, float]]:
    """Drag the slider ``tc-<tag>`` ``repeat`` times (alternately by +``dx`` and -``dx`` px).

    Returns one dict per release: ``value`` (the slider's value after it), ``latency`` [s]
    (the ``mouseup`` to the end of the last plot paint of the redraw, page clock) and
    ``seconds_a``/``seconds_b`` (each side's run on the server [s], from ``run_counter``).
    """
    out = []
    for i in range(repeat):
        n = run_count(page)
        released = drag_slider(page, tag, dx if i % 2 == 0 else -dx)
        drawn = wait_for_runs(page, n + 1, timeout)
        row = model_data(page, "run_counter", ["seconds_a", "seconds_b"])
        value = page.evaluate(f"() => Bokeh.documents[0].get_model_by_name({tag!r}).value")
        out.append(
            {
                "value": float(value),
                "latency": (drawn - released) / 1000.0,
                "seconds_a": float(row["seconds_a"][0]),
                "seconds_b": float(row["seconds_b"][0]),
            }
        )
    return out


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
