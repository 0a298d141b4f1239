"""Short text and HTML representations of scenarios (``repr`` and Jupyter's ``_repr_html_``).

A resolved :class:`telecrane.scenario.Scenario` holds two full parameter sets, the model
readings, the controller's tables and the disturbances: its field-by-field dataclass repr is
thousands of characters. Here each nested dataclass is shown by the fields that differ from
its class's defaults (``WindPulse(qw=300.0)``; ``WindPulse()`` when none differ), and the text
repr lists only the top-level fields that differ from a default ``Scenario``, beside the name,
the controller and the time grid.
"""

from __future__ import annotations

import dataclasses
import html
from typing import Any

import numpy as np

__all__ = ["brief", "scenario_html", "scenario_repr"]

#: Shown in the text repr even at their default value.
_ALWAYS = ("name", "controller", "Ts", "t_end", "mode")


def _equal(a: Any, b: Any) -> bool:
    try:
        return bool(np.array_equal(np.asarray(a, dtype=object), np.asarray(b, dtype=object)))
    except (TypeError, ValueError):
        return a == b


def _value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, tuple | list) and len(v) > 6:
        return f"[{len(v)} values]"
    if isinstance(v, tuple | list):
        return "(" + ", ".join(_value(x) for x in v) + ")"
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return brief(v)
    return repr(v)


def _default_of(obj: Any) -> Any:
    try:
        return type(obj)()
    except Exception:  # a class without full defaults: show every field
        return None


def changed_fields(obj: Any, default: Any = None) -> dict[str, Any]:
    """The fields of dataclass ``obj`` whose values differ from ``default``'s (or all)."""
    default = _default_of(obj) if default is None else default
    out = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if default is None or not _equal(v, getattr(default, f.name)):
            out[f.name] = v
    return out


def brief(obj: Any) -> str:
    """``ClassName(field=value, ...)`` with only the fields that differ from the defaults."""
    changed = changed_fields(obj)
    if hasattr(obj, "alpha"):  # a controller's order is the first thing a reader looks for
        changed = {"alpha": obj.alpha, **changed}
    return (
        f"{type(obj).__name__}(" + ", ".join(f"{k}={_value(v)}" for k, v in changed.items()) + ")"
    )


def _field_text(scn: Any, name: str) -> str:
    v = getattr(scn, name)
    if name in ("x0", "ref") and v is None:
        return "the paper's"
    if name == "uncertainty" and not v:
        return "none"
    if v is None:
        return "none"
    if name in ("plant", "nominal"):
        changed = changed_fields(v)
        if not changed:
            return "Table 1"
        return "Table 1 with " + ", ".join(f"{k}={_value(x)}" for k, x in changed.items())
    return _value(v)


def scenario_repr(scn: Any) -> str:
    """``Scenario(name=..., controller=NFOCConfig(alpha=0.9), ..., mode='sampled')``."""
    default = _default_of(scn)
    parts = []
    for f in dataclasses.fields(scn):
        v = getattr(scn, f.name)
        if f.name in _ALWAYS or default is None or not _equal(v, getattr(default, f.name)):
            parts.append(f"{f.name}={_value(v)}")
    return f"{type(scn).__name__}(" + ", ".join(parts) + ")"


def scenario_html(scn: Any) -> str:
    """A two-column HTML table of the scenario: the fields of the text repr (those that differ
    from a default ``Scenario``, with name, controller, time grid and mode) plus the plant and
    the disturbances, nested dataclasses in brief; one last row names the fields at default."""
    default = _default_of(scn)
    shown, rest = [], []
    for f in dataclasses.fields(scn):
        keep = f.name in (*_ALWAYS, "plant", "wind", "faults") or default is None
        keep = keep or not _equal(getattr(scn, f.name), getattr(default, f.name))
        (shown if keep else rest).append(f.name)
    rows = "".join(
        f"<tr><th>{html.escape(n)}</th><td>{html.escape(_field_text(scn, n))}</td></tr>"
        for n in shown
    )
    if rest:
        rows += f"<tr><th>at default</th><td>{html.escape(', '.join(rest))}</td></tr>"
    title = html.escape(f"{type(scn).__name__} {scn.name!r}")
    return f"<table><caption><b>{title}</b></caption>{rows}</table>"
