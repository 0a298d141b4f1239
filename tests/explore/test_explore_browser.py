"""The explorer in a real browser: Debian's Chromium driven by Playwright (headless).

One ``telecrane explore`` server process (on a free port) and one Chromium serve the module.
Skipped, with the reason, only when ``/usr/bin/chromium`` is absent (``.ci/run`` installs it
with apt-get). The first page waits for numba to compile the loops of NFOC and SMC (a clean
cache: tens of seconds); the later pages reuse the server's compiled loops.
"""

from __future__ import annotations

import html
import math
import os
import re
import statistics

import numpy as np
import pytest

from telecrane.explore.browser import (
    CHROMIUM,
    ExplorerProcess,
    launch_chromium,
    measure_releases,
    model_data,
    model_text,
    run_count,
    wait_for_runs,
)
from telecrane.explore.compute import MAX_BUCKETS

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        not CHROMIUM.exists(),
        reason=f"{CHROMIUM} is absent: install Debian's Chromium (apt-get install chromium); "
        ".ci/run does so when it can",
    ),
]

#: Bound on the first page (numba compiles the NFOC and SMC loops on a clean cache).
FIRST_RUN_TIMEOUT = 300.0
#: Bound on a later redraw.
RUN_TIMEOUT = 60.0


@pytest.fixture(scope="module")
def server():
    with ExplorerProcess(start_timeout=90.0) as proc:
        yield proc


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw, launch_chromium(pw) as b:
        yield b


def _shown_ranges(page) -> dict[str, list[float]]:
    """The value range each plot shows; checked against the server's ``ranges`` table."""
    table = model_data(page, "ranges", ["plot", "start", "end"])
    shown = page.evaluate(
        "(names) => names.map(n => { const r = Bokeh.documents[0].get_model_by_name("
        "'plot_' + n).y_range; return [r.start, r.end]; })",
        table["plot"],
    )
    assert shown == [list(p) for p in zip(table["start"], table["end"], strict=True)], shown
    return dict(zip(table["plot"], shown, strict=True))


def _open(browser, server, query: str = "", timeout: float = RUN_TIMEOUT):
    """A new page with its first redraw drawn: on a warm server the first run often ends
    before the page has fetched the document, so the ranges and the crane come with the
    document's initial state rather than as changes; both paths must draw them."""
    page = browser.new_page(viewport={"width": 1600, "height": 1500}, accept_downloads=True)
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(server.url + (f"?{query}" if query else ""))
    wait_for_runs(page, 1, timeout)
    _shown_ranges(page)
    for side in "ab":
        frames = model_data(page, f"frames_{side}", ["x"])["x"]
        crane = model_data(page, f"crane_{side}", ["xs"])["xs"]
        assert bool(frames) == bool(crane), (side, len(frames), len(crane))
    return page, errors


@pytest.fixture(scope="module")
def default_page(server, browser):
    """The default page, loaded once (numba compiles here); shared by the first tests."""
    page, errors = _open(browser, server, timeout=FIRST_RUN_TIMEOUT)
    yield page, errors
    page.close()


def _status(page) -> str:
    """The status line as the page shows it (its HTML's text)."""
    return html.unescape(
        re.sub(r"<br>", "\n", re.sub(r"<(?!br)[^>]+>", "", model_text(page, "status")))
    )


def _same(x, shown) -> bool:
    """Equal floats, or both not finite (metrics.json writes inf as null)."""
    if x is None or shown is None or not (math.isfinite(x) and math.isfinite(shown)):
        return (x is None or not math.isfinite(x)) and (shown is None or not math.isfinite(shown))
    return x == shown


def test_page_loads_with_both_runs_plots_and_metrics(default_page):
    page, errors = default_page
    status = _status(page)
    assert "A (nfoc, alpha 0.9): ok: reached t_end = 45 s" in status, status
    assert "B (smc): ok: reached t_end = 45 s" in status, status
    cols = ["t", "psi", "theta", "Mh", "Fl", "Fe", "Lhat_phi"]
    for side in "ab":
        data = model_data(page, "series", [f"{c}_{side}" for c in cols])
        t = np.array(data[f"t_{side}"])
        assert t.size == 2 * MAX_BUCKETS and t[0] == 0.0 and t[-1] == pytest.approx(45.0)
        psi = np.array(data[f"psi_{side}"])
        # the luff goes from 30 deg towards the target 60 deg
        assert psi[0] == pytest.approx(30.0) and abs(psi[-1] - 60.0) < 2.0
    table = model_data(page, "metrics", ["metric", "output", "unit", "a", "b"])
    rows = list(zip(table["metric"], table["output"], table["unit"], strict=True))
    assert ("Mp", "theta", "deg") in rows and ("ts", "psi", "s") in rows
    assert ("peak", "Fl", "N") in rows
    assert all(math.isfinite(v) for v in table["b"][:4])
    psi_range = _shown_ranges(page)["psi"]
    assert psi_range[0] < 30.0 and 60.0 < psi_range[1] < 65.0, psi_range
    assert page.title() == "telecrane explore"
    assert page.locator(".tc-a_download").count() == 1
    # the crane drawings follow the time slider; "play" moves it
    crane = model_data(page, "crane_a", ["xs"])["xs"]
    page.locator(".tc-play button").click()
    page.wait_for_function(
        "() => Bokeh.documents[0].get_model_by_name('time_slider').value > 1.0", timeout=30_000
    )
    page.locator(".tc-play button").click()
    assert model_data(page, "crane_a", ["xs"])["xs"] != crane
    assert not errors, errors


#: Slider releases timed by the latency test (payload mass, alternately +-40 px: +35 % and 0).
RELEASES = 5


def test_slider_changes_the_plots_and_the_url_latency(default_page, capsys):
    page, errors = default_page
    before = model_data(page, "series", ["psi_a", "s_a"])
    load_before = os.getloadavg()
    releases = measure_releases(page, "unc_mp", 40.0, repeat=RELEASES, timeout=RUN_TIMEOUT)
    load_after = os.getloadavg()
    after = model_data(page, "series", ["psi_a", "s_a"])
    mp = releases[-1]["value"]
    assert mp > 0 and [r["value"] for r in releases[:2]] == [mp, 0.0], releases
    assert page.url.endswith(f"?unc.mp={mp!r}"), page.url
    # a heavier payload stretches the rope and slows the luff: the plotted values change
    assert not np.array_equal(before["s_a"], after["s_a"])
    assert not np.array_equal(before["psi_a"], after["psi_a"])
    lat = [r["latency"] for r in releases]
    runs_a = ", ".join(f"{r['seconds_a']:.2f}" for r in releases)
    assert all(x > 0 for x in lat)
    with capsys.disabled():
        print(
            f"\nexplore latency (released slider -> redrawn plots, 45 s run, A nfoc + B smc, "
            f"payload +{mp:g} % / 0 %): median {statistics.median(lat):.3f} s of {len(lat)} "
            f"releases ({', '.join(f'{x:.2f}' for x in lat)} s); server runs A "
            f"{runs_a} s; load average "
            f"{load_before[0]:.2f} before, {load_after[0]:.2f} after"
        )
    assert not errors, errors


def test_diverging_and_invalid_settings_show_their_messages(server, browser, default_page):
    page, errors = _open(browser, server)
    n = run_count(page)
    page.locator(".tc-a_controller select").select_option("pid")
    wait_for_runs(page, n + 1, RUN_TIMEOUT)
    status = _status(page)
    # the paper's PID as printed loses the swing: the simulator's own message is shown
    assert re.search(r"A \(pid\): diverged: diverged at t = [\d.]+ s: swing theta", status)
    assert "B (smc): ok" in status
    t = np.array(model_data(page, "series", ["t_a"])["t_a"])
    assert 0 < np.nanmax(t) < 45.0  # the samples up to the divergence are drawn
    assert "a.controller=pid" in page.url
    # the gains follow the controller (PID's Kp, Kd of Table 2)
    gain = page.locator(".tc-a_gain0 input")
    assert gain.input_value() == "1.2, 1.4, 1.7"
    # a value the validator refuses: its message, and the last plots stay
    n = run_count(page)
    gain.fill("1.2, oops")
    gain.press("Enter")
    page.wait_for_function(
        "() => Bokeh.documents[0].get_model_by_name('status').text.includes('refused')"
    )
    assert "refused: a.Kp: expected numbers separated by commas" in _status(page)
    assert run_count(page) == n
    assert not errors, errors
    page.close()
    # an impossible combination in a shared URL: the scenario's message, for both sides
    page, errors = _open(browser, server, "wind.t_on=30.0&wind.t_off=22.0&wind.qw=abc")
    try:
        status = _status(page)
        assert "URL: wind.qw: expected a number, got 'abc'" in status, status
        assert "A (nfoc): invalid: WindPulse: expected t_on <= t_off" in status, status
        assert "B (smc): invalid: WindPulse: expected t_on <= t_off" in status, status
        assert np.isnan(model_data(page, "series", ["t_a", "psi_b"])["psi_b"]).all()
        assert not errors, errors
    finally:
        page.close()


def test_shared_url_and_downloaded_toml_rerun_to_the_same_numbers(
    server, browser, default_page, tmp_path
):
    from telecrane import metrics
    from telecrane.cli import main
    from telecrane.config import load_scenario
    from telecrane.explore.compute import decimate_minmax
    from telecrane.simulation import simulate

    query = "b.K=300.0,210.0,220.0&unc.mp=50.0&noise.angle=0.5&seed=7&t_end=20.0"
    page, errors = _open(browser, server, query)
    try:
        assert "B (smc): ok: reached t_end = 20 s" in _status(page)
        assert page.locator(".tc-b_gain1 input").input_value() == "300.0, 210.0, 220.0"
        with page.expect_download() as info:
            page.locator(".tc-b_download button").click()
        path = tmp_path / "b.toml"
        info.value.save_as(path)
        shown = model_data(page, "metrics", ["metric", "output", "b"])
        shown_psi = model_data(page, "series", ["psi_b"])["psi_b"]
        assert not errors, errors
    finally:
        page.close()
    scn = load_scenario(path)
    assert scn.controller.K == (300.0, 210.0, 220.0) and scn.t_end == 20.0 and scn.seed == 7
    assert scn.plant.mp == pytest.approx(1.5 * scn.nominal.mp, rel=1e-15)
    res = simulate(scn)
    om, im = metrics.output_metrics(res), metrics.input_metrics(res)
    for m, o, v in zip(shown["metric"], shown["output"], shown["b"], strict=True):
        frame = om if m in om.index else im
        assert _same(float(frame.loc[m, o]), v), (m, o, frame.loc[m, o], v)
    _, y = decimate_minmax(res.t, res.x[:, 1:2] * (180.0 / math.pi))
    assert np.array_equal(np.asarray(shown_psi), y[:, 0])
    # and through the command line: telecrane simulate FILE
    out = tmp_path / "run"
    assert main(["simulate", str(path), "--out", str(out)]) == 0
    import json

    doc = json.loads((out / "metrics.json").read_text())
    for m, o, v in zip(shown["metric"], shown["output"], shown["b"], strict=True):
        section = doc["outputs"] if m in om.index else doc["inputs"]
        assert _same(section[m][o], v), (m, o, section[m][o], v)
