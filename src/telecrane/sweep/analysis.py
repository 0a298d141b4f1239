"""Summaries, sensitivity analysis and figures of a sweep's result table.

The table (``results.parquet``) has one row per draw and controller with the columns
``run_id, draw, controller, seed``, one column per uncertain input (named by its path, holding
the value the run used), one column per metric, and ``status, message, t_fail, wall_time``.
Every function here reads that table only.

Conventions: a run *fails* when its status is not ``"ok"`` (``"diverged"`` from the simulator,
``"error"`` when the run function raised). Statistics of metrics use the ``ok`` runs only and
say how many they used. For every metric a *larger value is worse* (true of overshoot, settling
time, steady-state error, deviations, IAE, effort and chattering); "worst case" means largest.
An infinite value is a real outcome (a settling time of ``inf``: the output never stayed in its
band) and is kept: it counts in quantiles, maxima and ranks (Spearman), and figures, which
cannot draw it, say how many such runs they leave out. NaN means "no value" and is dropped.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = [
    "failure_rates",
    "first_order_index",
    "metric_label",
    "metric_unit",
    "paired_comparison",
    "plot_distributions",
    "plot_failure_rates",
    "plot_sensitivity",
    "plot_worst_cases",
    "sensitivity",
    "summary",
    "wilson_interval",
    "worst_cases",
]


def _ok(df: pd.DataFrame) -> pd.DataFrame:
    return df[df["status"] == "ok"]


def _controllers(df: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(df["controller"]))


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion ``k / n`` (95 % by default).

    ``scipy.stats.binomtest(k, n).proportion_ci(confidence, method="wilson")``; returns
    ``(nan, nan)`` for ``n = 0``.
    """
    from scipy.stats import binomtest

    if n == 0:
        return (math.nan, math.nan)
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return (float(ci.low), float(ci.high))


def failure_rates(df: pd.DataFrame) -> pd.DataFrame:
    """Per controller: runs, failures (status != "ok"), rate, its 95 % Wilson interval, and the
    count of each status."""
    rows = []
    for c in _controllers(df):
        sub = df[df["controller"] == c]
        n, k = len(sub), int((sub["status"] != "ok").sum())
        lo, hi = wilson_interval(k, n)
        row = {"controller": c, "runs": n, "failures": k, "rate": k / n if n else math.nan}
        row.update({"rate_low95": lo, "rate_high95": hi})
        for s, cnt in sub["status"].value_counts().items():
            row[f"n_{s}"] = int(cnt)
        rows.append(row)
    out = pd.DataFrame(rows)
    counts = [c for c in out.columns if c.startswith("n_")]
    out[counts] = out[counts].fillna(0).astype(int)
    return out


def summary(df: pd.DataFrame, metrics: Sequence[str]) -> pd.DataFrame:
    """Per controller and metric over the ok runs: n (valued runs), n_inf, mean, std, median,
    p95, max and the draw of the maximum."""
    rows = []
    for c in _controllers(df):
        sub = _ok(df[df["controller"] == c])
        for m in metrics:
            v = sub[m].to_numpy(dtype=float)
            fin = ~np.isnan(v)
            row = {"controller": c, "metric": m, "n": int(fin.sum())}
            row["n_inf"] = int(np.isinf(v).sum())
            if fin.any():
                vv = v[fin]
                with np.errstate(invalid="ignore"):
                    std = float(vv.std(ddof=1)) if len(vv) > 1 else math.nan
                # linear interpolation between order statistics, except when an infinite
                # value is present (inf - inf): then the order statistic itself (inverted CDF)
                how = "linear" if np.all(np.isfinite(vv)) else "inverted_cdf"
                row.update(
                    mean=float(vv.mean()),
                    std=std,
                    median=float(np.quantile(vv, 0.5, method=how)),
                    p95=float(np.quantile(vv, 0.95, method=how)),
                    max=float(vv.max()),
                    worst_draw=int(sub["draw"].to_numpy()[fin][np.argmax(vv)]),
                )
            rows.append(row)
    return pd.DataFrame(rows)


def worst_cases(
    df: pd.DataFrame, metrics: Sequence[str], inputs: Sequence[str] = (), k: int = 5
) -> pd.DataFrame:
    """The ``k`` largest values of each metric per controller (ok runs), with their inputs.

    Failed runs are listed separately by :func:`failure_rates`; they have no metrics.
    """
    inputs = list(inputs)
    parts = []
    for c in _controllers(df):
        sub = _ok(df[df["controller"] == c])
        for m in metrics:
            top = sub[~np.isnan(sub[m].to_numpy(dtype=float))].nlargest(k, m)
            t = top[["controller", "draw", "seed", *inputs]].copy()
            t.insert(1, "metric", m)
            t.insert(2, "value", top[m].to_numpy())
            t.insert(3, "rank", np.arange(1, len(t) + 1))
            parts.append(t)
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def first_order_index(x: np.ndarray, y: np.ndarray, bins: int | None = None) -> float:
    """Given-data estimate of the first-order Sobol' index ``S = Var(E[y | x]) / Var(y)``.

    The draws are sorted by ``x`` and split into ``bins`` groups of (nearly) equal size
    (default ``round(sqrt(n))``); ``Var(E[y | x])`` is the between-group variance of the
    group means (a correlation ratio, eta^2). Its null bias ``(bins - 1) / (n - 1)`` is removed
    as in the adjusted eta^2 (epsilon^2): ``S = (eta^2 - b) / (1 - b)``, so an input without
    effect gives about 0 (slightly negative values are noise). Works on any design (random,
    LHS, Sobol') with independent inputs, unlike the pick-freeze estimators, which need their own
    design; it captures non-monotone effects that Spearman's rho misses.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Input and output samples (finite).
    bins : int, optional
        Number of groups, 2 <= bins <= n / 2.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = len(y)
    if n < 4:
        return math.nan
    m = bins or max(2, round(math.sqrt(n)))
    m = min(m, n // 2)
    total = float(((y - y.mean()) ** 2).sum())
    if total == 0.0:
        return math.nan
    groups = np.array_split(np.argsort(x, kind="stable"), m)
    between = sum(len(g) * (y[g].mean() - y.mean()) ** 2 for g in groups)
    eta2 = between / total
    b = (m - 1) / (n - 1)
    return float((eta2 - b) / (1.0 - b))


def sensitivity(df: pd.DataFrame, inputs: Sequence[str], metrics: Sequence[str]) -> pd.DataFrame:
    """Sensitivity of every metric to every uncertain input, per controller.

    ``rho``/``p_value``: Spearman rank correlation (``scipy.stats.spearmanr``) over the ok runs
    with a value (NaN dropped; inf kept, it ranks highest); rho in [-1, 1], positive when the
    metric grows with the input; the p-value tests rho = 0. ``S1``: first-order Sobol' index
    estimated from the same draws (:func:`first_order_index`) over the runs with finite values.
    Non-numeric inputs (a ``choice`` of strings) are skipped; a constant column gives NaN.

    The first pseudo-metric, ``failed``, is the failure indicator (1 when status != "ok") over
    *all* runs of the controller: its rho says which inputs drive failures (the other metrics,
    taken over the surviving runs only, cannot).
    """
    from scipy import stats

    rows = []
    num_inputs = [i for i in inputs if pd.api.types.is_numeric_dtype(df[i])]
    for c in _controllers(df):
        every = df[df["controller"] == c]
        sub = _ok(every)
        for m in ["failed", *metrics]:
            if m == "failed":
                sub = every.assign(failed=(every["status"] != "ok").astype(float))
            else:
                sub = _ok(every)
            y = sub[m].to_numpy(dtype=float)
            fin = ~np.isnan(y)
            finite = np.isfinite(y)
            for i in num_inputs:
                x = sub[i].to_numpy(dtype=float)
                n = int(fin.sum())
                rho = p = s1 = math.nan
                if n >= 3 and np.ptp(x[fin]) > 0 and len(np.unique(y[fin])) > 1:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        res = stats.spearmanr(x[fin], y[fin])
                    rho, p = float(res.statistic), float(res.pvalue)
                if finite.sum() >= 4 and np.ptp(x[finite]) > 0:
                    s1 = first_order_index(x[finite], y[finite])
                rows.append(
                    {
                        "controller": c,
                        "metric": m,
                        "input": i,
                        "rho": rho,
                        "p_value": p,
                        "S1": s1,
                        "n": n,
                    }
                )
    return pd.DataFrame(
        rows, columns=["controller", "metric", "input", "rho", "p_value", "S1", "n"]
    )


def paired_comparison(df: pd.DataFrame, metrics: Sequence[str]) -> pd.DataFrame:
    """Each controller against the first one, draw by draw (the sweep is paired).

    Per other controller and metric, over the draws where both runs are ok: ``n_pairs``, the
    median of ``other - reference``, and ``frac_better``, the fraction of draws where the other
    controller's value is smaller (better). ``only_ref_failed`` / ``only_other_failed`` count
    draws where exactly one of the two failed.
    """
    ctrls = _controllers(df)
    if len(ctrls) < 2:
        return pd.DataFrame()
    ref = ctrls[0]
    piv = df.set_index(["draw", "controller"])
    rows = []
    for other in ctrls[1:]:
        a = piv.xs(ref, level="controller")
        b = piv.xs(other, level="controller")
        a, b = a.align(b, join="inner", axis=0)
        ok_a, ok_b = a["status"] == "ok", b["status"] == "ok"
        both = ok_a & ok_b
        for m in metrics:
            d = (b.loc[both, m] - a.loc[both, m]).to_numpy(dtype=float)
            d = d[~np.isnan(d)]
            rows.append(
                {
                    "reference": ref,
                    "other": other,
                    "metric": m,
                    "n_pairs": len(d),
                    "median_diff": float(np.median(d)) if len(d) else math.nan,
                    "frac_better": float((d < 0).mean()) if len(d) else math.nan,
                    "only_ref_failed": int((~ok_a & ok_b).sum()),
                    "only_other_failed": int((ok_a & ~ok_b).sum()),
                }
            )
    return pd.DataFrame(rows)


# ------------------------------------------------------------------------------ figures
def metric_unit(name: str) -> str | None:
    """Unit of a metric column of ``run_case`` (``"ess_psi"`` -> ``"deg"``), None if unknown.

    Taken from :mod:`telecrane.metrics`: ``metrics._unit`` for the output metrics ``Mp, ts,
    ess, IAE`` of ``psi, q, s, theta`` (angles in deg, lengths in m,
    ``Mp`` in % except theta's peak in deg), and the input units of
    :data:`telecrane.crane.model.INPUT_UNITS` for ``peak, effort`` (per second for
    ``chattering``) of ``Mh, Fl, Fe``, as in :func:`telecrane.metrics.input_metrics`. A column
    of another runner has no known unit.
    """
    from telecrane import metrics as tm
    from telecrane.crane.model import INPUT_NAMES, INPUT_UNITS
    from telecrane.results import OUTPUT_NAMES

    metric, sep, sig = name.partition("_")
    if not sep:
        return None
    if metric in tm.OUTPUT_METRICS and sig in OUTPUT_NAMES:
        return tm._unit(sig, metric)
    if metric in ("Aw", "Af") and sig in OUTPUT_NAMES:  # deviations: the unit of ess
        return tm._unit(sig, "ess")
    if sig in INPUT_NAMES and metric in ("peak", "effort", "chattering"):
        unit = dict(zip(INPUT_NAMES, INPUT_UNITS, strict=True))[sig]
        return f"{unit}/s" if metric == "chattering" else unit
    return None


def metric_label(name: str) -> str:
    """Axis label of a metric column: its name and unit, e.g. ``"ess_psi [deg]"``."""
    unit = metric_unit(name)
    return name if unit is None else f"{name} [{unit}]"


def _annotate_empty(ax, x: float, text: str) -> None:
    """A visible note at data x, mid-height of the axes (an empty group is not a blank)."""
    ax.text(
        x,
        0.5,
        text,
        transform=ax.get_xaxis_transform(),
        ha="center",
        va="center",
        fontsize=7,
        color="C3",
    )


def _plt():
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "cairo"):
        import os

        if not os.environ.get("DISPLAY"):
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, max(1, n))
    return math.ceil(n / cols), cols


def plot_distributions(df: pd.DataFrame, metrics: Sequence[str], path: str | Path) -> Path:
    """Box plots (with every run as a point) of each metric per controller, ok runs only."""
    plt = _plt()
    ctrls = _controllers(df)
    nr, nc = _grid(len(metrics))
    fig, axes = plt.subplots(nr, nc, figsize=(3.6 * nc, 2.9 * nr), squeeze=False)
    rng = np.random.default_rng(0)  # jitter of the points only
    for ax, m in zip(axes.flat, metrics, strict=False):
        data = []
        n_ok = []
        n_inf = 0
        for c in ctrls:
            v = _ok(df[df["controller"] == c])[m].to_numpy(dtype=float)
            n_ok.append(len(v))
            n_inf += int(np.isinf(v).sum())
            data.append(v[np.isfinite(v)])
        ax.boxplot(data, tick_labels=ctrls, showfliers=False)
        for j, v in enumerate(data):
            ax.plot(1 + j + rng.uniform(-0.15, 0.15, len(v)), v, ".", ms=3, alpha=0.5)
            if not len(v):
                _annotate_empty(ax, 1 + j, "0 ok runs" if n_ok[j] == 0 else "no finite value")
        ax.set_title(m + (f"  (+{n_inf} inf, not drawn)" if n_inf else ""), fontsize=9)
        ax.set_ylabel(metric_label(m), fontsize=8)
        allv = np.concatenate([v for v in data if len(v)]) if any(len(v) for v in data) else []
        if len(allv) and np.all(allv > 0) and allv.max() / allv.min() > 100:
            ax.set_yscale("log")
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(metrics) :]:
        ax.set_visible(False)
    fig.suptitle("Metric distributions per controller (ok runs)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_failure_rates(df: pd.DataFrame, path: str | Path) -> Path:
    """Failure rate per controller with its 95 % Wilson interval."""
    plt = _plt()
    fr = failure_rates(df)
    fig, ax = plt.subplots(figsize=(1.6 + 1.2 * len(fr), 3.0))
    x = np.arange(len(fr))
    rate = fr["rate"].to_numpy(float)
    err = np.clip(np.vstack([rate - fr["rate_low95"], fr["rate_high95"] - rate]), 0.0, None)
    ax.bar(x, 100 * rate, color="C3", alpha=0.7)
    ax.errorbar(x, 100 * rate, yerr=100 * err, fmt="none", ecolor="k", capsize=4)
    for xi, (k, n) in enumerate(zip(fr["failures"], fr["runs"], strict=True)):
        ax.annotate(
            f"{k}/{n}",
            (xi, 100 * rate[xi]),
            xytext=(14, 3),
            textcoords="offset points",
            ha="left",
            va="bottom",
            fontsize=8,
        )
    ax.set_xticks(x, fr["controller"])
    ax.set_ylabel("failed runs [%] (95 % Wilson CI)")
    ax.set_ylim(0, max(5.0, 110 * float(np.nanmax(fr["rate_high95"]))))
    ax.set_title("Failure rate (status != ok)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_worst_cases(df: pd.DataFrame, metrics: Sequence[str], path: str | Path) -> Path:
    """Exceedance curves P(metric > v) per controller; the worst draw of each is labelled."""
    plt = _plt()
    ctrls = _controllers(df)
    nr, nc = _grid(len(metrics))
    fig, axes = plt.subplots(nr, nc, figsize=(3.6 * nc, 2.9 * nr), squeeze=False)
    for ax, m in zip(axes.flat, metrics, strict=False):
        n_inf = 0
        drawn: list[float] = []
        for j, c in enumerate(ctrls):
            sub = _ok(df[df["controller"] == c])
            v = sub[m].to_numpy(dtype=float)
            d = sub["draw"].to_numpy()
            v, d = v[~np.isnan(v)], d[~np.isnan(v)]
            n = len(v)
            n_inf += int(np.isinf(v).sum())
            fin = np.isfinite(v)
            v, d = v[fin], d[fin]
            if not len(v):
                # no curve to draw: say so in the legend and on the axes
                why = "0 ok runs" if len(sub) == 0 else "no finite value"
                ax.plot([], [], color=f"C{j}", label=f"{c}: {why}")
                ax.text(
                    0.03,
                    0.06 + 0.1 * j,
                    f"{c}: {why}",
                    transform=ax.transAxes,
                    fontsize=7,
                    color=f"C{j}",
                )
                continue
            order = np.argsort(v)
            v, d = v[order], d[order]
            drawn += [float(v[0]), float(v[-1])]
            # P(metric >= v_i) over all valued runs (inf counts as exceeding every v)
            exc = 1.0 - np.arange(len(v)) / n
            ax.step(v, exc, where="post", color=f"C{j}", label=c)
            ax.annotate(f"#{d[-1]}", (v[-1], exc[-1]), fontsize=7, color=f"C{j}")
        ax.set_yscale("log")
        if drawn and min(drawn) > 0 and max(drawn) / min(drawn) > 100:
            ax.set_xscale("log")
        ax.set_title(m + (f"  (+{n_inf} inf)" if n_inf else ""), fontsize=9)
        ax.set_xlabel(f"v: {metric_label(m)}", fontsize=7)
        ax.set_ylabel("P(metric >= v)", fontsize=7)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(metrics) :]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("Worst cases: exceedance per controller (#: worst draw)", fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_sensitivity(sens: pd.DataFrame, path: str | Path) -> Path:
    """Heat maps of Spearman's rho (inputs x metrics), one panel per controller.

    The ``failed`` column (failure indicator over all runs) is drawn when any run failed.
    """
    plt = _plt()
    ctrls = list(dict.fromkeys(sens["controller"]))
    inputs = list(dict.fromkeys(sens["input"]))
    metrics = [
        m
        for m in dict.fromkeys(sens["metric"])
        if sens.loc[sens["metric"] == m, "rho"].notna().any()
    ]
    fig, axes = plt.subplots(
        1,
        len(ctrls),
        figsize=(1.5 + 0.55 * len(metrics) * len(ctrls), 1.4 + 0.4 * len(inputs)),
        squeeze=False,
    )
    im = None
    for ax, c in zip(axes.flat, ctrls, strict=True):
        sub = sens[sens["controller"] == c].pivot(index="input", columns="metric", values="rho")
        sub = sub.reindex(index=inputs, columns=metrics)
        im = ax.imshow(sub.to_numpy(float), cmap="RdBu_r", vmin=-1, vmax=1, aspect="auto")
        ax.set_xticks(range(len(metrics)), metrics, rotation=70, fontsize=7)
        ax.set_yticks(range(len(inputs)), inputs if ax is axes.flat[0] else [], fontsize=7)
        for (i, j), r in np.ndenumerate(sub.to_numpy(float)):
            if np.isfinite(r):
                ax.text(j, i, f"{r:.2f}", ha="center", va="center", fontsize=6)
        ax.set_title(c, fontsize=9)
    if im is not None:
        fig.colorbar(im, ax=list(axes.flat), shrink=0.8, label="Spearman rho")
    fig.suptitle(
        "Sensitivity: Spearman rank correlation of each metric with each input", fontsize=10, y=1.06
    )
    return _save(fig, path)


def _save(fig, path: str | Path) -> Path:
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
