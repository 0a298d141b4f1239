"""The HTML report through markdown-it-py: emphasis, anchors, contents, math, figure placement."""

from __future__ import annotations

import re
from types import SimpleNamespace

import pytest

from telecrane import report as rep
from telecrane.report.html import math_html, slugify
from telecrane.reproduce import narrative


def _page(tmp_path, *extra):
    png = tmp_path / "f.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\nfake")
    blocks = [
        rep.Heading("The title", 1),
        rep.Para("L.A. Tuan, *Neural fractional-order control*, and **bold**."),
        rep.Heading("Table 3 (neural FOC)", 2),
        rep.Table(("a", "b|c"), (("1", "*x*"),), caption="Cap", notes=("a note",)),
        rep.Heading("Details", 3),
        rep.Figure(png, "A *figure* caption"),
        rep.Heading("Details", 3),
        *extra,
    ]
    return rep.render_html(blocks, "t")


def test_emphasis_tables_and_escapes_are_html(tmp_path):
    html = _page(tmp_path, rep.Para("<script>x</script> & `a*b*`"))
    assert "<em>Neural fractional-order control</em>" in html and "*Neural" not in html
    assert "<strong>bold</strong>" in html
    assert "<table>" in html and "<th>b|c</th>" in html and "<td><em>x</em></td>" in html
    assert "<em>a note</em>" in html and "<figcaption>A <em>figure</em> caption" in html
    assert "<script>" not in html and "&lt;script&gt;x&lt;/script&gt; &amp;" in html
    assert "<code>a*b*</code>" in html  # code spans are left alone


def test_headings_have_unique_anchors_and_a_table_of_contents(tmp_path):
    html = _page(tmp_path)
    ids = re.findall(r'<h[1-6] id="([^"]+)"', html)
    assert ids == ["the-title", "table-3-neural-foc", "details", "details-2"]
    toc = re.search(r'<nav class="toc">(.*?)</nav>', html, re.S).group(1)
    assert re.findall(r'href="#([^"]+)"', toc) == ids[1:]
    assert html.index('<nav class="toc">') > html.index('id="the-title"')
    for i in ids:  # every anchor of the page resolves
        assert f'href="#{i}"' in html
    assert toc.count("<ul>") == 2 and toc.count("</ul>") == 2  # nested, balanced


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("alpha = 0.9", "α = 0.9"),
        ("E_alpha(-lam t^alpha)", "E<sub>α</sub>(-λ t<sup>α</sup>)"),
        ("D^{2(1-alpha)}", "D<sup>2(1\u2212α)</sup>"),
        ("x^-1 / Gamma(1 - alpha)", "x<sup>\u22121</sup> / Γ(1 - α)"),
        ("max |Lhat| < 1e-4", "max |L\u0302| &lt; 1e-4"),
        ("|y_wind+faults - y_wind|", "|y<sub>wind+faults</sub> - y<sub>wind</sub>|"),
        ("the alphabet, a lamp", "the alphabet, a lamp"),  # whole words only
    ],
)
def test_plain_text_math_in_unicode(text, expected):
    assert math_html(text) == expected


def test_slugify():
    assert slugify("PID (59) and SMC (60)") == "pid-59-and-smc-60"
    assert slugify("***") == "section"


def test_figures_go_beside_the_tables_and_explanations_that_cite_them(tmp_path, monkeypatch):
    """paper_report places each figure after the block that cites it (by the stem)."""
    made = []

    def section(name):
        def fn(an):
            made.append(name)
            return [rep.Heading(name, 3)]

        return fn

    sections = tuple((name, section(name)) for name, _ in narrative.SECTIONS)
    assert [name for name, _ in sections] == [
        "closed_form",
        "settling",
        "wind_faults",
        "estimator",
        "pid_smc",
        "sensitivity",
        "literal",
    ]
    monkeypatch.setattr(narrative, "SECTIONS", sections)
    monkeypatch.setattr(
        narrative, "comparison_blocks", lambda an, t, **kw: [rep.Heading(f"T{t}", 2)]
    )
    monkeypatch.setattr(narrative, "_status_counts", lambda an: {"ok": 1})
    monkeypatch.setattr(narrative, "coarse_ts", lambda an: False)
    figs = [
        (stem, stem, tmp_path / f"{stem}.png", None)
        for stem in ("fig03_boom_luff", "fig13_smc", "fig16_closed_form", "fig11b_dev", "fig99_x")
    ]
    an = SimpleNamespace(outcomes={}, Ts=0.01, figures=figs, missing_figures=[])
    blocks = narrative.paper_report(an)
    order = [b.text if isinstance(b, rep.Heading) else b.caption for b in blocks
             if isinstance(b, rep.Heading | rep.Figure)]  # fmt: skip
    order = [o for o in order if not o.startswith(("Reproduction", "Files"))]
    assert order[:4] == ["T3", "fig03_boom_luff", "T4", "fig13_smc"]
    assert order.index("fig16_closed_form") == order.index("closed_form") + 1
    assert order.index("fig11b_dev") == order.index("sensitivity") + 1
    assert order[-2:] == ["Other figures", "fig99_x"]


def test_the_old_module_path_warns_and_reexports():
    import importlib
    import sys

    sys.modules.pop("telecrane.report_html", None)
    with pytest.warns(DeprecationWarning, match=r"telecrane\.report\.html"):
        old = importlib.import_module("telecrane.report_html")
    assert old.slugify is slugify and old.math_html is math_html
