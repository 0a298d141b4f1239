"""``telecrane explore`` on the command line, and the page built without a server."""

from __future__ import annotations

import socket
import subprocess
import sys
import time

import pytest

from telecrane.cli import main


def test_help_lists_explore_and_its_options(capsys):
    with pytest.raises(SystemExit):
        main(["explore", "--help"])
    out = capsys.readouterr().out
    assert "--port" in out and "--no-browser" in out and "telecrane[explore]" in out


def test_a_bad_port_is_one_line_and_status_2(capsys):
    assert main(["explore", "--port", "0", "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["telecrane explore: error: --port: expected 1 <= port <= 65535, got 0"]


def test_a_missing_extra_gives_the_install_hint(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "bokeh", None)  # import bokeh -> ImportError
    assert main(["explore", "--no-browser"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'telecrane[explore]'" in err[0]


def test_a_port_in_use_is_one_line_and_status_2():
    pytest.importorskip("bokeh", reason="the explorer's extra (bokeh) is not installed")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        proc = subprocess.run(
            [sys.executable, "-m", "telecrane", "explore", "--port", str(port), "--no-browser"],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    assert proc.returncode == 2, proc.stdout + proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and f"cannot serve on 127.0.0.1:{port}" in lines[0], proc.stderr
    assert "choose another port with --port" in lines[0]


def test_the_page_builds_in_a_bare_document_as_in_jupyter(monkeypatch):
    """No server, no session (as in a notebook before it connects): the layout still builds."""
    pytest.importorskip("bokeh", reason="the explorer's extra (bokeh) is not installed")
    from bokeh.document import Document

    from telecrane.explore import app, compute
    from telecrane.explore.compute import PLOTTED

    submitted = []
    monkeypatch.setattr(compute, "run_pair", lambda setting: submitted.append(setting) or {})
    doc = Document()
    app(doc)
    for _ in range(500):  # the run is handed to a worker thread
        if submitted:
            break
        time.sleep(0.01)
    assert len(submitted) == 1 and submitted[0]["a.controller"] == "nfoc"  # the first run
    assert doc.title == "telecrane explore"
    names = ("series", "targets", "ranges", "metrics", "toml", "frames_a", "status",
             "run_counter", "url_state")  # fmt: skip
    for name in names:
        assert doc.get_model_by_name(name) is not None, name
    assert {f"{n}_b" for n in ("t", *PLOTTED)} <= set(doc.get_model_by_name("series").data)
    for name in PLOTTED:
        assert doc.get_model_by_name(f"plot_{name}") is not None
    assert doc.get_model_by_name("url_state").data["query"] == [""]  # the default setting
    assert doc.get_model_by_name("run_counter").data["runs"] == [0]


def test_typed_values_debounce_and_a_released_slider_runs_at_once(monkeypatch):
    """Changes within the debounce coalesce into one timer; a released slider cancels it and
    submits the latest setting (every change so far) at once."""
    pytest.importorskip("bokeh", reason="the explorer's extra (bokeh) is not installed")
    import importlib

    from bokeh.document import Document

    page = importlib.import_module("telecrane.explore.app")
    submitted: list[dict] = []
    monkeypatch.setattr(page.compute.LatestRunner, "submit", lambda self, s: submitted.append(s))
    ex = page._Explorer(Document())
    assert len(submitted) == 1  # the first run starts with the page
    ex._on_widget("wind.qw", "value", None, 300.0)
    ex._on_widget("wind.qw", "value", None, 400.0)
    assert len(submitted) == 1 and len(ex.doc.session_callbacks) == 1  # one pending timer
    assert ex.url_state.data["query"] == ["wind.qw=400.0"]
    ex._on_widget("unc.mp", "value_throttled", None, 50.0)
    assert len(submitted) == 2 and not ex.doc.session_callbacks  # the timer was cancelled
    assert submitted[-1]["wind.qw"] == 400.0 and submitted[-1]["unc.mp"] == 50.0
