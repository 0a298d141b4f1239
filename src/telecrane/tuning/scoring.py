"""What a tuning run scores: the metric names, the per-run metrics and how scores combine.

The metric names are the upper-case ones :mod:`telecrane.metrics` keeps (``IAE_psi``,
``Mp_q``, ``ts_s``, ``effort_Fl``, ``chattering_Fe``, ...) plus ``ITAE_{psi,q,s,theta}``
(:func:`itae`, defined here). A case scores ``sum_m w_m * metric_m / scale_m``
(:func:`score_case`); the weighted case scores combine by :func:`aggregate_scores` (sum,
maximum or empirical quantile).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from telecrane.errors import ConfigError
from telecrane.results import INPUT_NAMES, OUTPUT_NAMES, STATE_NAMES

if TYPE_CHECKING:  # pragma: no cover
    from numpy.typing import ArrayLike

    from telecrane.results import SimulationResult
    from telecrane.tuning.problem import Objective

__all__ = [
    "METRICS",
    "aggregate_scores",
    "baseline_scales",
    "case_metrics",
    "check_quantile",
    "itae",
    "score_case",
]

#: Every metric an :class:`~telecrane.tuning.Objective` may weight: the upper-case keys of
#: ``telecrane.metrics.summary`` and the ITAE of each output (:func:`itae`).
METRICS: tuple[str, ...] = (
    *(f"{m}_{o}" for m in ("Mp", "ts", "ess", "IAE", "ITAE") for o in OUTPUT_NAMES),
    *(f"{m}_{i}" for m in ("peak", "effort", "chattering") for i in INPUT_NAMES),
)

_ANGLES = ("phi", "psi", "theta")


def itae(t: ArrayLike, y: ArrayLike, target: float) -> float:
    """Integral of time-weighted absolute error ``int t |y - target| dt`` (trapezoid).

    Not in :mod:`telecrane.metrics`; defined here for tuning (it weights late errors, so it
    favours a fast settle over a small early transient). Units: those of ``y`` times s^2.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape:
        raise ValueError(f"itae: t and y must be 1-D of equal shape, got {t.shape}, {y.shape}.")
    if t.size < 2:
        return 0.0
    g = t * np.abs(y - target)
    return float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(t)))


def case_metrics(res: SimulationResult) -> dict[str, float]:
    """Every metric of :data:`METRICS` for one run (NaN for a diverged run).

    ``telecrane.metrics.summary`` plus ``ITAE_{psi,q,s,theta}`` (deg s^2 / m s^2). Settling
    times are as ``summary`` gives them (``inf`` = not settled); the objective caps them.
    """
    from telecrane.metrics import summary

    s = summary(res)
    out = {m: float(s[m]) for m in METRICS if m in s}
    for o in OUTPUT_NAMES:
        if res.ok and res.n >= 2:
            k = 180.0 / math.pi if o in _ANGLES else 1.0
            out[f"ITAE_{o}"] = itae(res.t, res.output(o), float(res.ref[STATE_NAMES.index(o)])) * k
        else:
            out[f"ITAE_{o}"] = float("nan")
    return {m: out[m] for m in METRICS}


def check_quantile(aggregate: str, quantile: object) -> float | None:
    """Validate the ``quantile`` of an objective against its ``aggregate``.

    Returns the quantile as a float (``aggregate = "quantile"``) or None.

    Raises
    ------
    ConfigError
        ``aggregate = "quantile"`` without ``0 < quantile <= 1``, or a quantile given with
        another aggregate (it would be ignored).
    """
    if aggregate != "quantile":
        if quantile is not None:
            raise ConfigError(
                f"objective.quantile: only used with aggregate = 'quantile', got quantile = "
                f"{quantile!r} with aggregate = {aggregate!r} (it would be ignored). Remove it or "
                "set aggregate = 'quantile'."
            )
        return None
    if isinstance(quantile, bool) or not isinstance(quantile, int | float):
        raise ConfigError(
            f"objective.quantile: aggregate = 'quantile' needs a number 0 < quantile <= 1, got "
            f"{quantile!r}. Add e.g. quantile = 0.9."
        )
    q = float(quantile)
    if not 0.0 < q <= 1.0:
        raise ConfigError(
            f"objective.quantile: expected 0 < quantile <= 1, got {q!r}. Use e.g. 0.9 (1 is the "
            "worst case, the same as aggregate = 'max')."
        )
    return q


def aggregate_scores(
    scores: Sequence[float], aggregate: str, quantile: float | None = None
) -> float:
    """Combine the weighted case scores ``w_c J_c`` into the objective.

    ``"sum"``: their sum; ``"max"``: the largest (worst case); ``"quantile"``: the empirical
    ``q``-quantile, the smallest score ``s`` with at least a fraction ``q`` of the scores
    ``<= s``: the ``ceil(q n)``-th smallest (no interpolation, so the value is one case's score,
    the same as ``numpy.quantile(..., method="inverted_cdf")``). With ``q = 0.9`` and 16
    draws it is the 15th smallest: one draw may be worse.
    """
    s = [float(x) for x in scores]
    if not s:
        raise ValueError("aggregate_scores: no scores to combine")
    if aggregate == "sum":
        return float(math.fsum(s))
    if aggregate == "max":
        return max(s)
    if aggregate == "quantile":
        q = check_quantile(aggregate, quantile)
        assert q is not None  # check_quantile returns a float for aggregate = "quantile"
        k = max(1, math.ceil(q * len(s) - 1e-12))
        return sorted(s)[k - 1]
    raise ConfigError(
        f"objective.aggregate: expected 'sum', 'max' or 'quantile', got {aggregate!r}."
    )


def score_case(
    obj: Objective,
    rec: Mapping[str, object],
    scales: Mapping[str, float] | None,
    pre: str,
    t_end: float,
) -> tuple[float, str, str]:
    """``(score, status, message)`` of one case that ran: ``sum_m w_m * metric_m / scale_m``.

    ``pre`` is the case's column prefix (``"<case>."``). An unsettled ``ts = inf`` counts as
    ``t_end``; any other non-finite metric scores ``2 * divergence_penalty`` with status
    ``"nonfinite-metric"``.
    """
    total = 0.0
    for m, w in obj.terms.items():
        v = float(rec[pre + m])  # type: ignore[arg-type]
        if m.startswith("ts_") and v == math.inf:
            v = t_end
        if not math.isfinite(v):
            return 2.0 * obj.divergence_penalty, "nonfinite-metric", f"{m} = {v!r}"
        scale = 1.0 if scales is None else float(scales.get(pre + m, 1.0))
        total += w * v / scale
    return total, "ok", ""


def baseline_scales(obj: Objective, rec: Mapping[str, float]) -> tuple[dict[str, float], list[str]]:
    """The normalisers of ``normalize = "baseline"`` from the baseline's record, and notes.

    A zero, unsettled or non-finite baseline value keeps scale 1 (and adds a note).
    """
    scales: dict[str, float] = {}
    notes: list[str] = []
    for c in obj.cases:
        for m in obj.terms:
            key = f"{c.name}.{m}"
            v: float | None = rec.get(key, float("nan"))
            if m.startswith("ts_") and v == math.inf:
                v = None
            if v is not None and math.isfinite(v) and v > 0:
                scales[key] = float(v)
            else:
                scales[key] = 1.0
                notes.append(
                    f"normalize='baseline': the baseline's {key} is {rec.get(key)!r} (zero, "
                    "unsettled or not finite), so that term is not normalised (scale 1)."
                )
    return scales, notes
