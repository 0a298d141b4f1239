"""The explorer inside Jupyter, live: a kernel runs ``telecrane.explore.notebook()``.

A real IPython kernel (``jupyter_client`` starts ``ipykernel``) executes the call as a notebook
cell would; the kernel publishes the cell's output (BokehJS, then the script that loads the
application from the Bokeh server now running inside the kernel). Chromium then opens a page
that holds exactly that output, served from the origin given as ``notebook_url`` (what a
notebook front end does with a cell's output), and the test checks that the kernel's server
creates the document and both 45 s runs are drawn, and that a slider reruns them. What is not
run is a notebook front end (JupyterLab or Notebook, not installed here): the page stands in
for its output area.
"""

from __future__ import annotations

import http.server
import queue
import re
import threading
import time
from collections.abc import Iterator
from typing import Any, ClassVar

import pytest

from telecrane.explore.browser import (
    CHROMIUM,
    drag_slider,
    free_port,
    launch_chromium,
    model_data,
    model_text,
    run_count,
    wait_for_runs,
)

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        not CHROMIUM.exists(),
        reason=f"{CHROMIUM} is absent: install Debian's Chromium (apt-get install chromium)",
    ),
]

#: Bound on the first redraw in the kernel (it loads or compiles the NFOC and SMC loops).
FIRST_RUN_TIMEOUT = 300.0


def _execute(kc: Any, code: str, timeout: float) -> list[dict]:
    """Run ``code`` in the kernel; return the ``display_data`` contents it published."""
    msg_id = kc.execute(code)
    shown: list[dict] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            msg = kc.get_iopub_msg(timeout=1.0)
        except queue.Empty:
            continue
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        kind, content = msg["msg_type"], msg["content"]
        if kind == "error":
            raise AssertionError(f"the cell failed: {content['ename']}: {content['evalue']}")
        if kind == "display_data":
            shown.append(content)
        if kind == "status" and content["execution_state"] == "idle":
            return shown
    raise AssertionError(f"the cell did not finish within {timeout:g} s")


@pytest.fixture(scope="module")
def kernel() -> Iterator[Any]:
    pytest.importorskip("ipykernel", reason="the notebook test needs ipykernel (a kernel)")
    manager = pytest.importorskip("jupyter_client.manager", reason="needs jupyter_client")
    km, kc = manager.start_new_kernel(kernel_name="python3", startup_timeout=120)
    try:
        yield kc
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


class _Page(http.server.BaseHTTPRequestHandler):
    """Serves the cell's output as one page (``/``) and its BokehJS loader (``/load.js``)."""

    files: ClassVar[dict[str, tuple[str, bytes]]] = {}

    def do_GET(self) -> None:
        kind, body = self.files.get(self.path, ("text/plain", b"not found"))
        self.send_response(200 if self.path in self.files else 404)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args: Any) -> None:  # quiet
        pass


@pytest.fixture(scope="module")
def page_origin() -> Iterator[tuple[int, type[_Page]]]:
    port = free_port()
    handler = type("Page", (_Page,), {"files": {}})
    server = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        yield port, handler
    finally:
        server.shutdown()
        server.server_close()


def test_notebook_outside_a_kernel_is_one_clear_line():
    from telecrane.explore import notebook

    with pytest.raises(RuntimeError) as info:
        notebook()
    text = str(info.value)
    assert "\n" not in text and "expected to run in a Jupyter kernel" in text
    assert "telecrane explore" in text


def test_the_app_runs_in_a_live_kernel_and_its_cell_output_draws_in_chromium(kernel, page_origin):
    from playwright.sync_api import sync_playwright

    port, handler = page_origin
    outputs = _execute(
        kernel,
        f"from telecrane.explore import notebook\nnotebook(notebook_url='127.0.0.1:{port}')",
        timeout=120,
    )
    # BokehJS (inline: no network), then the embed of the kernel's server
    assert len(outputs) == 2, [list(o["data"]) for o in outputs]
    loader = outputs[0]["data"]["application/javascript"]
    embed = outputs[1]["data"]["text/html"]
    assert "server_id" in outputs[1]["metadata"]["application/vnd.bokehjs_exec.v0+json"]
    served = re.search(r"http://127\.0\.0\.1:(\d+)/autoload\.js", embed)
    assert served, embed
    handler.files["/load.js"] = ("text/javascript", loader.encode())
    html = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>cell output</title></head>"
        f"<body><script src='/load.js'></script><div class='output'>{embed}</div></body></html>"
    )
    handler.files["/"] = ("text/html", html.encode())
    with sync_playwright() as pw, launch_chromium(pw) as browser:
        page = browser.new_page(viewport={"width": 1600, "height": 1500})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(f"http://127.0.0.1:{port}/")
        wait_for_runs(page, 1, FIRST_RUN_TIMEOUT)
        status = model_text(page, "status")
        assert "A (nfoc, alpha 0.9)</b>: ok: reached t_end = 45 s" in status, status
        assert "B (smc)</b>: ok: reached t_end = 45 s" in status, status
        psi = model_data(page, "series", ["psi_a"])["psi_a"]
        assert psi[0] == pytest.approx(30.0) and abs(psi[-1] - 60.0) < 2.0
        # the value ranges reach the plots even when the first run ended before the page
        # fetched the document (likely here: the kernel's loops are warm by then)
        psi_range = page.evaluate(
            "() => { const r = Bokeh.documents[0].get_model_by_name('plot_psi').y_range;"
            " return [r.start, r.end]; }"
        )
        assert psi_range[0] < 30.0 and 60.0 < psi_range[1] < 65.0, psi_range
        # the kernel's server answers the widgets too: a released slider reruns both sides
        n = run_count(page)
        drag_slider(page, "unc_mp", 40.0)
        wait_for_runs(page, n + 1, 120.0)
        assert model_data(page, "series", ["psi_a"])["psi_a"] != psi
        assert page.title() == "cell output"  # the notebook's page, not the app's own
        assert not errors, errors
        page.close()
