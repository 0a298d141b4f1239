"""Views of a :class:`telecrane.results.SimulationResult`: xarray/NetCDF and the HTML repr.

Private; the public entry points are ``SimulationResult.to_xarray``, ``from_xarray``,
``to_netcdf`` and ``_repr_html_``.
"""

from __future__ import annotations

import html
import json
import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

    from telecrane.results import SimulationResult

_XARRAY_HINT = (
    "xarray is needed for to_xarray/NetCDF output: pip install 'telecrane[netcdf]' "
    "(or pip install xarray)"
)


def import_xarray():
    """xarray, or ImportError with the install hint."""
    try:
        import xarray
    except ImportError as exc:
        raise ImportError(_XARRAY_HINT) from exc
    return xarray


def _attr(v: Any) -> Any:
    """A NetCDF3-safe attribute value (str, float, int; NaN kept; None -> '')."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return int(v)
    return v


def to_xarray(res: SimulationResult) -> xr.Dataset:
    """The dataset of :meth:`SimulationResult.to_xarray` (see there)."""
    xr = import_xarray()
    from telecrane.results import COLUMN_DESCRIPTIONS, TIMESERIES_COLUMNS

    frame = res.to_frame()
    coords = {
        "time": (
            "time",
            res.t.copy(),
            {
                "units": "s",
                "long_name": COLUMN_DESCRIPTIONS["t"],
                "standard_name": "time",
                "axis": "T",
            },
        )
    }
    data_vars = {
        name: (
            "time",
            frame[name].to_numpy(),
            {"units": res.units[name], "long_name": COLUMN_DESCRIPTIONS[name]},
        )
        for name in TIMESERIES_COLUMNS[1:]
    }
    attrs = {
        "Conventions": "CF-1.8",
        "title": f"telecrane closed-loop run {res.scenario.get('name', '?')!s}",
        "source": "telecrane.simulate",
        "status": res.status,
        "message": res.message,
        "t_fail": float(res.t_fail),
        "ref": np.asarray(res.ref, dtype=float),
        "engine": res.engine,
        # not "mode": scipy's NetCDF writer keeps global attributes as attributes of its file
        # object, whose own `mode` the name would overwrite
        "simulation_mode": res.mode,
        "wall_time": float(res.wall_time),
        "setup_time": float(res.setup_time),
        "scenario": json.dumps(res.scenario),
    }
    return xr.Dataset(data_vars, coords=coords, attrs={k: _attr(v) for k, v in attrs.items()})


def from_xarray(cls: type[SimulationResult], ds: xr.Dataset) -> SimulationResult:
    """The inverse of :func:`to_xarray` (a dataset written by ``to_netcdf`` and read back)."""
    from telecrane.results import E_NAMES, INPUT_NAMES, LHAT_NAMES, STATE_NAMES

    def cols(names):
        return np.column_stack([np.asarray(ds[n].values, dtype=float) for n in names])

    a = ds.attrs
    scenario = json.loads(a["scenario"]) if a.get("scenario") else {}
    return cls(
        t=np.asarray(ds["time"].values, dtype=float),
        x=cols(STATE_NAMES),
        u=cols(INPUT_NAMES),
        ref=np.asarray(a["ref"], dtype=float).reshape(5),
        e=cols(E_NAMES),
        Lhat=cols(LHAT_NAMES),
        status=str(a.get("status", "")),
        message=str(a.get("message", "")),
        t_fail=float(a.get("t_fail", math.nan)),
        scenario=scenario,
        engine=str(a.get("engine", "")),
        mode=str(a.get("simulation_mode", "")),
        wall_time=float(a.get("wall_time", math.nan)),
        setup_time=float(a.get("setup_time", math.nan)),
    )


# ----------------------------------------------------------------------------- HTML
def _scenario_rows(scn: dict) -> list[tuple[str, str]]:
    """The handful of scenario fields a reader wants first."""
    if not isinstance(scn, dict) or not scn:
        return []
    ctrl = scn.get("controller") or {}
    label = str(ctrl.get("name", "?")) if isinstance(ctrl, dict) else "?"
    if isinstance(ctrl, dict) and "alpha" in ctrl:
        label += f", alpha = {ctrl['alpha']:g}"
    dist = [k for k in ("wind", "faults") if scn.get(k)]
    rows = [
        ("name", str(scn.get("name", "?"))),
        ("controller", label),
        ("disturbances", " + ".join(dist) if dist else "none"),
        ("uncertainty", json.dumps(scn.get("uncertainty") or {})),
    ]
    for key, unit in (("Ts", "s"), ("t_end", "s"), ("substeps", ""), ("store_every", "")):
        v = scn.get(key)
        if isinstance(v, int | float) and not isinstance(v, bool):
            rows.append((key, f"{v:g} {unit}".strip()))
    rows += [("mode", str(scn.get("mode", "?"))), ("seed", str(scn.get("seed", "?")))]
    return rows


def _metrics_table(res: SimulationResult) -> str:
    if not res.ok or res.n < 2:
        return ""
    from telecrane.metrics import output_metrics  # metrics read results; only the repr asks

    try:
        om = output_metrics(res)
    except (ValueError, KeyError):
        return ""
    units = om.attrs.get("units", {})
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in om.columns)
    body = []
    for m in om.index:
        cells = "".join(
            f"<td>{float(om.loc[m, o]):.4g} {html.escape(units.get(m, {}).get(o, ''))}</td>"
            for o in om.columns
        )
        body.append(f"<tr><th>{html.escape(str(m))}</th>{cells}</tr>")
    return (
        f"<table><thead><tr><th>metric</th>{head}</tr></thead>"
        f"<tbody>{''.join(body)}</tbody></table>"
    )


def repr_html(res: SimulationResult) -> str:
    """Status, message, metrics with units and the scenario summary, as small HTML tables."""
    colour = "#1a7f37" if res.ok else "#cf222e"
    t_last = f"{res.t[-1]:g}" if res.n else "-"
    head = (
        f"<b>SimulationResult</b> <span style='color:{colour};font-weight:bold'>"
        f"{html.escape(res.status)}</span>: {html.escape(res.message)}<br>"
        f"{res.n} samples, t = [0, {t_last}] s, engine {html.escape(res.engine)}, "
        f"mode {html.escape(res.mode)}, loop {res.wall_time:.3g} s"
    )
    scn = "".join(
        f"<tr><th style='text-align:left'>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
        for k, v in _scenario_rows(res.scenario)
    )
    parts = [f"<div class='telecrane-result'>{head}", _metrics_table(res)]
    if scn:
        parts.append(f"<details><summary>scenario</summary><table>{scn}</table></details>")
    parts.append("</div>")
    return "".join(parts)
