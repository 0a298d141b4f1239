"""Jupyter: figures of telecrane.plotting and scenarios through IPython's display formatter."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

import telecrane as tc
from telecrane import plotting

formatters = pytest.importorskip("IPython.core.formatters")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class _Run:
    """The attributes plotting reads, for a figure without a simulation."""

    def __init__(self) -> None:
        self.t = np.linspace(0.0, 2.0, 201)
        self.x = np.zeros((201, 10))
        self.x[:, 1] = 0.5 + 0.2 * (1 - np.exp(-self.t))
        self.u = np.zeros((201, 3))
        self.ref = np.array([0.0, 0.7, 0.0, 5.0, 0.0])
        self.status = "ok"
        self.t_fail = None
        self.scenario = {"wind": None, "faults": None}

    def output(self, name: str) -> np.ndarray:
        return self.x[:, {"phi": 0, "psi": 1, "q": 2, "s": 3, "theta": 4}[name]]


def _format(obj):
    data, _ = formatters.DisplayFormatter().format(obj)
    return data


def test_a_plotting_figure_displays_as_png():
    fig = plotting.figure_output_cases({"run": _Run()}, "psi")
    data = _format(fig)
    assert data["image/png"].startswith(PNG_MAGIC)
    assert len(data["image/png"]) > 5000  # a drawn figure, not an empty canvas
    assert "text/plain" in data


def test_plain_matplotlib_figure_does_not_display_without_pyplot():
    """The fault being fixed: a pyplot-free Figure has only a text form in IPython (unless an
    inline backend registered its printer, which this fresh formatter has not)."""
    from matplotlib.figure import Figure

    fig = Figure()
    fig.subplots().plot([0, 1])
    assert "image/png" not in _format(fig)


def test_scenario_repr_is_short_and_html_is_a_small_table():
    scn = tc.paper_scenario(controller="nfoc", alpha=0.9, disturbance="wind+faults")
    text = repr(scn)
    assert len(text) < 300, text
    assert "alpha=0.9" in text and "WindPulse(" in text and "Ts=0.001" in text
    data = _format(scn)
    html = data["text/html"]
    assert html.startswith("<table>") and html.count("<tr>") <= 12
    assert len(html) < 1200
    assert "Table 1" in html  # the plant: Table 1, no changed parameter
    for name in ("controller", "wind", "faults", "Ts", "t_end", "mode"):
        assert f"<th>{name}</th>" in html
    at_default = html.split("<th>at default</th><td>")[1].split("</td>")[0].split(", ")
    shown = re.findall(r"<th>(\w+)</th>", html)
    assert set(at_default) | set(shown) == {f.name for f in dataclasses.fields(scn)}


def test_scenario_repr_names_what_differs_from_the_defaults():
    scn = tc.paper_scenario(controller="smc", disturbance="none")
    heavy = dataclasses.replace(
        scn, plant=dataclasses.replace(scn.plant, mp=2 * scn.plant.mp), t_end=5.0
    )
    text = repr(heavy)
    assert f"mp={2 * scn.plant.mp:g}" in text and "t_end=5" in text
    assert f"mp={2 * scn.plant.mp:g}" in _format(heavy)["text/html"]
    assert "mp=" not in repr(scn)
