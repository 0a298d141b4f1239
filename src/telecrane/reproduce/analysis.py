"""Every number of the tables and the report, computed from the saved time series.

:func:`analyse` loads the saved runs of a reproduction and computes Tables 3-4 beside the
paper's values (:func:`comparison_table`), the closed-form comparison, the literal readings,
the sensitivity study, the estimator ablation, the fault readings, the swing ranges and the
wind deviations, into one :class:`Analysis` that the report (:mod:`telecrane.reproduce.narrative`)
states. Nothing here runs a simulation.

Mp, ts and ess are measured on the undisturbed runs (``none``); Aw and Af on the pairs
(``wind`` - ``none``, t >= 20 s) and (``wf`` - ``wind``, t >= 25 s).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from telecrane.disturbances import DISTURBANCES
from telecrane.paper import SECTION_4_2_FAULTS, SECTION_4_2_WIND, SIMULATION, TABLE2
from telecrane.reproduce.closed_form import (
    closed_form_channel,
    scenario_dict,
    static_offset_prediction,
    wind_prediction,
)
from telecrane.reproduce.io import RunOutcome
from telecrane.reproduce.plan import MAIN_CONTROLLERS, NFOC_ORDERS, RunSpec, main_id

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from telecrane.results import SimulationResult

__all__ = [
    "OUTPUTS",
    "TABLE_BLOCKS",
    "Analysis",
    "analyse",
    "analyse_closed_form",
    "analyse_faults",
    "analyse_pairs",
    "analyse_swing",
    "analyse_wind",
    "block_metrics",
    "comparison_table",
    "load_results",
    "metric_unit",
]

#: The outputs of Tables 3-4.
OUTPUTS = ("psi", "q", "s", "theta")
#: Column of each output in the state ``x``.
STATE_INDEX = {"phi": 0, "psi": 1, "q": 2, "s": 3, "theta": 4}
DEG = 180.0 / math.pi
#: The paper's values, the fallbacks of a saved scenario without them: the NFOC's Table 2
#: gains, the wind onset and the first fault onset [s] of Section 4.2 and the period [s].
_NFOC = TABLE2["nfoc"]
_WIND_ON = float(SECTION_4_2_WIND["t_on"])
_FAULT_ON = float(min(SECTION_4_2_FAULTS["t_on"]))
_TS = float(SIMULATION["Ts"])


def metric_unit(metric: str, output: str) -> str:
    """Unit of a Table 3/4 cell (docs/model.md#item-27)."""
    if metric == "Mp":
        return "deg" if output == "theta" else "%"
    if metric == "ts":
        return "s"
    return "deg" if output in ("psi", "theta") else "m"


def _wind_on(res: SimulationResult | None) -> float:
    w = scenario_dict(res).get("wind")
    return float(w["t_on"]) if isinstance(w, dict) and "t_on" in w else _WIND_ON


def _fault_on(res: SimulationResult | None) -> float:
    f = scenario_dict(res).get("faults")
    if isinstance(f, dict) and isinstance(f.get("t_on"), list):
        vals = [float(v) for v in f["t_on"] if v is not None]
        if vals:
            return min(vals)
    return _FAULT_ON


def _usable(res: SimulationResult | None) -> bool:
    return res is not None and res.status == "ok" and res.n >= 2


def _why(res: SimulationResult | None, run_id: str) -> str:
    if res is None:
        return f"run {run_id} missing (failed)"
    if res.status != "ok":
        return f"run {run_id} diverged at t = {res.t_fail:.2f} s"
    return ""


def block_metrics(results: Mapping[str, SimulationResult], ctrl: str, alpha: float | None) -> dict:
    """Mp, ts, ess (undisturbed run) and Aw, Af (paired runs) of one controller.

    Returns ``{(metric, output): (value, note)}``; the value is NaN (with a note saying why)
    when a run it needs diverged or is missing.
    """
    from telecrane.metrics import disturbance_deviation, output_metrics

    ids = {d: main_id(ctrl, alpha, d) for d in DISTURBANCES}
    r0, rw, rf = (results.get(ids[d]) for d in ("none", "wind", "wind+faults"))
    out: dict[tuple[str, str], tuple[float, str]] = {}
    if _usable(r0):
        om = output_metrics(r0)
        for o in OUTPUTS:
            for m in ("Mp", "ts", "ess"):
                out[(m, o)] = (float(om.loc[m, o]), "")
    else:
        for o in OUTPUTS:
            for m in ("Mp", "ts", "ess"):
                out[(m, o)] = (math.nan, _why(r0, ids["none"]))
    for label, a, b, t_from in (
        ("Aw", rw, r0, _wind_on(rw) if rw is not None else _WIND_ON),
        ("Af", rf, rw, _fault_on(rf) if rf is not None else _FAULT_ON),
    ):
        if _usable(a) and _usable(b):
            dev = disturbance_deviation(a, b, t_from, label)
            for o in OUTPUTS:
                out[(label, o)] = (float(dev[o]), "")
        else:
            note = "; ".join(
                n
                for n in (
                    _why(a, ids["wind" if label == "Aw" else "wind+faults"]),
                    _why(b, ids["none" if label == "Aw" else "wind"]),
                )
                if n
            )
            for o in OUTPUTS:
                out[(label, o)] = (math.nan, note)
    return out


#: The blocks of Tables 3 and 4: (table, block label, controller, alpha, paper block).
TABLE_BLOCKS: tuple[tuple[int, str, str, float | None, tuple[str, float | None]], ...] = (
    (3, "FO = 1", "nfoc", 1.0, ("nfoc", 1.0)),
    (3, "FO = 0.95", "nfoc", 0.95, ("nfoc", 0.95)),
    (3, "FO = 0.9", "nfoc", 0.9, ("nfoc", 0.9)),
    (4, "Extended SMC", "smc", None, ("smc", None)),
    (4, "PID (59) as printed", "pid", None, ("pid", None)),
    (4, "stabilised PID (ours; paper column: its PID)", "pid-stabilised", None, ("pid", None)),
)


def comparison_table(results: Mapping[str, SimulationResult], table: int) -> pd.DataFrame:
    """Table 3 or 4 recomputed, in long form, beside the paper's values.

    Columns: ``table, block, controller, alpha, metric, output, unit, ours, paper, diff``
    (``ours - paper``), ``paper_source`` and ``note``.
    """
    import pandas as pd

    from telecrane.paper import METRICS, paper_value

    rows = []
    for tab, block, ctrl, alpha, (pctrl, palpha) in TABLE_BLOCKS:
        if tab != table:
            continue
        bm = block_metrics(results, ctrl, alpha)
        for m in METRICS:
            for o in OUTPUTS:
                val, note = bm[(m, o)]
                pv = paper_value(pctrl, m, o, palpha)
                paper = math.nan if pv.value is None else pv.value
                rows.append(
                    {
                        "table": tab,
                        "block": block,
                        "controller": ctrl,
                        "alpha": math.nan if alpha is None else alpha,
                        "metric": m,
                        "output": o,
                        "unit": metric_unit(m, o),
                        "ours": val,
                        "paper": paper,
                        "paper_printed": pv.printed,
                        "diff": val - paper,
                        "paper_source": pv.source,
                        "note": note,
                    }
                )
    return pd.DataFrame(rows)


def analyse_closed_form(results: Mapping[str, SimulationResult]) -> list[dict]:
    """Measured vs closed-form (Mittag-Leffler) behaviour of the luff and extension channels.

    From the undisturbed NFOC runs: the sliding variable's largest departure from the closed
    form (relative to ``|e(0)|``), the predicted and measured ``ess`` and ``ts``.
    """
    rows = []
    for alpha in NFOC_ORDERS:
        rid = main_id("nfoc", alpha, "none")
        res = results.get(rid)
        if not _usable(res):
            continue
        c = scenario_dict(res).get("controller", {})
        lam = np.asarray(c.get("lam", _NFOC["lam"]), dtype=float)
        eta = np.asarray(c.get("eta", _NFOC["eta"]), dtype=float)
        rho = np.asarray(c.get("rho", _NFOC["rho"]), dtype=float)
        x0 = res.x[0]
        ref = res.ref
        eu0 = np.array([x0[3] - ref[3], x0[4] - ref[4]])
        t_end = float(res.t[-1])
        for ch, name in ((1, "psi"), (2, "q")):
            idx = STATE_INDEX[name]
            ea0 = float(x0[idx] - ref[idx])
            e0 = float(lam[ch] * ea0 + rho[ch] @ eu0)
            pred = closed_form_channel(alpha, float(lam[ch]), float(eta[ch]), ea0, e0, t_end)
            e_meas = res.e[:, ch]
            e_pred = np.interp(res.t, pred["t"], pred["e"])
            fin = np.isfinite(e_meas)
            dev = float(np.max(np.abs(e_meas[fin] - e_pred[fin]))) if fin.any() else math.nan
            k = DEG if name in ("psi", "theta") else 1.0
            y = res.x[:, idx]
            band = 0.02 * abs(ea0)
            outside_pred = np.flatnonzero(np.abs(pred["ea"]) > band)
            ts_pred = float(pred["t"][outside_pred[-1]]) if outside_pred.size else 0.0
            outside = np.flatnonzero(np.abs(y - ref[idx]) > band)
            ts_meas = float(res.t[outside[-1]]) if outside.size else 0.0
            if outside.size and outside[-1] == y.size - 1:
                ts_meas = math.inf
            rows.append(
                {
                    "alpha": alpha,
                    "output": name,
                    "unit": "deg" if k != 1.0 else "m",
                    "lam": float(lam[ch]),
                    "eta": float(eta[ch]),
                    "e0": e0,
                    "e_dev_rel": dev / abs(e0) if e0 else math.nan,
                    "t_reach_pred": pred["t_reach"],
                    "ess_pred": abs(float(pred["ea"][-1])) * k,
                    "ess_pred_err": float(pred["ea_err"]) * k,
                    "ess_meas": abs(float(y[-1] - ref[idx])) * k,
                    "ts_pred": ts_pred,
                    "ts_meas": ts_meas,
                    "t_end": t_end,
                    "run": rid,
                    "_pred": pred,
                }
            )
    return rows


def _max_dev(a: SimulationResult, b: SimulationResult, name: str) -> float:
    n = min(a.n, b.n)
    k = DEG if name in ("psi", "theta") else 1.0
    return float(np.max(np.abs(a.x[:n, STATE_INDEX[name]] - b.x[:n, STATE_INDEX[name]]))) * k


def analyse_pairs(
    results: Mapping[str, SimulationResult], plan: Sequence[RunSpec], group: str
) -> list[dict]:
    """Each run of ``group`` against its reference: status, ess, Mp, max deviation."""
    rows = []
    for spec in plan:
        if spec.group != group:
            continue
        res, ref = results.get(spec.id), results.get(spec.reference or "")
        row: dict[str, Any] = {
            "id": spec.id,
            "title": spec.title,
            "reference": spec.reference,
            "status": "missing" if res is None else res.status,
            "t_fail": math.nan if res is None else float(res.t_fail),
            "ref_status": "missing" if ref is None else ref.status,
        }
        for o in OUTPUTS:
            k = DEG if o in ("psi", "theta") else 1.0
            for tag, r in (("", res), ("ref_", ref)):
                ok = r is not None and r.n >= 1 and np.all(np.isfinite(r.x[-1]))
                row[f"{tag}ess_{o}"] = (
                    abs(float(r.x[-1, STATE_INDEX[o]] - r.ref[STATE_INDEX[o]])) * k
                    if ok and r.status == "ok"
                    else math.nan
                )
            row[f"maxdev_{o}"] = (
                _max_dev(res, ref, o) if res is not None and ref is not None else math.nan
            )
        if res is not None:
            row["Lhat_max"] = float(np.nanmax(np.abs(res.Lhat))) if res.n else math.nan
            fin = np.all(np.isfinite(res.x), axis=1)
            row["max_move"] = float(np.max(np.abs(res.x[fin, :5] - res.x[0, :5])))
            i10 = int(np.searchsorted(res.t, 10.0))
            row["psi_at_10s_deg"] = float(res.x[i10, 1]) * DEG if i10 < res.n else math.nan
            row["q_end"] = float(res.x[-1, 2])
        if ref is not None:
            row["ref_Lhat_max"] = float(np.nanmax(np.abs(ref.Lhat))) if ref.n else math.nan
        rows.append(row)
    return rows


def analyse_wind(results: Mapping[str, SimulationResult]) -> list[dict]:
    """Measured Aw of psi and q beside :func:`wind_prediction`, for the NFOC orders and SMC."""
    from telecrane.metrics import disturbance_deviation

    rows = []
    for ctrl, alpha in (*(("nfoc", a) for a in NFOC_ORDERS), ("smc", None)):
        rw = results.get(main_id(ctrl, alpha, "wind"))
        r0 = results.get(main_id(ctrl, alpha, "none"))
        if not (_usable(rw) and _usable(r0)):
            continue
        aw = disturbance_deviation(rw, r0, _wind_on(rw), "Aw")
        pred = wind_prediction(rw, float(aw["theta"]))
        rows.append(
            {
                "controller": ctrl,
                "alpha": alpha,
                "run": rw.scenario.get("name", ""),
                **{f"Aw_{o}": float(aw[o]) for o in OUTPUTS},
                **pred,
            }
        )
    return rows


def analyse_faults(results: Mapping[str, SimulationResult]) -> list[dict]:
    """Af of the literal and the 80 % readings of the luff fault, per controller."""
    from telecrane.metrics import disturbance_deviation

    rows = []
    for ctrl, alpha, lit_id in (("nfoc", 1.0, "lit-eff80-nfoc"), ("smc", None, "lit-eff80-smc")):
        wind = results.get(main_id(ctrl, alpha, "wind"))
        for reading, rid in (
            ("literal Delta", main_id(ctrl, alpha, "wind+faults")),
            ("80 % efficiency", lit_id),
        ):
            res = results.get(rid)
            row = {
                "controller": ctrl,
                "reading": reading,
                "run": rid,
                "status": "missing" if res is None else res.status,
                "t_fail": math.nan if res is None else float(res.t_fail),
            }
            if res is not None and _usable(wind) and res.n >= 2:
                dev = disturbance_deviation(res, wind, _fault_on(res), "Af")
                for o in OUTPUTS:
                    row[f"Af_{o}"] = float(dev[o])
            else:
                for o in OUTPUTS:
                    row[f"Af_{o}"] = math.nan
            rows.append(row)
    return rows


def analyse_swing(results: Mapping[str, SimulationResult]) -> list[dict]:
    """Swing range (min, max theta in deg) of the main runs, beside the text's ranges."""
    from telecrane.paper import TEXT_SWING_RANGES

    rows = []
    for ctrl, alpha in MAIN_CONTROLLERS:
        for d in ("none", "wind+faults"):
            rid = main_id(ctrl, alpha, d)
            res = results.get(rid)
            if res is None or res.n == 0:
                continue
            th = res.x[:, 4][np.isfinite(res.x[:, 4])] * DEG
            tr = TEXT_SWING_RANGES.get("pid" if ctrl.startswith("pid") else ctrl)
            rows.append(
                {
                    "run": rid,
                    "status": res.status,
                    "theta_min": float(th.min()),
                    "theta_max": float(th.max()),
                    "paper_theta_min": tr.theta_min if tr else math.nan,
                    "paper_theta_max": tr.theta_max if tr else math.nan,
                }
            )
    return rows


@dataclass
class Analysis:
    """Everything the report states, computed from the saved runs."""

    out: Path
    quick: bool
    Ts: float
    plan: list[RunSpec]
    outcomes: dict[str, RunOutcome]
    results: dict[str, SimulationResult]
    table3: pd.DataFrame
    table4: pd.DataFrame
    closed_form: list[dict]
    literal: list[dict]
    sensitivity: list[dict]
    estimator: list[dict]
    faults: list[dict]
    swing: list[dict]
    wind: list[dict] = field(default_factory=list)
    figures: list[tuple[str, str, Path, Path | None]] = field(default_factory=list)  # svg or None
    missing_figures: list[str] = field(default_factory=list)


def load_results(runs_dir: Path, ids: Sequence[str]) -> dict[str, SimulationResult]:
    """Load every saved run (``SimulationResult.load``); missing folders are skipped."""
    from telecrane.results import SimulationResult

    out = {}
    for rid in ids:
        d = runs_dir / rid
        if (d / "result.json").exists():
            out[rid] = SimulationResult.load(d)
    return out


def analyse(
    out_dir: Path,
    plan: Sequence[RunSpec],
    outcomes: Mapping[str, RunOutcome],
    quick: bool = False,
    Ts: float | None = None,
) -> Analysis:
    """Load the saved runs of ``out_dir/runs`` and compute every table of the report."""
    results = load_results(out_dir / "runs", [s.id for s in plan])
    ts_used = Ts
    if ts_used is None:
        any_res = next(iter(results.values()), None)
        ts_used = float(scenario_dict(any_res).get("Ts", _TS)) if any_res is not None else _TS
    return Analysis(
        out=out_dir,
        quick=quick,
        Ts=float(ts_used),
        plan=list(plan),
        outcomes=dict(outcomes),
        results=results,
        table3=comparison_table(results, 3),
        table4=comparison_table(results, 4),
        closed_form=analyse_closed_form(results),
        literal=analyse_pairs(results, plan, "literal"),
        sensitivity=[
            {**row, **static_offset_prediction(results[row["id"]], results.get(row["reference"]))}
            if row["id"] in results
            else row
            for row in analyse_pairs(results, plan, "sensitivity")
        ],
        estimator=analyse_pairs(results, plan, "estimator"),
        faults=analyse_faults(results),
        swing=analyse_swing(results),
        wind=analyse_wind(results),
    )
