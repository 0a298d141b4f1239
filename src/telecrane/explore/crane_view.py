"""The crane drawings of the explorer (sides A and B) tied to a time slider.

Every shape comes from :func:`telecrane.crane.geometry.crane_geometry` (the model's own
kinematics). After each run the server sends, once, the crane's polylines every
:data:`~telecrane.explore.compute.FRAME_DT` s (:func:`telecrane.explore.compute.crane_frames`)
as one flat binary column per side; the time slider then picks the frame in the browser (a
small ``CustomJS`` that only slices arrays: no kinematics in JavaScript, no server round trip),
so moving the slider or playing stays smooth however busy the server is. The target pose is
drawn as a grey ghost; the "play" toggle advances the slider in the browser.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from telecrane.explore.compute import CRANE_SHAPES, FRAME_DT, SideView
from telecrane.explore.settings import SIDES

__all__ = ["CraneView", "crane_shapes", "widget_tag"]

#: Style of each shape of CRANE_SHAPES: (colour, width).
_STYLE: dict[str, tuple[str, float]] = {
    "frame": ("#bbbbbb", 1.0),
    "base": ("#c8962e", 2.5),
    "top": ("#e07a1f", 2.5),
    "cylinder": ("#3a6ea5", 5.0),
    "rope": ("#222222", 1.5),
    "drum_spoke": ("#555555", 1.5),
}
_GHOST = ("base", "top", "rope")
_PLAY_MS = 100
_PLAY_STEPS = 150  # slider steps of one pass over the run

# the frame picked from the flat columns x, y of each side (n_frames * n_points values)
_PICK_JS = """
const t = slider.value;
for (const [fr, cr, pl] of sides) {
  const X = fr.data.x, Y = fr.data.y;
  const n = offsets[offsets.length - 1];
  const nf = Math.floor(X.length / n);
  if (nf === 0) {
    cr.data = {xs: [], ys: [], color: [], width: []};
    pl.data = {x: [], y: []};
    continue;
  }
  const i = Math.min(nf - 1, Math.max(0, Math.round(t / dt)));
  const xs = [], ys = [];
  for (let k = 0; k < offsets.length - 1; k++) {
    xs.push(Array.from(X.slice(i * n + offsets[k], i * n + offsets[k + 1])));
    ys.push(Array.from(Y.slice(i * n + offsets[k], i * n + offsets[k + 1])));
  }
  cr.data = {xs: xs, ys: ys, color: colors, width: widths};
  pl.data = {x: [X[i * n + payload]], y: [Y[i * n + payload]]};
}
"""
_PLAY_JS = """
if (window.__tcPlay) { clearInterval(window.__tcPlay); window.__tcPlay = null; }
if (cb_obj.active) {
  window.__tcPlay = setInterval(() => {
    const end = slider.end;
    const t = slider.value + end / steps;
    slider.value = t > end ? 0 : Math.round(t * 1000) / 1000;
  }, ms);
}
"""


def widget_tag(name: str) -> dict[str, Any]:
    """``name`` and the CSS class ``tc-<name>`` of a widget (found by scripts and tests)."""
    return {"name": name, "css_classes": [f"tc-{name}"]}


def _offsets() -> list[int]:
    """Start of each shape in a frame of ``crane_frames``, and the frame's length."""
    from telecrane.crane.geometry import crane_geometry
    from telecrane.crane.params import CraneParams

    lines = crane_geometry(CraneParams(), np.array([0.0, 0.5, 1.0, 5.0, 0.0])).polylines()
    out = [0]
    for name in CRANE_SHAPES:
        out.append(out[-1] + len(lines[name]))
    return out


def crane_shapes(params: Any, q: Any, names: tuple[str, ...] = CRANE_SHAPES) -> dict[str, list]:
    """Columns of a multi-line source for the crane at pose ``q`` (xs, ys, color, width)."""
    from telecrane.crane.geometry import crane_geometry

    lines = crane_geometry(params, q).polylines()
    out: dict[str, list] = {"xs": [], "ys": [], "color": [], "width": []}
    for name in names:
        out["xs"].append(lines[name][:, 0].tolist())
        out["ys"].append(lines[name][:, 1].tolist())
        out["color"].append(_STYLE[name][0])
        out["width"].append(_STYLE[name][1])
    return out


def _empty() -> dict[str, list]:
    return {"xs": [], "ys": [], "color": [], "width": []}


class CraneView:
    """Two side views (A, B), a time slider and a play toggle."""

    def __init__(self, doc: Any, t_end: float) -> None:
        from bokeh.layouts import column, row
        from bokeh.models import ColumnDataSource, CustomJS, Slider, Toggle
        from bokeh.plotting import figure

        self.doc = doc
        self.slider = Slider(title="time [s]", start=0.0, end=t_end, step=FRAME_DT, value=0.0,
                             width=560, **widget_tag("time_slider"))  # fmt: skip
        self.play = Toggle(label="play", width=80, **widget_tag("play"))
        self.sources: dict[str, dict[str, Any]] = {}
        figs = []
        for s in SIDES:
            src = {
                "frames": ColumnDataSource(data={"x": [], "y": []}, name=f"frames_{s}"),
                "crane": ColumnDataSource(data=_empty(), name=f"crane_{s}"),
                "ghost": ColumnDataSource(data=_empty(), name=f"ghost_{s}"),
                "payload": ColumnDataSource(data={"x": [], "y": []}, name=f"payload_{s}"),
                "drum": ColumnDataSource(data={"x": [], "y": [], "r": []}),
            }
            self.sources[s] = src
            f = figure(
                title=f"crane {s.upper()}", width=330, height=300, match_aspect=True,
                x_range=(-4.0, 14.0), y_range=(-8.0, 12.0), tools="pan,wheel_zoom,reset",
                name=f"crane_plot_{s}", x_axis_label="x [m]", y_axis_label="y [m]",
            )  # fmt: skip
            f.multi_line("xs", "ys", source=src["ghost"], color="#999999", line_alpha=0.6,
                         line_dash="dashed", line_width=1.2)  # fmt: skip
            f.circle("x", "y", radius="r", source=src["drum"], fill_color="#dddddd",
                     line_color="black")  # fmt: skip
            f.multi_line("xs", "ys", source=src["crane"], color="color", line_width="width")
            f.scatter("x", "y", source=src["payload"], marker="square", size=14,
                      fill_color="#5b8c3a", line_color="black")  # fmt: skip
            figs.append(f)
        offsets = _offsets()
        pick = CustomJS(
            args={
                "slider": self.slider,
                "sides": [[self.sources[s][k] for k in ("frames", "crane", "payload")]
                          for s in SIDES],
                "offsets": offsets,
                "dt": FRAME_DT,
                "colors": [_STYLE[n][0] for n in CRANE_SHAPES],
                "widths": [_STYLE[n][1] for n in CRANE_SHAPES],
                "payload": offsets[CRANE_SHAPES.index("rope") + 1] - 1,  # the rope's end
            },
            code=_PICK_JS,
        )  # fmt: skip
        self.slider.js_on_change("value", pick)
        for s in SIDES:
            self.sources[s]["frames"].js_on_change("data", pick)
        # frames of a first run that ended before the page fetched the document are its
        # initial state, not a change: pick once the document is ready too
        doc.js_on_event("document_ready", pick)
        self.play.js_on_change("active", CustomJS(
            args={"slider": self.slider, "steps": _PLAY_STEPS, "ms": _PLAY_MS}, code=_PLAY_JS
        ))  # fmt: skip
        self.layout = column(row(*figs), row(self.slider, self.play))

    def update(self, views: Mapping[str, SideView], t_end: float) -> None:
        """New runs: the slider's range, the frames, the ghosts (target poses) and the drums."""
        self.slider.end = t_end
        if self.slider.value > t_end:
            self.slider.value = t_end
        for s in SIDES:
            src = self.sources[s]
            view = views.get(s)
            xy = view.crane_xy if view is not None else None
            if xy is None or view.scenario is None:
                src["frames"].data = {"x": np.zeros(0), "y": np.zeros(0)}
                _set_if_changed(src["ghost"], _empty())
                _set_if_changed(src["drum"], {"x": [], "y": [], "r": []})
                continue
            src["frames"].data = {"x": xy[:, :, 0].ravel(), "y": xy[:, :, 1].ravel()}
            plant = view.scenario.plant
            ref = view.result.ref
            if all(map(math.isfinite, ref)):
                _set_if_changed(src["ghost"], crane_shapes(plant, ref, _GHOST))
            from telecrane.crane.geometry import DRUM_CENTRE

            drum = {"x": [DRUM_CENTRE[0]], "y": [DRUM_CENTRE[1]], "r": [plant.Rh]}
            _set_if_changed(src["drum"], drum)


def _set_if_changed(source: Any, data: dict[str, list]) -> None:
    """Replace ``source.data`` only if it differs (an unchanged shape is not sent again)."""
    if dict(source.data) != data:
        source.data = data
