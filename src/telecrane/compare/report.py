"""The comparison report: tables (CSV), figures (PNG) and report.md / report.html.

Every number in the report is computed here from the result table by
:mod:`telecrane.compare.stats`; the sentences only state them. The document model and the
renderers are :mod:`telecrane.report`'s (the same as ``telecrane reproduce``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from telecrane.compare import stats
from telecrane.report import (
    Bullets,
    Figure,
    Heading,
    Para,
    Table,
    fmt,
    render_html,
    render_markdown,
)

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.compare.spec import CompareSpec

__all__ = ["DIST_GROUPS", "REPORT_FILES", "estimator_pairs", "write_report"]

_OUT = ("psi", "q", "s", "theta")
_IN = ("Mh", "Fl", "Fe")
#: The metric groups of the distribution figures and tables (one figure per group).
DIST_GROUPS: dict[str, tuple[str, ...]] = {
    "ess": tuple(f"ess_{o}" for o in _OUT),
    "deviations": (*(f"Aw_{o}" for o in _OUT), *(f"Af_{o}" for o in _OUT)),
    "settling": (*(f"ts_{o}" for o in _OUT[:3]), *(f"IAE_{o}" for o in _OUT)),
    "inputs": (*(f"effort_{i}" for i in _IN), *(f"chattering_{i}" for i in _IN)),
}
#: The tables written beside the report.
REPORT_FILES = (
    "report.md",
    "report.html",
    "ranking.csv",
    "failure_rates.csv",
    "metric_summary.csv",
    "paired.csv",
    "estimator.csv",
)


def _plt():
    from telecrane.sweep.analysis import _plt as plt

    return plt()


def _failure_figure(fails: pd.DataFrame, path: Path) -> Path:
    from telecrane.sweep.analysis import _save

    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(4.0, 1.1 * len(fails) + 2), 3.2))
    x = np.arange(len(fails))
    rate = fails["rate"].to_numpy(dtype=float)
    err = np.vstack([rate - fails["low95"], fails["high95"] - rate])
    ax.bar(x, 100 * rate, color="C3", alpha=0.7)
    ax.errorbar(x, 100 * rate, yerr=100 * err, fmt="none", ecolor="k", capsize=4)
    ax.set_xticks(x, fails["controller"], rotation=20, fontsize=8)
    ax.set_ylabel("failed runs [%]")
    ax.set_ylim(0, 100)
    ax.set_title("Failures with 95 % Wilson intervals (scipy binomtest)", fontsize=9)
    return _save(fig, path)


def _dist_blocks(table: pd.DataFrame, fig_dir: Path) -> tuple[list[Any], pd.DataFrame]:
    from telecrane.sweep.analysis import metric_label, plot_distributions
    from telecrane.sweep.analysis import summary as metric_summary

    blocks: list[Any] = [Heading("Metric distributions (ok runs)", 2)]
    frames = []
    labels = list(dict.fromkeys(table["controller"]))
    for group, metrics in DIST_GROUPS.items():
        ms = [m for m in metrics if m in table.columns]
        if not ms:
            continue
        png = plot_distributions(table, ms, fig_dir / f"compare_{group}.png")
        summ = metric_summary(table, ms)
        frames.append(summ)
        rows = []
        for m in ms:
            cells = [metric_label(m)]
            for c in labels:
                r = summ[(summ["controller"] == c) & (summ["metric"] == m)]
                if r.empty or int(r["n"].iloc[0]) == 0:
                    cells.append("no ok run")
                    continue
                r = r.iloc[0]
                cells.append(f"{fmt(r['median'])} / {fmt(r['p95'])} / {fmt(r['max'])}")
            rows.append(tuple(cells))
        blocks.append(
            Table(
                header=("metric", *labels),
                rows=tuple(rows),
                caption=f"{group}: median / p95 / max over the ok runs",
            )
        )
        blocks.append(Figure(png, f"{group}: distribution per controller (every ok run a point)"))
    out = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    return blocks, out


def _paired_blocks(paired: pd.DataFrame, reference: str) -> list[Any]:
    from telecrane.sweep.analysis import metric_label

    blocks: list[Any] = [
        Heading(f"Paired differences against {reference}", 2),
        Para(
            "Draw by draw over the draws where both ran to the end: the median of other - "
            f"{reference} with a percentile-bootstrap 95 % interval ({stats.BOOTSTRAP} resamples "
            "of the draws), the draws where the other is better (smaller) / worse, and the "
            "two-sided sign test's p-value (ties dropped). Negative = the other is better."
        ),
    ]
    if paired.empty:
        return [*blocks, Para("Only one controller: nothing to pair.")]
    rows = []
    for _, r in paired.iterrows():
        rows.append(
            (
                r["other"],
                metric_label(r["metric"]),
                str(r["n_pairs"]),
                f"{fmt(r['median_diff'])} [{fmt(r['diff_low95'])}, {fmt(r['diff_high95'])}]",
                f"{r['n_better']} / {r['n_worse']}",
                fmt(r["p_sign"], 2),
                f"{r['only_ref_failed']} / {r['only_other_failed']}",
            )
        )
    header = ("other", "metric", "pairs", "median diff [95 %]", "better / worse", "p (sign)")
    blocks.append(
        Table(
            header=(*header, f"only {reference} / only other failed"),
            rows=tuple(rows),
        )
    )
    return blocks


def estimator_pairs(spec: CompareSpec) -> list[tuple[str, str]]:
    """Pairs ``(with, without)`` of entries that differ only in ``use_estimator``."""

    def key(e: Any) -> tuple:
        rest = tuple((p, repr(v)) for p, v in e.overrides if p != "controller.use_estimator")
        return (e.controller, e.alpha, e.gains_source, rest)

    out = []
    for off in spec.entries:
        if off.use_estimator is not False:
            continue
        for on in spec.entries:
            if on is not off and on.use_estimator is not False and key(on) == key(off):
                out.append((on.label, off.label))
                break
    return out


def _estimator_figure(spec: CompareSpec, table: pd.DataFrame, path: Path) -> Path | None:
    """Re-simulate one draw for every estimator entry and plot Lhat against L_true - L_nom."""
    from telecrane.compare.runner import INPUTS
    from telecrane.scenario import Scenario
    from telecrane.simulation import simulate
    from telecrane.sweep.analysis import _save
    from telecrane.sweep.engine import build_tasks

    labels = [c for c in dict.fromkeys(table["controller"]) if _has_estimator(table, c)]
    if not labels:
        return None
    ok = table[(table["status"] == "ok") & table["controller"].isin(labels)]
    if ok.empty:
        return None
    draw = (
        int(ok.loc[ok["plant.mp"].idxmax(), "draw"]) if "plant.mp" in ok else int(ok["draw"].min())
    )
    tasks = [t for t in build_tasks(spec.sweep) if t.draw == draw and t.controller in labels]
    plt = _plt()
    fig, axes = plt.subplots(len(tasks), 3, figsize=(11, 2.4 * len(tasks)), squeeze=False)
    for row, t in zip(axes, tasks, strict=True):
        import dataclasses

        res = simulate(dataclasses.replace(Scenario.from_dict(t.config), seed=t.seed))
        for j, (ax, name) in enumerate(zip(row, INPUTS, strict=True)):
            ax.plot(res.t, res.Lhat[:, j], lw=1.1, label="Lhat")
            ax.plot(res.t, res.H[:, j], "--", lw=1.0, label="L_true - L_nom")
            ax.set_title(f"{t.controller}: {name}", fontsize=8)
            ax.tick_params(labelsize=7)
            if j == 0:
                ax.legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]", fontsize=8)
    fig.suptitle(f"Estimator output and lumped mismatch, draw {draw}", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def _has_estimator(table: pd.DataFrame, label: str) -> bool:
    cols = [f"Lhat_err_{i}" for i in _IN if f"Lhat_err_{i}" in table.columns]
    sub = table[table["controller"] == label]
    return bool(cols) and bool(np.isfinite(sub[cols].to_numpy(dtype=float)).any())


def _estimator_blocks(
    spec: CompareSpec, table: pd.DataFrame, fig_dir: Path
) -> tuple[list[Any], pd.DataFrame]:
    from telecrane.compare.runner import T_EST_FRACTION

    blocks: list[Any] = [Heading("Estimator: Lhat against L_true - L_nom", 2)]
    rows, recs = [], []
    for c in dict.fromkeys(table["controller"]):
        if not _has_estimator(table, c):
            continue
        sub = table[(table["controller"] == c) & (table["status"] == "ok")]
        rec = {"controller": c}
        for i in _IN:
            for what in ("Lhat_err", "Lmis_rms", "Lhat_rms"):
                rec[f"{what}_{i}"] = float(np.nanmedian(sub[f"{what}_{i}"].to_numpy(dtype=float)))
        recs.append(rec)
        rows.append(
            (c, *(f"{fmt(rec[f'Lhat_err_{i}'])} ({fmt(rec[f'Lmis_rms_{i}'])})" for i in _IN))
        )
    if rows:
        blocks.append(
            Table(
                header=("controller", *(f"{i}: err (RMS L)" for i in _IN)),
                rows=tuple(rows),
                caption=(
                    "median over ok draws of RMS(Lhat - L) / RMS(L) for t >= "
                    f"{T_EST_FRACTION:.3g} t_end (RMS of L in N m / N in brackets)"
                ),
            )
        )
        png = _estimator_figure(spec, table, fig_dir / "compare_estimator.png")
        if png is not None:
            blocks.append(Figure(png, "Lhat (solid) and L_true - L_nom (dashed), one draw"))
    else:
        blocks.append(Para("No entry reported estimator metrics."))
    pairs = estimator_pairs(spec)
    if pairs:
        blocks.append(_with_without_table(table, pairs))
    return blocks, pd.DataFrame(recs)


def _with_without_table(table: pd.DataFrame, pairs: Sequence[tuple[str, str]]) -> Table:
    ms = [m for m in ("ess_psi", "ess_q", "ess_s", "Aw_q", "Aw_psi") if m in table.columns]
    rows = []
    for on, off in pairs:
        cells = [f"{on} / {off}"]
        for lab in (on, off):
            sub = table[table["controller"] == lab]
            cells.append(str(int((sub["status"] != "ok").sum())))
        for m in ms:
            med = []
            for lab in (on, off):
                v = table[(table["controller"] == lab) & (table["status"] == "ok")][m]
                med.append(float(np.median(v)) if len(v) else math.nan)
            ratio = med[1] / med[0] if med[0] > 0 else math.nan
            cells.append(f"{fmt(med[0])} / {fmt(med[1])} (x{fmt(ratio, 3)})")
        rows.append(tuple(cells))
    return Table(
        header=("with / without", "failures with", "failures without", *ms),
        rows=tuple(rows),
        caption="With and without the estimator (same gains): median over ok runs, ratio off/on",
    )


def _setup_blocks(spec: CompareSpec, table: pd.DataFrame) -> list[Any]:
    sw = spec.sweep
    base = dict(sw.base_set)
    lines = [
        f"{sw.draws} draws ({sw.design}, seed {sw.seed}), every controller on the same draws "
        f"and sensor-noise seeds; disturbance {sw.disturbance}; "
        f"t_end = {base.get('t_end', 'paper default')} s, "
        f"Ts = {base.get('Ts', 'paper default')} s.",
        "Held-out check: the seed differs from "
        + (", ".join(f"{k} = {v}" for k, v in sorted(spec.checked_seeds.items())) or "(none)")
        + ".",
    ]
    if spec.deviations:
        lines.append(
            "Aw and Af: each draw is also run without faults and without wind (same plant and "
            "noise); Aw = max over t >= wind onset of |y_wind - y_calm|, Af = max over t >= first "
            "fault onset of |y_wind+faults - y_wind|."
        )
    if sw.draws < 64:
        lines.append(
            f"Only {sw.draws} draws: a smoke run, not the held-out comparison (>= 64 draws)."
        )
    inputs = [f"`{p.path}`: {p.dist.kind} {dict(p.dist.params)} ({p.scale})" for p in sw.params]
    entries = [
        f"`{e.label}`: {e.controller}"
        + (f", alpha {e.alpha:g}" if e.alpha is not None else "")
        + f", gains {e.gains_source}"
        + (f", use_estimator = {e.use_estimator}" if e.use_estimator is not None else "")
        for e in spec.entries
    ]
    return [
        Heading("Set-up", 2),
        Bullets(tuple(lines)),
        Para("Uncertain quantities (true plant only; the controllers keep the nominal model):"),
        Bullets(tuple(inputs)),
        Para("Controllers:"),
        Bullets(tuple(entries)),
    ]


def _ranking_blocks(rank: pd.DataFrame, metrics: Sequence[str]) -> list[Any]:
    rows = tuple(
        (
            str(r["place"]),
            r["controller"],
            f"{r['mean_rank']:.3f} [{r['low95']:.3f}, {r['high95']:.3f}]",
            f"{r['p_first']:.3f}",
            str(r["failures"]),
        )
        for _, r in rank.iterrows()
    )
    return [
        Heading("Ranking", 2),
        Para(
            "Computed, not chosen: within each draw and metric the controllers are ranked "
            "(1 = smallest value; a failed run ranks after every finished one; ties share the "
            "average rank); the mean over metrics and draws orders them. 95 % percentile-"
            f"bootstrap intervals over the draws ({stats.BOOTSTRAP} resamples); P(first) = the "
            f"share of resamples in which the controller has the best mean rank. Metrics: "
            f"{', '.join(metrics)}."
        ),
        Table(("place", "controller", "mean rank [95 %]", "P(first)", "failures"), rows),
    ]


def write_report(spec: CompareSpec, table: pd.DataFrame, out: str | Path) -> dict[str, Path]:
    """Write the tables, figures and report.md / report.html of a finished comparison.

    Returns the written files by name.
    """
    out = Path(out)
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    rank_by = [m for m in spec.rank_by if m in table.columns]
    rank = stats.ranking(table, rank_by)
    fails = stats.failure_table(table)
    dist_blocks, summ = _dist_blocks(table, fig_dir)
    metrics = [m for g in DIST_GROUPS.values() for m in g if m in table.columns]
    paired = stats.paired_differences(table, metrics, spec.reference)
    est_blocks, est = _estimator_blocks(spec, table, fig_dir)
    for name, frame in (
        ("ranking.csv", rank),
        ("failure_rates.csv", fails),
        ("metric_summary.csv", summ),
        ("paired.csv", paired),
        ("estimator.csv", est),
    ):
        frame.to_csv(out / name, index=False)
        files[name] = out / name
    fail_png = _failure_figure(fails, fig_dir / "compare_failures.png")
    fail_rows = tuple(
        (
            r["controller"],
            str(r["runs"]),
            str(r["failures"]),
            f"{100 * r['rate']:.1f} % [{100 * r['low95']:.1f}, {100 * r['high95']:.1f}]",
        )
        for _, r in fails.iterrows()
    )
    blocks: list[Any] = [
        Heading(f"Comparison: {spec.name}", 1),
        *([Para(spec.description)] if spec.description else []),
        *_setup_blocks(spec, table),
        *_ranking_blocks(rank, rank_by),
        Heading("Failures", 2),
        Table(("controller", "runs", "failed", "rate [95 % Wilson]"), fail_rows),
        Figure(fail_png, "Failure rate per controller with its 95 % Wilson interval"),
        *dist_blocks,
        *_paired_blocks(paired, spec.reference),
        *est_blocks,
    ]
    md = out / "report.md"
    md.write_text(render_markdown(blocks, out), encoding="utf-8")
    html = out / "report.html"
    html.write_text(render_html(blocks, f"telecrane compare: {spec.name}"), encoding="utf-8")
    files.update({"report.md": md, "report.html": html})
    for p in sorted(fig_dir.glob("compare_*.png")):
        files[p.name] = p
    return files
