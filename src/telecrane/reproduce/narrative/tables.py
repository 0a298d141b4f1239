"""The text of Tables 3-4 in the report: one sub-table per block, with its footnotes.

Also the small helpers the rest of the narrative shares: a table cell (:func:`cell`), whether a
value is a number (:func:`finite`) and the notice of a non-default controller period.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from telecrane.paper import SIMULATION
from telecrane.report import Block, Bullets, Heading, Para, Table, fmt

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from telecrane.reproduce.analysis import Analysis

__all__ = [
    "OUT_TITLE",
    "cell",
    "coarse_ts",
    "comparison_blocks",
    "definition_blocks",
    "finite",
    "scenario_ts",
    "ts_block_note",
]

OUT_TITLE = {"psi": "luff psi", "q": "extension q", "s": "hoist s", "theta": "swing theta"}
_METRIC_UNITS_NOTE = (
    "Units: Mp in % of the step (swing theta: its peak in deg); ts in s; ess, Aw, Af in deg "
    "for psi and theta, m for q and s. diff = ours - paper. X = the paper gives no value."
)


def finite(v: Any) -> bool:
    """Whether ``v`` is a finite number."""
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def cell(df: pd.DataFrame, block: str, metric: str, output: str) -> tuple[float, float, str]:
    """(ours, paper, note) of one cell of a long-form Table 3/4 (NaN if absent)."""
    sel = df[(df["block"] == block) & (df["metric"] == metric) & (df["output"] == output)]
    if sel.empty:
        return math.nan, math.nan, "no such cell"
    r = sel.iloc[0]
    return float(r["ours"]), float(r["paper"]), str(r["note"])


def scenario_ts() -> float:
    """The controller period of the paper's scenario (the full run's Ts) [s]."""
    return float(SIMULATION["Ts"])


def coarse_ts(an: Analysis) -> bool:
    """Whether the runs used another Ts than the paper's scenario (``--quick`` or ``--ts``)."""
    return bool(getattr(an, "quick", False)) or not math.isclose(an.Ts, scenario_ts())


def _ts_label(an: Analysis) -> str:
    return "QUICK MODE" if getattr(an, "quick", False) else "NON-DEFAULT Ts"


def ts_block_note(an: Analysis) -> str:
    """The short notice printed under every Table 3/4 block when Ts is not the scenario's."""
    return (
        f"{_ts_label(an)} (Ts = {an.Ts:g} s, the paper's scenario uses {scenario_ts():g} s): "
        "Af, ts and the divergence times in this block depend strongly on Ts; compare the "
        "full run, not these numbers, with the paper."
    )


def _block_table(df: pd.DataFrame, block: str, ts_note: str = "") -> Table:
    from telecrane.paper import METRICS, OUTPUTS

    header = ["metric"]
    for o in OUTPUTS:
        header += [f"{o} ours", f"{o} paper", f"{o} diff"]
    rows = []
    # cause (e.g. "run pid-none diverged at t = 11.73 s") -> the metric rows it blanks
    causes: dict[str, list[str]] = {}
    for m in METRICS:
        row = [m]
        for o in OUTPUTS:
            ours, paper, note = cell(df, block, m, o)
            row += [
                fmt(ours),
                "X" if not finite(paper) else fmt(paper),
                fmt(ours - paper) if finite(ours) and finite(paper) else "n/a",
            ]
            for cause in (c.strip() for c in note.split("; ")) if note else ():
                rows_of = causes.setdefault(cause, [])
                if cause and m not in rows_of:
                    rows_of.append(m)
        rows.append(tuple(row))
    return Table(
        tuple(header),
        tuple(rows),
        caption=block,
        notes=(_METRIC_UNITS_NOTE, *_na_footnote(causes), *((ts_note,) if ts_note else ())),
    )


def _na_footnote(causes: dict[str, list[str]]) -> tuple[str, ...]:
    """One footnote per table block saying which rows are n/a and why."""
    causes = {c: ms for c, ms in causes.items() if c and ms}
    if not causes:
        return ()
    parts = [f"{c} (row{'s' if len(ms) > 1 else ''} {', '.join(ms)})" for c, ms in causes.items()]
    return (
        "n/a in the ours and diff columns: the metric needs a run that diverged or failed: "
        + "; ".join(parts)
        + ". (Mp, ts, ess use the undisturbed run; Aw the wind and undisturbed runs; Af the "
        "wind + faults and wind runs.)",
    )


def definition_blocks(an: Analysis) -> list[Block]:
    """How the table metrics are measured (stated beside every table)."""
    from telecrane.metrics import DEFINITIONS

    return [
        Para(
            "Mp, ts and ess are measured on the undisturbed run of each controller; Aw on the "
            "pair (wind, undisturbed) for t >= 20 s and Af on the pair (wind + faults, wind) "
            f"for t >= 25 s. Controller period Ts = {an.Ts:g} s (sampled-data, zero-order "
            "hold, RK4)."
            + (f" {ts_block_note(an).replace(' in this block', '')}" if coarse_ts(an) else "")
        ),
        Bullets(tuple(f"**{m}**: {DEFINITIONS[m]}" for m in ("Mp", "ts", "ess", "Aw", "Af"))),
    ]


_TABLE_TITLES = {
    3: "Table 3 (neural FOC) recomputed beside the paper's values",
    4: "Table 4 (SMC and PID) recomputed beside the paper's values",
}


def comparison_blocks(an: Analysis, table: int, definitions: bool = True) -> list[Block]:
    """Blocks of the recomputed Table 3 or 4 (one sub-table per block of the paper)."""
    df = an.table3 if table == 3 else an.table4
    blocks: list[Block] = [Heading(_TABLE_TITLES[table], 2)]
    if definitions:
        blocks += definition_blocks(an)
    ts_note = ts_block_note(an) if coarse_ts(an) else ""
    for block in dict.fromkeys(df["block"]):
        blocks.append(_block_table(df, block, ts_note))
    return blocks
