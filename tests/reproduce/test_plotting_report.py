"""Figures (on synthetic results) and the Markdown/HTML renderers."""

from __future__ import annotations

import base64
import re

import numpy as np
import pytest

from telecrane import plotting as P
from telecrane import report as rep
from telecrane.errors import ConfigError
from telecrane.reproduce import narrative
from telecrane.results import SimulationResult


def _result(status="ok", n=6001, t_end=45.0, amp=1.0):
    t = np.linspace(0.0, t_end, n)
    x = np.zeros((n, 10))
    x[:, 0] = 18.26 * (1 - np.exp(-t / 3))
    x[:, 1] = np.pi / 6 + np.pi / 6 * (1 - np.exp(-t / 4))
    x[:, 2] = 0.7 + 0.8 * (1 - np.exp(-t / 3))
    x[:, 3] = 5.03 - 2.03 * (1 - np.exp(-t / 3))
    x[:, 4] = amp * 0.02 * np.sin(2 * t) * np.exp(-t / 10)
    u = np.column_stack([294.3 + np.sign(np.sin(50 * t)), 2.2e5 + 0 * t, 8.1e3 + 0 * t])
    return SimulationResult(
        t=t,
        x=x,
        u=u,
        ref=np.array([18.26, np.pi / 3, 1.5, 3.0, 0.0]),
        e=np.zeros((n, 3)),
        Lhat=1e-4 * np.column_stack([np.sin(t)] * 3),
        status=status,
        t_fail=t_end if status != "ok" else float("nan"),
        scenario={"wind": {"t_on": 20.0, "t_off": 25.0}, "faults": {"t_on": [30.0, 25.0, 32.0]}},
    )


def test_decimate_keeps_envelope_and_bounds_size():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 1, 100_003)
    y = rng.normal(size=t.size)
    y[12345] = 50.0
    td, yd = P.decimate(t, y, 1000)
    assert td.size <= 1000 and np.all(np.diff(td) >= 0)
    assert yd.max() == y.max() and yd.min() == y.min()
    ts, ys = P.decimate(t[:500], y[:500], 1000)
    assert np.array_equal(ts, t[:500]) and np.array_equal(ys, y[:500])
    y[100:200] = np.nan
    _, yn = P.decimate(t, y, 1000)
    assert np.nanmax(yn) == 50.0


def test_figures_are_written_as_png_and_svg(tmp_path):
    runs = {
        "alpha = 1": _result(),
        "alpha = 0.9": _result(amp=2.0),
        "diverging": _result(status="diverged", n=3001, t_end=22.5),
    }
    base = {"alpha = 1": _result(amp=0.5), "alpha = 0.9": _result(amp=0.5)}
    figs = {
        "out": P.figure_output_cases(runs, "psi", baselines=base),
        "inp": P.figure_inputs(runs, "Mh"),
        "lhat": P.figure_lhat(runs),
        "grid": P.figure_outputs_grid(runs, title="grid"),
        "dev": P.figure_deviation_overlay(base, runs["alpha = 1"]),
    }
    for stem, fig in figs.items():
        png, svg = P.save_figure(fig, tmp_path, stem)
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert b"<svg" in svg.read_bytes()[:2000]
    legend = [t.get_text() for t in figs["grid"].axes[0].get_legend().get_texts()]
    assert any("diverged at t = 22.50 s" in s for s in legend), legend
    ylabel = figs["out"].axes[0].get_ylabel()
    assert "luff" in ylabel and "[deg]" in ylabel
    with pytest.raises(ConfigError, match=r"unknown signal 'nope'.*psi"):
        P.figure_outputs_grid(runs, names=("nope",))


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (None, "X"),
        (float("nan"), "n/a"),
        (float("inf"), "inf"),
        (0.0, "0"),
        (0.24, "0.24"),
        (12.3456, "12.35"),
        (5e-3, "0.005"),
        (1.5e-5, "1.500e-05"),
        (220735.5, "2.207e+05"),
    ],
)
def test_fmt(value, text):
    assert rep.fmt(value) == text


def test_markdown_and_html_rendering(tmp_path):
    fig = P.figure_lhat({"a": _result()})
    png, svg = P.save_figure(fig, tmp_path / "figures", "f")
    blocks = [
        rep.Heading("Title", 1),
        rep.Para("Some `code` and **bold** with <html> & chars."),
        rep.Bullets(("one", "two")),
        rep.Table(("a", "b|c"), (("1", "2"), ("3", "4")), caption="cap", notes=("note",)),
        rep.Figure(png, "a figure", svg),
    ]
    md = rep.render_markdown(blocks, tmp_path)
    assert "# Title" in md and "| a | b\\|c |" in md and "![a figure](figures/f.png)" in md
    assert "[SVG](figures/f.svg)" in md
    html = rep.render_html(blocks, "t")
    assert "<code>code</code>" in html and "<strong>bold</strong>" in html
    assert "&lt;html&gt; &amp;" in html
    data = re.search(r'src="data:image/png;base64,([^"]+)"', html).group(1)
    assert base64.b64decode(data) == png.read_bytes()
    assert "figures/f.png" not in html  # self-contained: no link to the file
    with pytest.raises(ValueError, match="row 0 has 1 cells"):
        rep.Table(("a", "b"), (("1",),))


def _fake_analysis(quick: bool, Ts: float):
    """A stand-in with the Analysis fields comparison_blocks reads (one PID-like block)."""
    import types

    import pandas as pd

    from telecrane.paper import METRICS, OUTPUTS

    why = {
        "Mp": "run p-none diverged at t = 8.43 s",
        "ts": "run p-none diverged at t = 8.43 s",
        "ess": "run p-none diverged at t = 8.43 s",
        "Aw": "run p-wind diverged at t = 8.40 s; run p-none diverged at t = 8.43 s",
        "Af": "run p-wf diverged at t = 8.41 s; run p-wind diverged at t = 8.40 s",
    }
    rows = []
    for block in ("ok block", "pid block"):
        for m in METRICS:
            for o in OUTPUTS:
                bad = block == "pid block"
                rows.append(
                    {
                        "block": block,
                        "metric": m,
                        "output": o,
                        "ours": float("nan") if bad else 1.0,
                        "paper": 2.0,
                        "note": why[m] if bad else "",
                    }
                )
    return types.SimpleNamespace(quick=quick, Ts=Ts, table3=pd.DataFrame(rows))


def test_block_footnote_names_the_rows_each_failed_run_blanks():
    blocks = narrative.comparison_blocks(_fake_analysis(False, 1e-3), 3, definitions=False)
    tables = {b.caption: b for b in blocks if isinstance(b, rep.Table)}
    assert [n for n in tables["ok block"].notes if "n/a" in n] == []
    na = [n for n in tables["pid block"].notes if n.startswith("n/a")]
    assert len(na) == 1, tables["pid block"].notes  # one footnote per block, not one per note
    assert "run p-none diverged at t = 8.43 s (rows Mp, ts, ess, Aw)" in na[0], na[0]
    assert "run p-wind diverged at t = 8.40 s (rows Aw, Af)" in na[0], na[0]
    assert "run p-wf diverged at t = 8.41 s (row Af)" in na[0], na[0]


@pytest.mark.parametrize(("quick", "Ts"), [(False, 1e-3), (True, 1e-2), (False, 5e-3)])
def test_ts_notice_beside_every_block_only_when_ts_is_not_the_scenarios(quick, Ts):
    an = _fake_analysis(quick, Ts)
    blocks = narrative.comparison_blocks(an, 3)
    tables = [b for b in blocks if isinstance(b, rep.Table)]
    assert len(tables) == 2
    coarse = quick or Ts != 1e-3
    for t in tables:
        ts_notes = [n for n in t.notes if "depend strongly on Ts" in n]
        assert len(ts_notes) == (1 if coarse else 0), t.notes
        if coarse:
            assert f"Ts = {Ts:g} s" in ts_notes[0] and "Af, ts" in ts_notes[0]
            assert ("QUICK MODE" in ts_notes[0]) == quick
    text = rep.render_markdown(blocks, ".")
    assert ("compare the full run" in text) == coarse
