"""Tables and reports: a tiny document model rendered to Markdown and self-contained HTML.

A report is a list of blocks (:class:`Heading`, :class:`Para`, :class:`Table`,
:class:`Figure`, :class:`Bullets`). :func:`render_markdown` writes figures as relative links;
:func:`render_html` renders that Markdown with markdown-it-py (anchors, a table of contents,
Unicode math; :mod:`telecrane.report_html`) and embeds the figures as base64 so the HTML file
stands alone. Tables are written without pandas' ``to_markdown`` (it needs ``tabulate``).

This module only formats; the numbers and the sentences that explain them are computed by
:mod:`telecrane.reproduce` from the runs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "Bullets",
    "Figure",
    "Heading",
    "Para",
    "Table",
    "fmt",
    "render_html",
    "render_markdown",
    "table_to_csv_rows",
]


@dataclass(frozen=True)
class Heading:
    """A section heading; ``level`` 1 is the title."""

    text: str
    level: int = 2


@dataclass(frozen=True)
class Para:
    """A paragraph of plain text (``**bold**`` and ``code`` spans are passed through)."""

    text: str


@dataclass(frozen=True)
class Bullets:
    """A bulleted list."""

    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    """A table: header row, body rows (already formatted strings) and an optional caption."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        n = len(self.header)
        for i, r in enumerate(self.rows):
            if len(r) != n:
                raise ValueError(f"Table: row {i} has {len(r)} cells, the header has {n}: {r!r}")


@dataclass(frozen=True)
class Figure:
    """A figure: path of its PNG (relative links are made against the report's folder)."""

    png: Path
    caption: str
    svg: Path | None = None


Block = Heading | Para | Bullets | Table | Figure


def fmt(v: Any, digits: int = 4) -> str:
    """Format a number for a table: ``X`` for None, ``inf``/``n/a`` spelled out, ``digits``
    significant digits, scientific notation outside [1e-3, 1e4)."""
    if v is None:
        return "X"
    if isinstance(v, str):
        return v
    if isinstance(v, bool):
        return str(v)
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0:
        return "0"
    if abs(x) >= 1e4 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def _md_cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks: Sequence[Block], base_dir: str | Path) -> str:
    """Render blocks as GitHub-flavoured Markdown; figure links relative to ``base_dir``."""
    base = Path(base_dir)
    out: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append("#" * b.level + " " + b.text)
        elif isinstance(b, Para):
            out.append(b.text)
        elif isinstance(b, Bullets):
            out.append("\n".join(f"- {it}" for it in b.items))
        elif isinstance(b, Table):
            lines = []
            if b.caption:
                lines.append(f"**{b.caption}**")
                lines.append("")
            lines.append("| " + " | ".join(_md_cell(h) for h in b.header) + " |")
            lines.append("|" + "|".join(" --- " for _ in b.header) + "|")
            for r in b.rows:
                lines.append("| " + " | ".join(_md_cell(c) for c in r) + " |")
            for note in b.notes:
                lines.append("")
                lines.append(f"*{note}*")
            out.append("\n".join(lines))
        elif isinstance(b, Figure):
            rel = _rel(b.png, base)
            extra = f" ([SVG]({_rel(b.svg, base)}))" if b.svg is not None else ""
            out.append(f"![{b.caption}]({rel})\n\n*{b.caption}*{extra}")
        else:  # pragma: no cover - the union is closed
            raise TypeError(f"render_markdown: unknown block {type(b).__name__}")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def _rel(p: Path, base: Path) -> str:
    try:
        return Path(p).resolve().relative_to(base.resolve()).as_posix()
    except ValueError:
        return Path(p).as_posix()


def render_html(blocks: Sequence[Block], title: str) -> str:
    """Render blocks as one self-contained HTML page (figures embedded as base64 data).

    The Markdown of each block goes through markdown-it-py; headings get anchors, a table of
    contents follows the title, plain-text math is set in Unicode (:mod:`telecrane.report_html`).
    """
    from telecrane.report_html import render_page

    return render_page(blocks, title)


def table_to_csv_rows(t: Table) -> list[list[str]]:
    """The header and rows of a :class:`Table` as lists (for :mod:`csv`)."""
    return [list(t.header), *[list(r) for r in t.rows]]


# --------------------------------------------------------------------------------------------
# The reproduction report (numbers from telecrane.reproduce.Analysis)
# --------------------------------------------------------------------------------------------
_OUT_TITLE = {"psi": "luff psi", "q": "extension q", "s": "hoist s", "theta": "swing theta"}
_METRIC_UNITS_NOTE = (
    "Units: Mp in % of the step (swing theta: its peak in deg); ts in s; ess, Aw, Af in deg "
    "for psi and theta, m for q and s. diff = ours - paper. X = the paper gives no value."
)


def _finite(v: Any) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _cell(df: Any, block: str, metric: str, output: str) -> tuple[float, float, str]:
    sel = df[(df["block"] == block) & (df["metric"] == metric) & (df["output"] == output)]
    if sel.empty:
        return math.nan, math.nan, "no such cell"
    r = sel.iloc[0]
    return float(r["ours"]), float(r["paper"]), str(r["note"])


def _scenario_ts() -> float:
    """The controller period of the paper's scenario (the full run's Ts)."""
    from telecrane.scenario import paper_scenario

    return float(paper_scenario().Ts)


def _coarse_ts(an: Any) -> bool:
    """Whether the runs used another Ts than the paper's scenario (``--quick`` or ``--ts``)."""
    return bool(getattr(an, "quick", False)) or not math.isclose(an.Ts, _scenario_ts())


def _ts_label(an: Any) -> str:
    return "QUICK MODE" if getattr(an, "quick", False) else "NON-DEFAULT Ts"


def _ts_block_note(an: Any) -> str:
    """The short notice printed under every Table 3/4 block when Ts is not the scenario's."""
    return (
        f"{_ts_label(an)} (Ts = {an.Ts:g} s, the paper's scenario uses {_scenario_ts():g} s): "
        "Af, ts and the divergence times in this block depend strongly on Ts; compare the "
        "full run, not these numbers, with the paper."
    )


def _block_table(df: Any, block: str, ts_note: str = "") -> Table:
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
            ours, paper, note = _cell(df, block, m, o)
            row += [
                fmt(ours),
                "X" if not _finite(paper) else fmt(paper),
                fmt(ours - paper) if _finite(ours) and _finite(paper) else "n/a",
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


def definition_blocks(an: Any) -> list[Block]:
    """How the table metrics are measured (stated beside every table)."""
    from telecrane.metrics import DEFINITIONS

    return [
        Para(
            "Mp, ts and ess are measured on the undisturbed run of each controller; Aw on the "
            "pair (wind, undisturbed) for t >= 20 s and Af on the pair (wind + faults, wind) "
            f"for t >= 25 s. Controller period Ts = {an.Ts:g} s (sampled-data, zero-order "
            "hold, RK4)."
            + (f" {_ts_block_note(an).replace(' in this block', '')}" if _coarse_ts(an) else "")
        ),
        Bullets(tuple(f"**{m}**: {DEFINITIONS[m]}" for m in ("Mp", "ts", "ess", "Aw", "Af"))),
    ]


_TABLE_TITLES = {
    3: "Table 3 (neural FOC) recomputed beside the paper's values",
    4: "Table 4 (SMC and PID) recomputed beside the paper's values",
}


def comparison_blocks(an: Any, table: int, definitions: bool = True) -> list[Block]:
    """Blocks of the recomputed Table 3 or 4 (one sub-table per block of the paper)."""
    df = an.table3 if table == 3 else an.table4
    blocks: list[Block] = [Heading(_TABLE_TITLES[table], 2)]
    if definitions:
        blocks += definition_blocks(an)
    ts_note = _ts_block_note(an) if _coarse_ts(an) else ""
    for block in dict.fromkeys(df["block"]):
        blocks.append(_block_table(df, block, ts_note))
    return blocks


def _status_counts(an: Any) -> dict[str, int]:
    out: dict[str, int] = {}
    for o in an.outcomes.values():
        out[o.status] = out.get(o.status, 0) + 1
    return out


def _row(rows: list[dict], **match) -> dict | None:
    for r in rows:
        if all(r.get(k) == v for k, v in match.items()):
            return r
    return None


def _explain_closed_form(an: Any) -> list[Block]:
    blocks: list[Block] = [Heading("Steady-state errors and the Mittag-Leffler decay", 3)]
    if not an.closed_form:
        return [*blocks, Para("No undisturbed NFOC run is available, so no prediction.")]
    items = []
    for r in an.closed_form:
        ours_ess, paper_ess, _ = _cell(an.table3, f"FO = {r['alpha']:g}", "ess", r["output"])
        unit = r["unit"]
        gap = abs(ours_ess - r["ess_pred"])
        if r["ess_pred"] > 0 and gap <= 0.1 * r["ess_pred"]:
            pct = fmt(100 * gap / r["ess_pred"], 2)
            verdict = f"the measurement agrees with the prediction to {pct} %"
        elif max(ours_ess, r["ess_pred"]) < 1e-4:
            verdict = "both are below 1e-4, the level of the sampling error"
        else:
            verdict = (
                f"the measurement departs from the prediction by {fmt(gap)} {unit} (the "
                "prediction assumes exact model cancellation)"
            )
        items.append(
            f"alpha = {r['alpha']:g}, {_OUT_TITLE[r['output']]}: our ess is "
            f"{fmt(ours_ess)} {unit} at t = {r['t_end']:g} s; the closed-form "
            f"Mittag-Leffler prediction is {fmt(r['ess_pred'])} {unit} "
            f"(numerical error estimate {fmt(r['ess_pred_err'])}); Table 3 reports "
            f"{fmt(paper_ess)}. {verdict[0].upper() + verdict[1:]}. The measured sliding "
            f"variable stays within {fmt(r['e_dev_rel'])} |e(0)| of its closed form."
        )
    frac = [r for r in an.closed_form if r["alpha"] < 1 and r["output"] == "psi"]
    text = (
        "Under exact model cancellation each sliding variable obeys D^alpha e + lam e = "
        "-eta sgn(e) (spec section 4), so e(t) = e(0) E_alpha(-lam t^alpha) + (eta/lam)"
        "(E_alpha(-lam t^alpha) - 1) sgn(e(0)) until it reaches zero, and the tracking error "
        "then obeys D^alpha e_a + lam e_a = e(t). The Mittag-Leffler function decays "
        "algebraically for alpha < 1 (E_alpha(-x) ~ x^-1 / Gamma(1 - alpha)), not faster than "
        "an exponential, so an error remains at the end of the run."
    )
    if frac:
        worst = max(frac, key=lambda r: r["ess_meas"])
        text += (
            f" The largest remaining luff error is {fmt(worst['ess_meas'])} deg at alpha = "
            f"{worst['alpha']:g}, where Table 3 prints ess = 0."
        )
    return [*blocks, Para(text), Bullets(tuple(items))]


def _explain_settling(an: Any) -> list[Block]:
    items = []
    for r in an.closed_form:
        ours, paper, _ = _cell(an.table3, f"FO = {r['alpha']:g}", "ts", r["output"])
        items.append(
            f"alpha = {r['alpha']:g}, {_OUT_TITLE[r['output']]} (lam = {r['lam']:g}): our ts = "
            f"{fmt(ours)} s, the closed form gives {fmt(r['ts_pred'])} s; Table 3: "
            f"{fmt(paper)} s."
        )
    if not items:
        return []
    diffs = [_cell(an.table3, f"FO = {r['alpha']:g}", "ts", r["output"]) for r in an.closed_form]
    gaps = [o - p for o, p, _ in diffs if _finite(o) and _finite(p)]

    def _agree(name: str) -> float:
        vals = [
            abs(r["ts_meas"] - r["ts_pred"])
            for r in an.closed_form
            if r["output"] == name and _finite(r["ts_meas"]) and _finite(r["ts_pred"])
        ]
        return max(vals) if vals else math.nan

    text = (
        "With exact cancellation the settling time of an actuated channel is set by lam and "
        "eta alone (plus, for the luff, the swing that enters its sliding variable through "
        "rho = 1.1). For the extension, which has no rho coupling, our measured ts agree with "
        f"that prediction to within {fmt(_agree('q'))} s; for the luff, where the prediction "
        f"neglects the swing term, to within {fmt(_agree('psi'))} s. "
    )
    if gaps:
        text += (
            f"Ours differ from the paper's values by {fmt(min(gaps))} to {fmt(max(gaps))} s "
            "(diff = ours - paper, as in the tables)."
        )
    return [Heading("Settling times", 3), Para(text), Bullets(tuple(items))]


def _explain_wind_faults(an: Any) -> list[Block]:
    w0 = next((r for r in getattr(an, "wind", []) if "wB" in r), None)
    items = []
    for alpha in (1.0, 0.95, 0.9):
        b = f"FO = {alpha:g}"
        parts = []
        for m in ("Aw", "Af"):
            for o in ("psi", "theta", "q", "s"):
                ours, paper, _note = _cell(an.table3, b, m, o)
                parts.append(f"{m} {o}: ours {fmt(ours)}, paper {fmt(paper)}")
        items.append(f"alpha = {alpha:g}: " + "; ".join(parts) + ".")
    smc = [
        f"{m} {o}: ours {fmt(_cell(an.table4, 'Extended SMC', m, o)[0])}, paper "
        f"{fmt(_cell(an.table4, 'Extended SMC', m, o)[1])}"
        for m in ("Aw", "Af")
        for o in ("psi", "theta", "q", "s")
    ]
    items.append("SMC: " + "; ".join(smc) + ".")
    blocks: list[Block] = [
        Heading("Deviations under wind (Aw) and faults (Af)", 3),
        Para(
            "Aw and Af are differences between paired runs of the same controller (degrees for "
            "psi and theta, metres for q and s; the paper states no unit, spec item 27)."
            + (
                f" The wind (62) gives [wB, wC, wp] = [{fmt(w0['wB'])}, {fmt(w0['wC'])}, "
                f"{fmt(w0['wp'])}] N, while at the target the luff channel holds a static "
                f"{fmt(abs(w0['hold_psi']))} N m and the extension {fmt(abs(w0['hold_q']))} N; "
                "the deviations are set by how the nominal-model controller rejects this "
                "small unmodelled force."
                if w0
                else ""
            )
        ),
        Bullets(tuple(items)),
    ]
    wind_items = []
    for r in getattr(an, "wind", []):
        if "Weq_q" not in r:
            continue
        label = f"NFOC alpha = {r['alpha']:g}" if r["controller"] == "nfoc" else "SMC"
        within = abs(r["Weq_psi"]) <= r["cap_psi"]
        if within:
            luff = (
                f"lies within the capacity {fmt(r['cap_psi'])} N m, so the luff moves only "
                "through the swing term of its sliding variable: rho_22 / lam_2 Aw_theta = "
                f"{fmt(r['coupling_psi_deg'])} deg (quasi-static)"
            )
        else:
            luff = (
                f"exceeds the capacity {fmt(r['cap_psi'])} N m: a direct push of up to "
                f"{fmt(r['static_psi_deg'])} deg (quasi-static) adds to the swing term "
                f"rho_22 / lam_2 Aw_theta = {fmt(r['coupling_psi_deg'])} deg"
            )
        wind_items.append(
            f"{label}: in the extension channel the wind gives Weq = {fmt(r['Weq_q'])} N "
            f"against a switching capacity of {fmt(r['cap_q'])} N; the excess would displace "
            f"the boom by {fmt(r['static_q_m'])} m if the pulse lasted (quasi-static bound); "
            f"measured Aw_q = {fmt(r['Aw_q'])} m. In the luff channel Weq = "
            f"{fmt(r['Weq_psi'])} N m {luff}; measured Aw_psi = {fmt(r['Aw_psi'])} deg."
        )
    if wind_items:
        blocks.append(
            Para(
                "Where the wind deviations come from, channel by channel (evaluated at the "
                "target with the pulse's amplitudes; `telecrane.reproduce.wind_prediction`):"
            )
        )
        blocks.append(Bullets(tuple(wind_items)))
    fr = an.faults
    sent = []
    for ctrl in ("nfoc", "smc"):
        lit = _row(fr, controller=ctrl, reading="literal Delta")
        e80 = _row(fr, controller=ctrl, reading="80 % efficiency")
        if lit is None or e80 is None:
            continue
        label = "NFOC (alpha = 1)" if ctrl == "nfoc" else "SMC"
        paper = (
            _cell(an.table3, "FO = 1", "Af", "psi")[1]
            if ctrl == "nfoc"
            else _cell(an.table4, "Extended SMC", "Af", "psi")[1]
        )
        s = (
            f"{label}: with the printed Delta = 1e-5 diag(1.5, 1.2, 1.4) the luff Af is "
            f"{fmt(lit['Af_psi'])} deg"
        )
        if e80["status"] == "diverged":
            s += (
                f"; with the 80 % efficiency loss the run diverges at t = "
                f"{e80['t_fail']:.2f} s (the boom is lost)"
            )
        else:
            s += f"; with the 80 % efficiency loss it is {fmt(e80['Af_psi'])} deg"
        s += f". Table {'3' if ctrl == 'nfoc' else '4'} reports {fmt(paper)} deg"
        lo, hi = lit["Af_psi"], e80["Af_psi"] if e80["status"] == "ok" else math.inf
        if _finite(paper) and _finite(lo) and lo < paper < hi:
            s += ", between the two readings: it cannot be reproduced from the printed data."
        else:
            s += "."
        sent.append(s)
    if sent:
        blocks.append(Para("The luff fault (8) has two readings (spec item 8). " + " ".join(sent)))
    return blocks


def _explain_estimator(an: Any) -> list[Block]:
    items = []
    for r in an.estimator:
        devs = ", ".join(f"{o} {fmt(r.get(f'maxdev_{o}'))}" for o in ("psi", "q", "s", "theta"))
        items.append(
            f"{r['title']}: with the estimator max |Lhat| = {fmt(r.get('ref_Lhat_max'))} "
            f"(N or N m); removing it changes the outputs by at most {devs} (deg / m)."
        )
    if not items:
        return []
    return [
        Heading("What the neural estimator contributes", 3),
        Para(
            "The adaptation (47) carries Meq^-1 (about 1/17090, 1/1.6e5, 1/1200) and the "
            "Gaussians act only within about 0.5 rad or m of the target, so with Table 2's beta "
            "the network hardly moves. Measured, not assumed:"
        ),
        Bullets(tuple(items)),
        Para(
            "An estimator that works is telecrane's own variant `nfoc-robust`: the same "
            "fractional sliding law with an RBF network normalised over the operating envelope "
            "and adapted from the prediction error of the measured rates. Its fair comparison "
            "with the printed NFOC and with robustly tuned SMC and PID, on held-out draws of "
            "stiffness, payload, damping, wind and fault sizes, is "
            "`telecrane compare paper_uncertainty --out DIR` (see `docs/compare.md` and "
            "`docs/controllers.md`). This report keeps the paper's design and its numbers."
        ),
    ]


def _explain_pid_smc(an: Any) -> list[Block]:
    out: list[Block] = [Heading("PID (59) and SMC (60)", 3)]
    oc = an.outcomes.get("pid-none")
    if oc is not None:
        ours_mp, paper_mp, _ = _cell(an.table4, "PID (59) as printed", "Mp", "psi")
        if oc.status == "diverged":
            t = (
                f"The PID (59) as printed diverges at t = {oc.t_fail:.2f} s without any "
                f"disturbance ({oc.message.splitlines()[0] if oc.message else ''}), so Table "
                f"4's finite PID values (e.g. luff Mp = {fmt(paper_mp)} %) cannot come from "
                "it: the printed gains make the linearised loop unstable (spec section 5)."
            )
        else:
            t = (
                f"The PID (59) as printed ends with status '{oc.status}'; its luff Mp is "
                f"{fmt(ours_mp)} % (Table 4: {fmt(paper_mp)} %)."
            )
        sp = [
            f"{m} {o} {fmt(_cell(an.table4, TABLE_STAB, m, o)[0])}"
            for m in ("Mp", "ts", "ess")
            for o in ("psi", "q", "s", "theta")
        ]
        t += (
            " Our stabilised PID (a separate, named variant, not the paper's) gives: "
            + ", ".join(sp)
            + "."
        )
        out.append(Para(t))
    sw = {r["run"]: r for r in an.swing}
    s_none = sw.get("smc-none")
    if s_none is not None:
        mp, paper_mp, _ = _cell(an.table4, "Extended SMC", "Mp", "theta")
        out.append(
            Para(
                f"SMC swing: our theta ranges over [{fmt(s_none['theta_min'])}, "
                f"{fmt(s_none['theta_max'])}] deg (peak |theta| = {fmt(mp)} deg). The paper is "
                f"inconsistent here (spec item 26): Table 4 prints Mp = {fmt(paper_mp)} deg, the "
                f"text theta_min = {fmt(s_none['paper_theta_min'])} and theta_max = "
                f"{fmt(s_none['paper_theta_max'])} deg. The SMC is run with the working sign "
                "-K sgn(s) (spec item 22); the printed +K sgn(s) is in the literal readings below."
            )
        )
    rows = [
        (
            r["run"],
            r["status"],
            fmt(r["theta_min"]),
            fmt(r["theta_max"]),
            fmt(r["paper_theta_min"]),
            fmt(r["paper_theta_max"]),
        )
        for r in an.swing
    ]
    if rows:
        out.append(
            Table(
                (
                    "run",
                    "status",
                    "theta min ours",
                    "theta max ours",
                    "theta min text",
                    "theta max text",
                ),
                tuple(rows),
                caption="Swing ranges [deg]",
            )
        )
    return out


TABLE_STAB = "stabilised PID (ours; paper column: its PID)"


def _explain_sensitivity(an: Any) -> list[Block]:
    if not an.sensitivity:
        return []
    outs = ("psi", "q", "s", "theta")
    rows = [
        (
            r["title"],
            r["status"],
            *(fmt(r.get(f"maxdev_{o}")) for o in outs),
            *(fmt(r.get(f"ess_{o}")) for o in outs),
        )
        for r in an.sensitivity
    ]
    worst = {}
    for o in outs:
        vals = [r.get(f"maxdev_{o}") for r in an.sensitivity if _finite(r.get(f"maxdev_{o}"))]
        worst[o] = max(vals) if vals else math.nan
    out: list[Block] = [
        Heading("Sensitivity (Section 4.3)", 3),
        Para(
            "NFOC at alpha = 0.95 with wind and faults; the true plant changes, the controller "
            "keeps the nominal model. Largest change of any output against the nominal plant: "
            f"luff {fmt(worst['psi'])} deg, extension {fmt(worst['q'])} m, hoist "
            f"{fmt(worst['s'])} m, swing {fmt(worst['theta'])} deg. The paper shows this study "
            "only as a figure (Fig. 11) and calls the outputs consistent; it gives no number."
        ),
        Table(
            (
                "case",
                "status",
                "max |d psi| deg",
                "max |d q| m",
                "max |d s| m",
                "max |d theta| deg",
                "ess psi",
                "ess q",
                "ess s",
                "ess theta",
            ),
            tuple(rows),
            caption="Sensitivity: change against the nominal plant",
        ),
    ]
    items = []
    for r in an.sensitivity:
        if "pred_change_q" not in r:
            continue
        within = abs(r["dL_psi"]) <= r["switch_capacity_psi"]
        items.append(
            f"{r['title']}: the model mismatch at rest is dL = {fmt(r['dL_q'])} N in the "
            f"extension channel, against a switching capacity Meq eta = "
            f"{fmt(r['switch_capacity_q'])} N; the excess, carried by the linear terms "
            "(stiffness Meq lam^2) and amplified by the fractional memory factor "
            f"Gamma(1 - nu) T^nu = {fmt(r['memory_gain'])}, predicts a change of the final "
            f"extension error of {fmt(r['pred_change_q'])} m; measured "
            f"{fmt(r['meas_change_q'])} m. In the luff channel dL = {fmt(r['dL_psi'])} N m lies "
            f"{'within' if within else 'beyond'} the switching capacity "
            f"{fmt(r['switch_capacity_psi'])} N m: predicted change "
            f"{fmt(r['pred_change_psi'])} deg, measured {fmt(r['meas_change_psi'])} deg."
        )
    if items:
        out.append(
            Para(
                "Why: the law (43) cancels the *nominal* model, so a changed payload mass leaves "
                "a static force the controller does not know. The estimator cannot take it up "
                "(its Gaussians act only near the target and its rate carries Meq^-1), the "
                "switching gains eta are small, and no term integrates the error. The offsets "
                "follow from the numbers (`telecrane.reproduce.static_offset_prediction`):"
            )
        )
        out.append(Bullets(tuple(items)))
    return out


def _literal_key(r: dict, an: Any) -> tuple[str, str]:
    """(what is measured, 'default -> literal' numbers) for one literal reading."""
    rid = r["id"]
    if rid == "lit-b2-printed":
        return (
            "max |change| of psi (deg), q, s (m), theta (deg)",
            ", ".join(fmt(r.get(f"maxdev_{o}")) for o in ("psi", "q", "s", "theta")),
        )
    if rid.startswith("lit-phid"):
        return (
            "hoist ess [m]: ours -> literal",
            f"{fmt(r.get('ref_ess_s'))} -> {fmt(r.get('ess_s'))}",
        )
    if rid.startswith("lit-eff80"):
        ctrl = "nfoc" if rid.endswith("nfoc") else "smc"
        lit = _row(an.faults, controller=ctrl, reading="literal Delta") or {}
        e80 = _row(an.faults, controller=ctrl, reading="80 % efficiency") or {}
        tail = (
            f"diverged at t = {e80.get('t_fail', math.nan):.2f} s"
            if e80.get("status") == "diverged"
            else fmt(e80.get("Af_psi"))
        )
        return ("luff Af [deg]: ours -> literal", f"{fmt(lit.get('Af_psi'))} -> {tail}")
    if rid == "lit-eq43":
        ref = an.results.get(r["reference"])
        ref10 = math.nan
        if ref is not None:
            import numpy as np

            i = int(np.searchsorted(ref.t, 10.0))
            ref10 = float(ref.x[min(i, ref.n - 1), 1]) * 180 / math.pi
        return (
            "luff angle at t = 10 s [deg]: ours -> literal",
            f"{fmt(ref10)} -> {fmt(r.get('psi_at_10s_deg'))}",
        )
    if rid == "lit-smc-plus":
        return (
            "ess psi (deg), q, s (m): ours -> literal",
            ", ".join(
                f"{fmt(r.get(f'ref_ess_{o}'))} -> {fmt(r.get(f'ess_{o}'))}"
                for o in ("psi", "q", "s")
            ),
        )
    if rid == "lit-caputo-outer":
        ref = an.results.get(r["reference"])
        ref_move = math.nan
        if ref is not None:
            import numpy as np

            ref_move = float(np.max(np.abs(ref.x[:, :5] - ref.x[0, :5])))
        return (
            "max |x(t) - x(0)| over the run (SI): ours -> literal",
            f"{fmt(ref_move)} -> {fmt(r.get('max_move'))}",
        )
    return (
        "max |change| of psi (deg), q, s (m), theta (deg)",
        ", ".join(fmt(r.get(f"maxdev_{o}")) for o in ("psi", "q", "s", "theta")),
    )


def _explain_literal(an: Any) -> list[Block]:
    if not an.literal:
        return []
    rows = []
    for r in an.literal:
        what, nums = _literal_key(r, an)
        st = r["status"] + (f" at {r['t_fail']:.2f} s" if r["status"] == "diverged" else "")
        rows.append((r["title"], r["id"], st, what, nums))
    return [
        Heading("The paper's literal readings against our resolutions", 3),
        Para(
            "Each row runs one literal reading of the paper (everything else at our default) "
            "and compares it with the same run under our resolution (spec section 2, items "
            "in brackets); the reasons for each resolution are in the specification."
        ),
        Table(
            ("reading", "run", "status", "quantity", "value"),
            tuple(rows),
            caption="Literal readings",
        ),
    ]


#: Where each figure of the reproduction goes (by the stem's prefix): beside the table or the
#: explanation that cites it. A figure not listed goes to "Other figures" at the end.
_FIGURE_PLACES = {
    "fig02": "table3",
    "fig03": "table3",
    "fig04": "table3",
    "fig05": "table3",
    "fig06": "table3",
    "fig07": "table3",
    "fig08": "table3",
    "fig09": "table3",
    "fig12": "table4",
    "fig13": "table4",
    "fig16": "closed_form",
    "fig15": "wind_faults",
    "fig10": "estimator",
    "fig11": "sensitivity",
    "fig11b": "sensitivity",
    "fig14": "literal",
    "anim": "table3",  # the animation of the NFOC alpha = 0.9 run with wind and faults
}


def paper_report(an: Any) -> list[Block]:
    """The blocks of ``report.md`` / ``report.html`` for one reproduction."""
    from telecrane import __version__

    counts = _status_counts(an)
    errors = [o for o in an.outcomes.values() if o.status == "error"]
    blocks: list[Block] = [
        Heading("Reproduction of Tuan & Duong (2022), Section 4", 1),
        Para(
            "L.A. Tuan, L.V. Duong, *Neural fractional-order control of telescopic truck "
            "cranes*, Applied Mathematical Modelling 108 (2022) 807-824. Generated by "
            f"`telecrane reproduce` (telecrane {__version__}) from {len(an.outcomes)} runs: "
            + ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
            + f". Controller period Ts = {an.Ts:g} s, sampled-data scheme (zero-order hold, "
            "RK4 plant integration). Every number below is computed from the saved time "
            "series in `runs/`; nothing is tuned to the paper's values."
        ),
    ]
    if _coarse_ts(an):
        what = "Quick mode" if getattr(an, "quick", False) else "Non-default controller period"
        blocks.append(
            Para(
                f"**{what}** (Ts = {an.Ts:g} s; the paper's scenario and the full run use "
                f"Ts = {_scenario_ts():g} s): a first look, not a reproduction. The controller "
                "acts on samples held for one period, so Ts enters the closed loop itself and "
                "the numbers here are not the full run's to a few digits. The fault deviations "
                "Af, the settling times ts and the times at which unstable runs diverge depend "
                "strongly on Ts (Af can differ by large factors, ts and divergence times by "
                "seconds); the other metrics change too. The full run (`telecrane reproduce` "
                "without `--quick` or `--ts`) is the one to compare with the paper."
            )
        )
    if errors:
        blocks.append(
            Para(
                "Runs that failed (reported, the others went on): "
                + "; ".join(f"`{o.id}`: {o.message.splitlines()[0]}" for o in errors)
            )
        )
    figs: dict[str, list[Block]] = {}
    for stem, caption, png, svg in an.figures:
        place = _FIGURE_PLACES.get(stem.split("_", 1)[0], "other")
        figs.setdefault(place, []).append(Figure(png, caption, svg))
    blocks += comparison_blocks(an, 3)
    blocks += figs.pop("table3", [])
    blocks += comparison_blocks(an, 4, definitions=False)
    blocks += figs.pop("table4", [])
    blocks.append(Heading("Differences from the paper, explained", 2))
    for place, explain in (
        ("closed_form", _explain_closed_form),
        ("settling", _explain_settling),
        ("wind_faults", _explain_wind_faults),
        ("estimator", _explain_estimator),
        ("pid_smc", _explain_pid_smc),
        ("sensitivity", _explain_sensitivity),
        ("literal", _explain_literal),
    ):
        blocks += explain(an)
        blocks += figs.pop(place, [])
    if figs or an.missing_figures:
        blocks.append(Heading("Other figures", 2))
        blocks += [f for group in figs.values() for f in group]
    if an.missing_figures:
        blocks.append(Para("Figures not drawn: " + "; ".join(an.missing_figures)))
    blocks += [
        Heading("Files", 2),
        Bullets(
            (
                "`runs/<id>/timeseries.parquet`: t, the ten states, the inputs, the sliding "
                "variables and Lhat of every run (SI units, angles in rad, units in the schema; "
                "read with `telecrane.results.SimulationResult.load`, which checks it whole)",
                "`runs/<id>/scenario.toml`, `scenario.json`: the resolved configuration (load with "
                "`telecrane.config.load_scenario` or `telecrane simulate FILE`)",
                "`runs/<id>/metrics.json`, `tables/run_metrics.csv`: every metric of every run",
                "`tables/table3.csv`, `table4.csv` (+ `.md`): the tables above in long form",
                "`tables/closed_form.csv`, `literal_readings.csv`, `sensitivity.csv`, "
                "`estimator.csv`, `fault_readings.csv`, `swing.csv`: the numbers of the "
                "explanations",
                "`figures/*.png`, `*.svg`; `summary.csv`: status and wall time of every run; "
                "`reproduce.json`: the run list with every resolved scenario",
            )
        ),
    ]
    return blocks
