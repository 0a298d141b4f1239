"""The report's "Differences from the paper, explained": each section states measured numbers.

One function per section (:data:`SECTIONS`), each taking the :class:`Analysis` and returning
report blocks; every number comes from the analysis, none is written here.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from telecrane.report import Block, Bullets, Heading, Para, Table, fmt
from telecrane.reproduce.narrative.tables import OUT_TITLE, cell, finite
from telecrane.reproduce.plan import NFOC_ORDERS

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.reproduce.analysis import Analysis

__all__ = ["SECTIONS"]


def _row(rows: list[dict], **match: object) -> dict | None:
    """The first row whose fields equal ``match`` (None if none does)."""
    for r in rows:
        if all(r.get(k) == v for k, v in match.items()):
            return r
    return None


def _explain_closed_form(an: Analysis) -> list[Block]:
    blocks: list[Block] = [Heading("Steady-state errors and the Mittag-Leffler decay", 3)]
    if not an.closed_form:
        return [*blocks, Para("No undisturbed NFOC run is available, so no prediction.")]
    items = []
    for r in an.closed_form:
        ours_ess, paper_ess, _ = cell(an.table3, f"FO = {r['alpha']:g}", "ess", r["output"])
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
            f"alpha = {r['alpha']:g}, {OUT_TITLE[r['output']]}: our ess is "
            f"{fmt(ours_ess)} {unit} at t = {r['t_end']:g} s; the closed-form "
            f"Mittag-Leffler prediction is {fmt(r['ess_pred'])} {unit} "
            f"(numerical error estimate {fmt(r['ess_pred_err'])}); Table 3 reports "
            f"{fmt(paper_ess)}. {verdict[0].upper() + verdict[1:]}. The measured sliding "
            f"variable stays within {fmt(r['e_dev_rel'])} |e(0)| of its closed form."
        )
    frac = [r for r in an.closed_form if r["alpha"] < 1 and r["output"] == "psi"]
    text = (
        "Under exact model cancellation each sliding variable obeys D^alpha e + lam e = "
        "-eta sgn(e) (docs/model.md#item-20), so e(t) = e(0) E_alpha(-lam t^alpha) + (eta/lam)"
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


def _explain_settling(an: Analysis) -> list[Block]:
    items = []
    for r in an.closed_form:
        ours, paper, _ = cell(an.table3, f"FO = {r['alpha']:g}", "ts", r["output"])
        items.append(
            f"alpha = {r['alpha']:g}, {OUT_TITLE[r['output']]} (lam = {r['lam']:g}): our ts = "
            f"{fmt(ours)} s, the closed form gives {fmt(r['ts_pred'])} s; Table 3: "
            f"{fmt(paper)} s."
        )
    if not items:
        return []
    diffs = [cell(an.table3, f"FO = {r['alpha']:g}", "ts", r["output"]) for r in an.closed_form]
    gaps = [o - p for o, p, _ in diffs if finite(o) and finite(p)]

    def _agree(name: str) -> float:
        vals = [
            abs(r["ts_meas"] - r["ts_pred"])
            for r in an.closed_form
            if r["output"] == name and finite(r["ts_meas"]) and finite(r["ts_pred"])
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


def _explain_wind_faults(an: Analysis) -> list[Block]:
    w0 = next((r for r in getattr(an, "wind", []) if "wB" in r), None)
    items = []
    for alpha in NFOC_ORDERS:
        b = f"FO = {alpha:g}"
        parts = []
        for m in ("Aw", "Af"):
            for o in ("psi", "theta", "q", "s"):
                ours, paper, _note = cell(an.table3, b, m, o)
                parts.append(f"{m} {o}: ours {fmt(ours)}, paper {fmt(paper)}")
        items.append(f"alpha = {alpha:g}: " + "; ".join(parts) + ".")
    smc = [
        f"{m} {o}: ours {fmt(cell(an.table4, 'Extended SMC', m, o)[0])}, paper "
        f"{fmt(cell(an.table4, 'Extended SMC', m, o)[1])}"
        for m in ("Aw", "Af")
        for o in ("psi", "theta", "q", "s")
    ]
    items.append("SMC: " + "; ".join(smc) + ".")
    blocks: list[Block] = [
        Heading("Deviations under wind (Aw) and faults (Af)", 3),
        Para(
            "Aw and Af are differences between paired runs of the same controller (degrees for "
            "psi and theta, metres for q and s; the paper states no unit, docs/model.md#item-27)."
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
    return [*blocks, *_wind_channels(an), *_fault_readings(an)]


def _wind_channels(an: Analysis) -> list[Block]:
    """Where the wind deviations come from, channel by channel (quasi-static estimates)."""
    blocks: list[Block] = []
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
    return blocks


def _fault_readings(an: Analysis) -> list[Block]:
    """The luff fault's two readings (docs/model.md#item-8) beside the paper's Af."""
    blocks: list[Block] = []
    fr = an.faults
    sent = []
    for ctrl in ("nfoc", "smc"):
        lit = _row(fr, controller=ctrl, reading="literal Delta")
        e80 = _row(fr, controller=ctrl, reading="80 % efficiency")
        if lit is None or e80 is None:
            continue
        label = "NFOC (alpha = 1)" if ctrl == "nfoc" else "SMC"
        paper = (
            cell(an.table3, "FO = 1", "Af", "psi")[1]
            if ctrl == "nfoc"
            else cell(an.table4, "Extended SMC", "Af", "psi")[1]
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
        if finite(paper) and finite(lo) and lo < paper < hi:
            s += ", between the two readings: it cannot be reproduced from the printed data."
        else:
            s += "."
        sent.append(s)
    if sent:
        lead = "The luff fault (8) has two readings (docs/model.md#item-8). "
        blocks.append(Para(lead + " ".join(sent)))
    return blocks


def _explain_estimator(an: Analysis) -> list[Block]:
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


def _explain_pid_smc(an: Analysis) -> list[Block]:
    out: list[Block] = [Heading("PID (59) and SMC (60)", 3)]
    oc = an.outcomes.get("pid-none")
    if oc is not None:
        ours_mp, paper_mp, _ = cell(an.table4, "PID (59) as printed", "Mp", "psi")
        if oc.status == "diverged":
            t = (
                f"The PID (59) as printed diverges at t = {oc.t_fail:.2f} s without any "
                f"disturbance ({oc.message.splitlines()[0] if oc.message else ''}), so Table "
                f"4's finite PID values (e.g. luff Mp = {fmt(paper_mp)} %) cannot come from "
                "it: the printed gains make the linearised loop unstable (docs/model.md#item-23)."
            )
        else:
            t = (
                f"The PID (59) as printed ends with status '{oc.status}'; its luff Mp is "
                f"{fmt(ours_mp)} % (Table 4: {fmt(paper_mp)} %)."
            )
        sp = [
            f"{m} {o} {fmt(cell(an.table4, TABLE_STAB, m, o)[0])}"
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
        mp, paper_mp, _ = cell(an.table4, "Extended SMC", "Mp", "theta")
        out.append(
            Para(
                f"SMC swing: our theta ranges over [{fmt(s_none['theta_min'])}, "
                f"{fmt(s_none['theta_max'])}] deg (peak |theta| = {fmt(mp)} deg). The paper is "
                "inconsistent here (docs/model.md#item-26): Table 4 prints "
                f"Mp = {fmt(paper_mp)} deg, the "
                f"text theta_min = {fmt(s_none['paper_theta_min'])} and theta_max = "
                f"{fmt(s_none['paper_theta_max'])} deg. The SMC is run with the working sign "
                "-K sgn(s) (docs/model.md#item-22); the printed +K sgn(s) is in the literal "
                "readings below."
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


def _explain_sensitivity(an: Analysis) -> list[Block]:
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
        vals = [r.get(f"maxdev_{o}") for r in an.sensitivity if finite(r.get(f"maxdev_{o}"))]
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


def _literal_key(r: dict, an: Analysis) -> tuple[str, str]:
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


def _explain_literal(an: Analysis) -> list[Block]:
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
            "and compares it with the same run under our resolution (the items of docs/model.md "
            "in brackets); the reasons for each resolution are there."
        ),
        Table(
            ("reading", "run", "status", "quantity", "value"),
            tuple(rows),
            caption="Literal readings",
        ),
    ]


#: The sections of "Differences from the paper, explained", in order, each with the place
#: name its figures go to (see :data:`telecrane.reproduce.narrative.FIGURE_PLACES`).
SECTIONS: tuple[tuple[str, Callable[[Analysis], list[Block]]], ...] = (
    ("closed_form", _explain_closed_form),
    ("settling", _explain_settling),
    ("wind_faults", _explain_wind_faults),
    ("estimator", _explain_estimator),
    ("pid_smc", _explain_pid_smc),
    ("sensitivity", _explain_sensitivity),
    ("literal", _explain_literal),
)
