"""Performance metrics of a closed-loop run, with their definitions.

The paper (Tables 3-4) reports overshoot, settling time, steady-state error and deviations
under wind and faults without defining them; the definitions used here are
stated in :data:`DEFINITIONS` and in each function (units: docs/model.md#item-27).
This module only *reads* results (:class:`telecrane.results.SimulationResult` or plain arrays).

For an output ``y`` (one of ``psi, q, s, theta``) with start value ``y0 = y(0)``, target ``yd``
and step ``dy = yd - y0``:

- ``Mp``: overshoot beyond the target in the direction of the step, in % of ``|dy|``:
  ``100 max(0, max_t sign(dy) (y(t) - yd)) / |dy|`` (psi, q, s). For the swing ``theta``
  (target 0, no step) ``Mp`` is the peak ``max_t |theta(t)|`` in degrees.
- ``ts``: the time from which the output stays inside the band ``|y - yd| < 0.02 |dy|``
  (theta: 2 % of its peak): the sample after the last one with ``|y - yd| >= band``; 0 if it
  never leaves the band, ``inf`` if it is still outside at the last sample (not settled within
  the run). Resolution: one sample. (The same convention as python-control's ``step_info``.)
- ``ess``: ``|y(T_end) - yd|``, degrees for angles, metres for lengths.
- ``IAE``: ``int_0^T |y - yd| dt`` (trapezoid), deg s or m s.
- ``Aw``: ``max_{t >= 20 s} |y_wind - y_nominal|`` (same controller with and without the wind
  pulse); ``Af``: ``max_{t >= 25 s} |y_wind+faults - y_wind|`` (degrees / metres).

Why not python-control's ``step_info``: it measures overshoot and settling against the final
value and never subtracts the initial value, which is wrong for a 30 deg -> 60 deg luff.

Input metrics (per input ``Mh, Fl, Fe``): the peak ``max |u|``, the effort
``sqrt(mean((u - u(0))^2))`` (RMS departure from the initial holding input; the static load
would otherwise dominate) and a chattering index (total variation per second,
``sum |u_{k+1} - u_k| / T``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from telecrane.results import INPUT_NAMES, OUTPUT_NAMES, STATE_NAMES, SimulationResult
from telecrane.signals import chattering_index

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "DEFINITIONS",
    "OUTPUT_METRICS",
    "chattering_index",
    "disturbance_deviation",
    "iae",
    "input_metrics",
    "max_deviation",
    "output_metrics",
    "overshoot",
    "settling_time",
    "steady_state_error",
    "summary",
]

#: Band of the settling time, as a fraction of the step (:data:`DEFINITIONS`).
BAND = 0.02

#: The metric rows of :func:`output_metrics`.
OUTPUT_METRICS = ("Mp", "ts", "ess", "IAE")

#: Definition of every metric this module computes (printed beside every table).
DEFINITIONS: dict[str, str] = {
    "Mp": (
        "overshoot beyond the target in the direction of the step, in % of the step |yd - y0| "
        "(psi, q, s); for theta (target 0) the peak |theta| in deg"
    ),
    "ts": (
        "time from which the output stays inside a band of 2 % of the step around the target "
        "(theta: 2 % of its peak); 0 if never outside, inf if outside at the end"
    ),
    "ess": "|y(T_end) - yd|, deg for psi and theta, m for q and s",
    "IAE": "integral of |y - yd| over the run (trapezoid), deg s or m s",
    "Aw": "max over t >= 20 s of |y_wind - y_nominal| (same controller), deg or m",
    "Af": "max over t >= 25 s of |y_wind+faults - y_wind| (same controller), deg or m",
    "peak": "max |u| over the run, N m or N",
    "effort": "RMS of u(t) - u(0) over the run (departure from the holding input), N m or N",
    "chattering": "total variation of u per second, sum |u_k+1 - u_k| / T, N m/s or N/s",
}

_ANGLES = {"phi", "psi", "theta"}


def _is_angle(name: str) -> bool:
    return name in _ANGLES


def _scale(name: str) -> float:
    """Factor from SI to the reporting unit (rad -> deg for angles)."""
    return 180.0 / math.pi if _is_angle(name) else 1.0


def _unit(name: str, metric: str) -> str:
    base = "deg" if _is_angle(name) else "m"
    if metric == "Mp":
        return "deg" if name == "theta" else "%"
    if metric == "ts":
        return "s"
    if metric == "IAE":
        return f"{base} s"
    return base


def _as_1d(y, what: str) -> np.ndarray:
    arr = np.asarray(y, dtype=np.float64)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{what}: expected a non-empty 1-D array, got shape {arr.shape}")
    return arr


def overshoot(y, target: float, start: float | None = None) -> float:
    """Overshoot beyond ``target`` in % of the step ``target - start``.

    ``Mp = 100 max(0, max_t sign(dy) (y(t) - target)) / |dy|`` with ``dy = target - start``
    (``start`` defaults to ``y[0]``). A zero step has no relative overshoot: ``ValueError``
    (use the peak ``max |y|`` for an output regulated at its start, as for the swing).
    """
    y = _as_1d(y, "overshoot")
    y0 = float(y[0]) if start is None else float(start)
    dy = float(target) - y0
    if dy == 0.0:
        raise ValueError(
            "overshoot: the step target - start is zero, so a relative overshoot is undefined; "
            "use the peak max|y| for a regulated output"
        )
    excess = np.max(np.sign(dy) * (y - target))
    return 100.0 * max(0.0, float(excess)) / abs(dy)


def settling_time(t, y, target: float, band: float) -> float:
    """Time from which ``|y - target| < band`` holds to the end of the signal.

    That is the sample after the last one with ``|y - target| >= band``: 0 if there is none,
    ``inf`` if the last sample is outside (the signal has not settled within its duration).

    Parameters
    ----------
    t, y : array_like, shape (n,)
        Sample times [s] and the output.
    target : float
        The value the output settles to.
    band : float
        Absolute half-width of the band (e.g. ``0.02 |step|``), > 0.
    """
    t = _as_1d(t, "settling_time t")
    y = _as_1d(y, "settling_time y")
    if t.shape != y.shape:
        raise ValueError(f"settling_time: t and y differ in shape: {t.shape} vs {y.shape}")
    if not band > 0:
        raise ValueError(f"settling_time: expected a band > 0, got {band!r}")
    outside = np.flatnonzero(np.abs(y - target) >= band)
    if outside.size == 0:
        return 0.0
    j = int(outside[-1])
    if j == y.size - 1:
        return math.inf
    return float(t[j + 1])


def steady_state_error(y, target: float) -> float:
    """``|y(T_end) - target|`` (the last sample), in the units of ``y``."""
    y = _as_1d(y, "steady_state_error")
    return abs(float(y[-1]) - float(target))


def iae(t, y, target: float) -> float:
    """Integral of the absolute error ``int |y - target| dt`` by the trapezoid rule."""
    t = _as_1d(t, "iae t")
    y = _as_1d(y, "iae y")
    err = np.abs(y - target)
    if t.size < 2:
        return 0.0
    return float(np.sum(0.5 * (err[1:] + err[:-1]) * np.diff(t)))


def max_deviation(t, y, y_ref, t_from: float) -> float:
    """``max_{t >= t_from} |y - y_ref|`` over samples shared by both signals.

    ``y`` and ``y_ref`` are sampled on the same grid ``t``; if one is shorter (a diverged run),
    the common prefix is used. NaN if no sample has ``t >= t_from``.
    """
    t = _as_1d(t, "max_deviation t")
    y = _as_1d(y, "max_deviation y")
    y_ref = _as_1d(y_ref, "max_deviation y_ref")
    n = min(t.size, y.size, y_ref.size)
    sel = t[:n] >= t_from
    if not np.any(sel):
        return float("nan")
    return float(np.max(np.abs(y[:n][sel] - y_ref[:n][sel])))


def _target(res: SimulationResult, name: str) -> float:
    return float(res.ref[STATE_NAMES.index(name)])


def output_metrics(res: SimulationResult, band: float = BAND) -> pd.DataFrame:
    """Mp, ts, ess and IAE of the outputs ``psi, q, s, theta`` (a pandas DataFrame).

    Rows ``Mp, ts, ess, IAE``; columns ``psi, q, s, theta``. ``frame.attrs["units"]`` holds a
    dict ``{metric: {output: unit}}`` and ``frame.attrs["definitions"]`` the definitions.
    Angles are reported in degrees (see the module docstring for each definition).
    """
    import pandas as pd

    data = {}
    for name in OUTPUT_NAMES:
        y = res.output(name)
        yd = _target(res, name)
        k = _scale(name)
        if name == "theta":
            peak = float(np.max(np.abs(y - yd)))
            mp = peak * k
            ts = settling_time(res.t, y, yd, band * peak) if peak > 0 else 0.0
        else:
            step = yd - float(y[0])
            mp = overshoot(y, yd)
            ts = settling_time(res.t, y, yd, band * abs(step))
        data[name] = {
            "Mp": mp,
            "ts": ts,
            "ess": steady_state_error(y, yd) * k,
            "IAE": iae(res.t, y, yd) * k,
        }
    frame = pd.DataFrame(data).loc[list(OUTPUT_METRICS), list(OUTPUT_NAMES)]
    frame.attrs["units"] = {m: {o: _unit(o, m) for o in OUTPUT_NAMES} for m in OUTPUT_METRICS}
    frame.attrs["definitions"] = {m: DEFINITIONS[m] for m in OUTPUT_METRICS}
    return frame


def input_metrics(res: SimulationResult) -> pd.DataFrame:
    """Peak, effort and chattering index of the inputs ``Mh, Fl, Fe`` (a pandas DataFrame)."""
    import pandas as pd

    u = res.u
    finite = np.all(np.isfinite(u), axis=1)
    u = u[finite]
    t = res.t[finite]
    if u.shape[0] == 0:
        vals = np.full((3, 3), np.nan)
    else:
        du = u - u[0]
        vals = np.vstack(
            [
                np.max(np.abs(u), axis=0),
                np.sqrt(np.mean(du**2, axis=0)),
                chattering_index(t, u),
            ]
        )
    rows = ("peak", "effort", "chattering")
    frame = pd.DataFrame(vals, index=list(rows), columns=list(INPUT_NAMES))
    unit = {"Mh": "N m", "Fl": "N", "Fe": "N"}
    frame.attrs["units"] = {
        "peak": dict(unit),
        "effort": dict(unit),
        "chattering": {k: f"{v}/s" for k, v in unit.items()},
    }
    frame.attrs["definitions"] = {m: DEFINITIONS[m] for m in rows}
    return frame


def disturbance_deviation(
    res: SimulationResult, baseline: SimulationResult, t_from: float, label: str = "Aw"
) -> pd.Series:
    """``max_{t >= t_from} |y - y_baseline|`` per output (a pandas Series, deg or m).

    ``Aw = disturbance_deviation(wind_run, nominal_run, 20.0, "Aw")`` and
    ``Af = disturbance_deviation(wind_faults_run, wind_run, 25.0, "Af")`` (docs/model.md#item-27).
    Both runs must share the time grid (the same ``Ts``).
    """
    import pandas as pd

    n = min(res.n, baseline.n)
    if not np.array_equal(res.t[:n], baseline.t[:n]):
        raise ValueError(
            "disturbance_deviation: the two runs have different time grids; run both with the "
            "same Ts"
        )
    vals = {
        name: max_deviation(res.t, res.output(name), baseline.output(name), t_from) * _scale(name)
        for name in OUTPUT_NAMES
    }
    series = pd.Series(vals, name=label)
    series.attrs["units"] = {o: ("deg" if _is_angle(o) else "m") for o in OUTPUT_NAMES}
    series.attrs["definition"] = DEFINITIONS.get(label, f"max over t >= {t_from} s")
    return series


def summary(res: SimulationResult, band: float = BAND) -> dict[str, float]:
    """Flat dict of every metric of one run: ``Mp_psi, ts_q, ess_s, IAE_theta, ...``.

    Output metrics are keyed ``{metric}_{output}`` (``Mp, ts, ess, IAE``: one set of names;
    the lower-case ``iae_{output}`` of earlier releases is gone), input metrics
    ``{metric}_{input}`` (``peak, effort, chattering``). A diverged run gives NaN for every
    metric (its status says why).
    """
    out: dict[str, float] = {}
    out_rows = OUTPUT_METRICS
    in_rows = ("peak", "effort", "chattering")
    if not res.ok or res.n < 2:
        for m in out_rows:
            for o in OUTPUT_NAMES:
                out[f"{m}_{o}"] = float("nan")
        for m in in_rows:
            for i in INPUT_NAMES:
                out[f"{m}_{i}"] = float("nan")
        return out
    om = output_metrics(res, band)
    for m in out_rows:
        for o in OUTPUT_NAMES:
            out[f"{m}_{o}"] = float(om.loc[m, o])
    im = input_metrics(res)
    for m in in_rows:
        for i in INPUT_NAMES:
            out[f"{m}_{i}"] = float(im.loc[m, i])
    return out


def format_table(frame: pd.DataFrame, definitions: Mapping[str, str] | None = None) -> str:
    """Plain-text rendering of a metrics frame with units and definitions below it."""
    lines = [frame.to_string(float_format=lambda v: f"{v:.6g}")]
    units = frame.attrs.get("units", {})
    defs = definitions if definitions is not None else frame.attrs.get("definitions", {})
    for m, d in defs.items():
        u = units.get(m, {})
        ustr = ", ".join(f"{k}: {v}" for k, v in u.items()) if isinstance(u, dict) else str(u)
        lines.append(f"  {m}: {d} [{ustr}]")
    return "\n".join(lines)
