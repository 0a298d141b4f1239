"""The statistics of a comparison, computed from its result table (one row per draw and entry).

Every function reads the tidy table of :func:`telecrane.sweep.run_sweep` (``draw``,
``controller``, ``status`` and one column per metric; smaller is better for every metric used
here) and returns a pandas DataFrame.

- :func:`failure_table`: failures (status != ok) per entry with the 95 % Wilson score interval
  of ``scipy.stats.binomtest(k, n).proportion_ci(method="wilson")``.
- :func:`paired_differences`: every entry against the reference, draw by draw: the median of
  ``other - reference`` with a percentile-bootstrap 95 % interval (resampling draws) and the
  two-sided sign test of "better on more draws than worse" (``scipy.stats.binomtest``).
- :func:`ranking`: the mean rank over draws and metrics (rank 1 = smallest value within a draw;
  a failed run ranks last in every metric of its draw; ties share the average rank), with a
  percentile-bootstrap 95 % interval over draws; the order comes from these numbers only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from telecrane.sweep.analysis import wilson_interval

__all__ = [
    "BOOTSTRAP",
    "failure_table",
    "paired_differences",
    "rank_matrix",
    "ranking",
    "wilson_ci",
]

#: Bootstrap resamples of the intervals (seeded: the report is reproducible).
BOOTSTRAP = 2000


def _labels(df: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(df["controller"]))


#: 95 % Wilson score interval of ``k`` failures in ``n`` runs: the sweep's own
#: (:func:`telecrane.sweep.analysis.wilson_interval`, ``scipy.stats.binomtest``).
wilson_ci = wilson_interval


def failure_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per entry: runs, failures, rate and its 95 % Wilson interval (columns ``low95, high95``)."""
    rows = []
    for c in _labels(df):
        sub = df[df["controller"] == c]
        n, k = len(sub), int((sub["status"] != "ok").sum())
        lo, hi = wilson_ci(k, n)
        rows.append(
            {"controller": c, "runs": n, "failures": k, "rate": k / n if n else math.nan}
            | {"low95": lo, "high95": hi}
        )
    return pd.DataFrame(rows)


def _pivot(df: pd.DataFrame, column: str) -> pd.DataFrame:
    """``draw x controller`` table of one column (entries in table order)."""
    piv = df.pivot(index="draw", columns="controller", values=column)
    return piv[_labels(df)]


def _bootstrap_median(d: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    if d.size < 2:
        return (math.nan, math.nan)
    idx = rng.integers(0, d.size, size=(BOOTSTRAP, d.size))
    meds = np.median(d[idx], axis=1)
    lo, hi = np.quantile(meds, [0.025, 0.975])
    return (float(lo), float(hi))


def paired_differences(df: pd.DataFrame, metrics: Sequence[str], reference: str) -> pd.DataFrame:
    """Every entry against ``reference`` on the same draws, per metric.

    Columns: ``other, metric, n_pairs`` (draws where both ran to the end and the difference is
    a number), ``median_diff`` (of ``other - reference``, in the metric's unit) with
    ``diff_low95, diff_high95`` (percentile bootstrap over draws, ``BOOTSTRAP`` resamples,
    seeded), ``n_better, n_worse`` (draws where the other is smaller / larger; an ``inf``
    settling time compares as larger than any number), the sign test's ``p_sign``
    (two-sided, ties dropped), and ``only_ref_failed, only_other_failed``.
    """
    from scipy.stats import binomtest

    ok = _pivot(df, "status") == "ok"
    rows = []
    rng = np.random.default_rng(0)
    for other in _labels(df):
        if other == reference:
            continue
        both = ok[reference] & ok[other]
        for m in metrics:
            piv = _pivot(df, m)
            a = piv.loc[both, reference].to_numpy(dtype=float)
            b = piv.loc[both, other].to_numpy(dtype=float)
            keep = ~(np.isnan(a) | np.isnan(b))
            a, b = a[keep], b[keep]
            fin = np.isfinite(a) & np.isfinite(b)
            d = b[fin] - a[fin]
            better, worse = int((b < a).sum()), int((b > a).sum())
            p = binomtest(better, better + worse).pvalue if better + worse else math.nan
            lo, hi = _bootstrap_median(d, rng)
            rows.append(
                {
                    "reference": reference,
                    "other": other,
                    "metric": m,
                    "n_pairs": int(keep.sum()),
                    "median_diff": float(np.median(d)) if d.size else math.nan,
                    "diff_low95": lo,
                    "diff_high95": hi,
                    "n_better": better,
                    "n_worse": worse,
                    "p_sign": float(p),
                    "only_ref_failed": int((~ok[reference] & ok[other]).sum()),
                    "only_other_failed": int((ok[reference] & ~ok[other]).sum()),
                }
            )
    return pd.DataFrame(rows)


def rank_matrix(df: pd.DataFrame, metrics: Sequence[str]) -> tuple[np.ndarray, list[str]]:
    """Ranks of every entry per draw and metric: shape ``(draws, metrics, entries)``.

    Within one draw and metric the smallest value ranks 1; a failed run (status != ok) or a
    missing value (NaN) ranks after every valued run; ties (including several failures) share
    their average rank (``scipy.stats.rankdata``).
    """
    from scipy.stats import rankdata

    labels = _labels(df)
    ok = _pivot(df, "status").to_numpy() == "ok"
    n_e = len(labels)
    out = np.empty((ok.shape[0], len(metrics), n_e))
    for j, m in enumerate(metrics):
        v = _pivot(df, m).to_numpy(dtype=float)
        valued = ok & ~np.isnan(v)
        for i in range(v.shape[0]):
            r = np.empty(n_e)
            k = int(valued[i].sum())
            if k:
                r[valued[i]] = rankdata(v[i, valued[i]], method="average")
            # the failed / unvalued share the places k+1 ... n_e
            r[~valued[i]] = (k + 1 + n_e) / 2.0
            out[i, j] = r
    return out, labels


def ranking(df: pd.DataFrame, metrics: Sequence[str]) -> pd.DataFrame:
    """Order the entries by their mean rank over draws and metrics (see :func:`rank_matrix`).

    Columns: ``place`` (1 = best), ``controller``, ``mean_rank`` with ``low95, high95``
    (percentile bootstrap over draws, seeded), ``p_first`` (the fraction of bootstrap resamples
    in which the entry has the smallest mean rank; tied entries share a resample) and
    ``failures``. Entries with equal mean ranks share a place (1, 1, 3) and keep the table
    order.
    """
    ranks, labels = rank_matrix(df, metrics)
    per_draw = ranks.mean(axis=1)  # (draws, entries)
    mean = per_draw.mean(axis=0)
    rng = np.random.default_rng(1)
    n = per_draw.shape[0]
    idx = rng.integers(0, n, size=(BOOTSTRAP, n))
    boot = per_draw[idx].mean(axis=1)  # (B, entries)
    lo, hi = np.quantile(boot, [0.025, 0.975], axis=0)
    best = np.isclose(boot, boot.min(axis=1, keepdims=True), rtol=0.0, atol=1e-12)
    first = (best / best.sum(axis=1, keepdims=True)).sum(axis=0) / BOOTSTRAP  # ties share
    fails = failure_table(df).set_index("controller")["failures"]
    order = np.argsort(mean, kind="stable")
    rows = []
    for k in order:
        rows.append(
            {
                "place": 1 + int(np.sum(mean < mean[k] - 1e-12)),
                "controller": labels[k],
                "mean_rank": float(mean[k]),
                "low95": float(lo[k]),
                "high95": float(hi[k]),
                "p_first": float(first[k]),
                "failures": int(fails[labels[k]]),
            }
        )
    return pd.DataFrame(rows)
