"""The explorer page: a Bokeh document with the controls, the plots and their callbacks.

:func:`app` fills one Bokeh document (one browser tab, or one Jupyter output cell): it reads the
setting from the URL query string, builds the widgets of :mod:`telecrane.explore.settings`, and
on every change (debounced, except a released slider) hands the setting to a
:class:`~telecrane.explore.compute.LatestRunner` (worker threads: the event loop never waits
for a simulation, a newer setting replaces an older one that has not started, and a run that
became stale is not drawn) and, when the fresh result arrives, redraws everything in one
combined document change.

The page exposes a few named models for tests and scripts: ``series`` (the plotted columns
of both sides, :func:`~telecrane.explore.compute.page_columns`), ``targets`` (the target
lines), ``ranges`` (the value range of each plot), ``metrics`` (the table's columns with
full-precision floats), ``toml`` (the scenario files offered for download),
``frames_a``/``frames_b`` (the crane's polylines), ``status`` (the messages), ``run_counter``
(the number of redraws and each side's run time) and ``url_state`` (the query string written
into the address bar).
"""

from __future__ import annotations

import html
import logging
import math
from functools import partial
from typing import Any

from telecrane.errors import ConfigError
from telecrane.explore import compute, crane_view
from telecrane.explore.crane_view import widget_tag
from telecrane.explore.settings import (
    MAIN_GAINS,
    SHARED,
    SIDES,
    TS_CHOICES_MS,
    TS_KEY,
    format_gains,
    parse_query,
    to_query,
    update_value,
)

__all__ = ["DEBOUNCE_MS", "app"]

#: Delay between the last change and the start of a run [ms] (changes inside it coalesce).
DEBOUNCE_MS = 60
_COLORS = {"a": "#1f77b4", "b": "#e6550d"}
_TITLES = {
    "phi": "drum angle phi [rad]",
    "psi": "luff angle psi [deg]",
    "q": "boom extension q [m]",
    "s": "rope length s [m]",
    "theta": "swing angle theta [deg]",
    "Mh": "drum torque Mh [N m]",
    "Fl": "luffing force Fl [N]",
    "Fe": "extension force Fe [N]",
    "Lhat_phi": "estimate Lhat_phi [N m]",
    "Lhat_psi": "estimate Lhat_psi [N m]",
    "Lhat_q": "estimate Lhat_q [N]",
}
_DOWNLOAD_JS = """
const text = toml.data[side][0];
if (!text) { return; }
const blob = new Blob([text], {type: "application/toml"});
const link = document.createElement("a");
link.href = URL.createObjectURL(blob);
link.download = toml.data[side + "_name"][0];
document.body.appendChild(link);
link.click();
link.remove();
"""
#: Width of the value axes' tick labels [characters] (shorter ones are padded on the left).
TICK_CHARS = 8
# y tick labels: up to 6 significant digits (no float noise), exponent form for large or small
# magnitudes, padded to TICK_CHARS characters
_TICK_JS = f"""
const big = Math.max(...ticks.map(Math.abs));
let s;
if (tick === 0) {{
  s = "0";
}} else if (big >= 1e5 || big < 1e-3) {{
  s = tick.toExponential(2).replace(/\\.?0+e/, "e");
}} else {{
  s = String(Number(tick.toPrecision(6)));
}}
return s.padStart({TICK_CHARS}, " ");
"""
# the value range of each plot from the "ranges" table; sync: false, as the server sent it
_RANGES_JS = """
const d = table.data;
for (let i = 0; i < d.plot.length; i++) {
  const r = ranges[names.indexOf(d.plot[i])];
  const lo = d.start[i], hi = d.end[i];
  r.setv({start: lo, end: hi, reset_start: lo, reset_end: hi}, {sync: false});
}
"""
# hold or release the rendering of the time plots in the browser only (sync: false)
_HOLD_JS = """
for (const p of plots) {
  if (p.hold_render !== hold) { p.setv({hold_render: hold}, {sync: false}); }
}
"""
_URL_JS = """
const q = cb_obj.data.query[0];
window.history.replaceState(null, "", window.location.pathname + (q ? "?" + q : ""));
"""


def _query_args(doc: Any) -> dict[str, Any]:
    ctx = getattr(doc, "session_context", None)
    request = getattr(ctx, "request", None) if ctx is not None else None
    args = getattr(request, "arguments", None) if request is not None else None
    return dict(args or {})


class _Explorer:
    """The state of one page: its setting, widgets, data sources and runner."""

    def __init__(self, doc: Any) -> None:
        self.doc = doc
        self.setting, self.url_errors = parse_query(_query_args(doc))
        self.views: dict[str, compute.SideView] = {}
        self._syncing = False
        self._timer: Any = None
        self._play: Any = None
        self.runner = compute.LatestRunner(compute.run_pair, self._deliver)
        self._build()
        self._launch()

    # ------------------------------------------------------------------ widgets
    def _build(self) -> None:
        from bokeh.layouts import column, row
        from bokeh.models import ColumnDataSource, CustomJS, Div

        # a fixed height: a longer message never moves the page below it
        self.status = Div(text="", width=1100, height=66, styles={"overflow-y": "auto"},
                          **widget_tag("status"))  # fmt: skip
        # view-less models (no DOM, no layout): a Div's text change re-renders it and makes
        # BokehJS recompute the layout of its whole root
        self.counter = ColumnDataSource(data=_counter_data(0, {}), name="run_counter")
        self.url_state = ColumnDataSource(data={"query": [to_query(self.setting)]},
                                          name="url_state")  # fmt: skip
        self.url_state.js_on_change("data", CustomJS(code=_URL_JS))
        sides = row(*(self._side_controls(s) for s in SIDES))
        shared = self._shared_controls()
        self.crane = crane_view.CraneView(self.doc, self._t_end())
        plots = self._time_plots()
        header = Div(
            text=(
                "<h2 style='margin:4px 0'>telecrane explore</h2><div>Telescopic crane, "
                "closed loop (Tuan &amp; Duong 2022, Section 4.1). Move a control: both "
                "controllers rerun (compiled engine) and every plot is redrawn. The address "
                "bar carries the setting.</div>"
            ),
            width=1100,
        )
        controls = column(sides, shared, width=420)
        right = column(row(self.crane.layout, self._metrics_table()), plots)
        # two layout roots, shown one below the other: a new message re-lays out the first
        # (header and status) only, never the plots
        self.doc.add_root(column(header, self.status, name="head"))
        self.doc.add_root(row(controls, right, name="body"))
        for model in (self.ranges, self.counter, self.url_state):  # not referenced by a view
            self.doc.add_root(model)
        self.doc.title = "telecrane explore"
        self._show_status(running=True)

    def _side_controls(self, side: str) -> Any:
        from bokeh.layouts import column
        from bokeh.models import Button, CustomJS, Div, Select, Slider, TextInput

        from telecrane.controllers import CONTROLLERS

        name = side.upper()
        sel = Select(
            title=f"controller {name}", options=list(CONTROLLERS), width=195,
            value=self.setting[f"{side}.controller"], **widget_tag(f"{side}_controller"),
        )  # fmt: skip
        sel.on_change("value", partial(self._on_widget, f"{side}.controller"))
        alpha = Slider(
            title=f"alpha {name}", start=0.5, end=1.0, step=0.01, **widget_tag(f"{side}_alpha"),
            value=self.setting[f"{side}.alpha"], width=195,
        )  # fmt: skip
        alpha.on_change("value_throttled", partial(self._on_widget, f"{side}.alpha"))
        gains = [TextInput(width=195, **widget_tag(f"{side}_gain{i}")) for i in range(2)]
        for i, g in enumerate(gains):
            g.on_change("value", partial(self._on_gain, side, i))
        download = Button(label=f"Download scenario {name} (TOML)", width=195,
                          **widget_tag(f"{side}_download"))  # fmt: skip
        download.js_on_click(CustomJS(args={"toml": self._toml_source(), "side": side},
                                      code=_DOWNLOAD_JS))  # fmt: skip
        widgets = {"controller": sel, "alpha": alpha, "gains": gains, "download": download}
        setattr(self, f"_w_{side}", widgets)
        self._sync_side(side)
        head = Div(text=f"<b style='color:{_COLORS[side]}'>Controller {name}</b>")
        return column(head, sel, alpha, *gains, download, width=205)

    def _toml_source(self) -> Any:
        from bokeh.models import ColumnDataSource

        if not hasattr(self, "toml"):
            data = {k: [""] for s in SIDES for k in (s, f"{s}_name")}
            self.toml = ColumnDataSource(data=data, name="toml")
        return self.toml

    def _shared_controls(self) -> Any:
        from bokeh.layouts import column
        from bokeh.models import Div, Select, Slider

        items: list[Any] = [Div(text="<b>Scenario (both controllers)</b>")]
        self._w_shared: dict[str, Any] = {}
        for c in SHARED:
            s = Slider(
                title=f"{c.label} [{c.unit}]", start=c.lo, end=c.hi, step=c.step,
                value=self.setting[c.key], width=400, **widget_tag(c.key.replace(".", "_")),
            )  # fmt: skip
            s.on_change("value_throttled", partial(self._on_widget, c.key))
            self._w_shared[c.key] = s
            items.append(s)
        ts = Select(
            title="controller period Ts [ms]", options=[f"{v:g}" for v in TS_CHOICES_MS],
            value=f"{self.setting[TS_KEY]:g}", width=400, **widget_tag("Ts_ms"),
        )  # fmt: skip
        ts.on_change("value", partial(self._on_widget, TS_KEY))
        self._w_shared[TS_KEY] = ts
        items.append(ts)
        return column(*items)

    def _sync_side(self, side: str) -> None:
        """Widgets of a side from the setting (after a controller change or at start)."""
        w = getattr(self, f"_w_{side}")
        ctrl = self.setting[f"{side}.controller"]
        self._syncing = True
        try:
            w["alpha"].disabled = not self._has_alpha(ctrl)
            for i, g in enumerate(w["gains"]):
                names = MAIN_GAINS[ctrl]
                g.visible = i < len(names)
                if i < len(names):
                    g.title = f"{ctrl} {names[i]} (Table 2; comma-separated)"
                    g.value = format_gains(self.setting[f"{side}.{names[i]}"])
        finally:
            self._syncing = False

    @staticmethod
    def _has_alpha(ctrl: str) -> bool:
        from telecrane.controllers import make_config

        return hasattr(make_config(ctrl), "alpha")

    def _metrics_table(self) -> Any:
        from bokeh.models import ColumnDataSource, DataTable, TableColumn

        cols = ["metric", "output", "unit", *SIDES, *(f"{s}_text" for s in SIDES)]
        self.metrics = ColumnDataSource(data={c: [] for c in cols}, name="metrics")
        columns = [
            TableColumn(field="metric", title="metric", width=70),
            TableColumn(field="output", title="output", width=70),
            TableColumn(field="unit", title="unit", width=80),
            *(TableColumn(field=f"{s}_text", title=f"controller {s.upper()}", width=140)
              for s in SIDES),
        ]  # fmt: skip
        return DataTable(
            source=self.metrics, columns=columns, width=500, height=330, index_position=None,
            name="metrics_table",
        )  # fmt: skip

    def _time_plots(self) -> Any:
        from bokeh.layouts import column, row
        from bokeh.models import ColumnDataSource, CustomJS, CustomJSTickFormatter, Range1d, Span
        from bokeh.plotting import figure

        empty = {s: compute.SideView(s, "invalid", "") for s in SIDES}
        self.series = ColumnDataSource(data=compute.page_columns(empty), name="series")
        self.targets = ColumnDataSource(data=compute.target_columns(empty), name="targets")
        # one fixed time axis for all plots (0 .. t_end): a shared DataRange1d would be
        # recomputed over every line of every plot by each plot on each redraw
        t_end = self._t_end()
        self.x_range = Range1d(0.0, t_end, reset_start=0.0, reset_end=t_end)
        outputs = {n for n, *_ in compute.OUTPUTS}
        figs = []
        # the value ranges travel with the data as one small table (compute.plot_ranges)
        # that a CustomJS applies in the browser before the plots paint: one message instead
        # of four property changes per plot, and no second paint for a range BokehJS computed
        y_ranges = {n: Range1d(0.0, 1.0, reset_start=0.0, reset_end=1.0) for n in compute.PLOTTED}
        self.ranges = ColumnDataSource(data={"plot": [], "start": [], "end": []}, name="ranges")
        apply_ranges = CustomJS(
            args={"table": self.ranges, "names": list(y_ranges), "ranges": list(y_ranges.values())},
            code=_RANGES_JS,
        )  # fmt: skip
        self.ranges.js_on_change("data", apply_ranges)
        # and when the page has loaded the document: a first run that ended before the
        # browser fetched the document arrives as its initial state, not as a change
        self.doc.js_on_event("document_ready", apply_ranges)
        for name in compute.PLOTTED:
            f = figure(
                title=_TITLES[name], width=360, height=210, tools="pan,box_zoom,wheel_zoom,"
                "reset,save", x_axis_label="t [s]", name=f"plot_{name}",
                toolbar_location="above", min_border_left=80, x_range=self.x_range,
                y_range=y_ranges[name],
            )  # fmt: skip
            # tick labels of one width (monospace, padded): new values do not resize the
            # axis, so a redraw repaints the plot without recomputing the page's layout
            f.yaxis.formatter = CustomJSTickFormatter(code=_TICK_JS)
            f.yaxis.major_label_text_font = "monospace"
            for s in SIDES:
                f.line(f"t_{s}", f"{name}_{s}", source=self.series, color=_COLORS[s],
                       line_width=1.5)  # fmt: skip
                if name in outputs:
                    f.line(f"t_{s}", f"{name}_target_{s}", source=self.targets, color=_COLORS[s],
                           line_dash="dashed", line_alpha=0.7)  # fmt: skip
            f.toolbar.autohide = True
            if name == "phi":
                _legend(f)
            span = Span(location=0.0, dimension="height", line_color="gray", line_dash="dotted")
            f.add_layout(span)
            self.crane.slider.js_link("value", span, "location")
            figs.append(f)
        self._hold_plots_during_redraw(figs)
        # rows of figures (a GridPlot nested in this layout collapses in Bokeh 3.9)
        return column(*(row(*figs[i : i + 3]) for i in range(0, len(figs), 3)))

    def _hold_plots_during_redraw(self, figs: list[Any]) -> None:
        """Paint each plot once per redraw, after the last of its messages has arrived.

        Bokeh sends every changed property as its own websocket message, and the browser
        paints between messages: without a hold, a plot would paint for the new series, then
        again for its targets and its range. The series (the redraw's first change) holds
        the plots' rendering in the browser; the counter and the status (its last) release it.
        """
        from bokeh.models import CustomJS

        self.series.js_on_change("data", CustomJS(args={"plots": figs, "hold": True},
                                                  code=_HOLD_JS))  # fmt: skip
        release = CustomJS(args={"plots": figs, "hold": False}, code=_HOLD_JS)
        self.counter.js_on_change("data", release)
        self.status.js_on_change("text", release)

    # ---------------------------------------------------------------- callbacks
    def _t_end(self) -> float:
        return float(self.setting["t_end"])

    def _on_widget(self, key: str, attr: str, old: Any, new: Any) -> None:
        if self._syncing:
            return
        try:
            update_value(self.setting, key, new)
        except ConfigError as exc:
            self._show_status(error=str(exc))
            return
        if key.endswith(".controller"):
            self._sync_side(key.partition(".")[0])
        # a released slider (value_throttled) is the end of a gesture: it runs at once;
        # typed values and menus coalesce over the debounce
        self._schedule(immediate=attr == "value_throttled")

    def _on_gain(self, side: str, i: int, attr: str, old: Any, new: Any) -> None:
        names = MAIN_GAINS[self.setting[f"{side}.controller"]]
        if self._syncing or i >= len(names):
            return
        self._on_widget(f"{side}.{names[i]}", attr, old, new)

    def _schedule(self, immediate: bool = False) -> None:
        """Debounce: (re)start the short timer after which the latest setting runs.

        ``immediate``: cancel the timer and run now (the runner still runs the latest
        setting only, after the run in flight).
        """
        self.url_errors = []
        self.url_state.data = {"query": [to_query(self.setting)]}
        if self._timer is not None:
            try:
                self.doc.remove_timeout_callback(self._timer)
            except ValueError:  # it has already fired
                pass
            self._timer = None
        if immediate:
            self._launch()
        else:
            self._timer = self.doc.add_timeout_callback(self._launch, DEBOUNCE_MS)

    def _launch(self) -> None:
        self._timer = None
        self._show_status(running=True)
        self.runner.submit(dict(self.setting))

    def _deliver(self, setting: dict, views: Any) -> None:
        # called in a worker thread; the document may only change on its event loop
        try:
            self.doc.add_next_tick_callback(partial(self._apply, setting, views))
        except Exception:  # the session has closed: nothing to draw on
            pass

    def _apply(self, setting: dict, views: Any) -> None:
        if isinstance(views, Exception):
            views = {
                s: compute.SideView(s, "invalid", f"internal error ({type(views).__name__}): "
                                    f"{views}")
                for s in SIDES
            }  # fmt: skip
        self.views = views
        self.doc.hold("combine")
        try:
            series, targets = compute.page_columns(views), compute.target_columns(views)
            self.series.data = series
            self.targets.data = targets
            ranges = compute.plot_ranges(series, targets)
            self.ranges.data = {
                "plot": list(ranges),
                "start": [lo for lo, _ in ranges.values()],
                "end": [hi for _, hi in ranges.values()],
            }
            t_end = float(setting["t_end"])
            if self.x_range.reset_end != t_end:
                self.x_range.update(start=0.0, end=t_end, reset_start=0.0, reset_end=t_end)
            self.metrics.data = compute.metric_rows(views)
            self.toml.data = {
                k: [v]
                for s in SIDES
                for k, v in ((s, views[s].toml), (f"{s}_name", f"telecrane-explore-{s}.toml"))
            }
            self.crane.update(views, t_end)
            self.counter.data = _counter_data(self.counter.data["runs"][0] + 1, views)
            self._show_status()
        except Exception as exc:  # a redraw that fails is a bug: one line, never a blank page
            logging.getLogger("telecrane.explore").exception("explore: the redraw failed")
            self._show_status(error=f"internal error while drawing ({type(exc).__name__}): {exc}")
        finally:
            self.doc.unhold()

    def _show_status(self, running: bool = False, error: str | None = None) -> None:
        lines = []
        if error is not None:
            lines.append(f"<span style='color:#b00'>refused: {html.escape(error)}</span>")
        for e in self.url_errors:
            lines.append(f"<span style='color:#b00'>{html.escape(e)}</span>")
        for s in SIDES:
            v = self.views.get(s)
            if v is None:
                continue
            color = "#070" if v.status == "ok" else "#b00"
            took = f" ({v.seconds:.2f} s)" if math.isfinite(v.seconds) else ""
            lines.append(
                f"<span style='color:{color}'><b>{html.escape(v.label)}</b>: {v.status}: "
                f"{html.escape(v.message)}{took}</span>"
            )
        if running:
            lines.append("<i>running ...</i>")
        self.status.text = "<br>".join(lines)


def _legend(fig: Any) -> None:
    """The legend of the first plot, drawn from glyphs of their own (without data).

    A legend item that names a plotted line re-renders (rebuilds its DOM) whenever the
    line's data change; these stand-ins never change, so the legend is built once.
    """
    from bokeh.models import ColumnDataSource

    blank = ColumnDataSource(
        data={"x": [math.nan], "y": [math.nan]}
    )  # one row: drawn in the legend
    for s in SIDES:
        fig.line("x", "y", source=blank, color=_COLORS[s], line_width=1.5,
                 legend_label=f"controller {s.upper()}")  # fmt: skip
    fig.line("x", "y", source=blank, color="#555555", line_dash="dashed", line_alpha=0.7,
             legend_label="target")  # fmt: skip
    fig.legend.location = "bottom_right"


def _counter_data(runs: int, views: Any) -> dict[str, list]:
    """``run_counter``: the number of redraws and each side's run time [s] (NaN: none)."""
    out: dict[str, list] = {"runs": [runs]}
    for s in SIDES:
        v = views.get(s)
        out[f"seconds_{s}"] = [float(v.seconds) if v is not None else math.nan]
    return out


def app(doc: Any) -> None:
    """Fill a Bokeh document with the explorer (a Bokeh ``FunctionHandler`` callable).

    Runs under ``telecrane explore`` (:func:`telecrane.explore.serve`) or in Jupyter::

        from bokeh.io import output_notebook, show
        from telecrane.explore import app
        output_notebook()
        show(app)  # a Bokeh server inside the kernel; the same page in the cell
    """
    _Explorer(doc)
