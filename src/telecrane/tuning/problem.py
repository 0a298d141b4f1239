"""The tuning problem: what is tuned (:class:`Parameter`), on which scenarios (:class:`Case`),
for what (:class:`Objective`), all three together (:class:`TuningProblem`).

:class:`Parameter`
    One tuned quantity: a path into the controller config (:mod:`telecrane.tuning.paths`) with
    a box ``low < high`` searched on a ``"linear"`` or ``"log"`` scale.
:class:`Case`
    One scenario of the objective, derived from the base scenario: a disturbance
    (``"none" | "wind" | "wind+faults"``), a parameter uncertainty of the true plant and any
    dotted overrides of ``Scenario.to_dict()`` (``{"wind.t_on": 2.0}``).
:class:`Objective`
    ``J = AGG_c [ w_c * sum_m w_m * metric_{c,m} / scale_{c,m} ]`` over the cases ``c``, with
    ``AGG`` the sum (``aggregate="sum"``), the maximum (``"max"``, worst case) or an empirical
    quantile (``"quantile"``) and metric names from :data:`telecrane.tuning.scoring.METRICS`.
    ``scale = 1`` (``normalize="none"``) or the baseline's value of the same metric in the same
    case (``normalize="baseline"``; a zero or non-finite baseline value keeps scale 1, recorded
    in :attr:`TuningResult.notes`), which makes the terms dimensionless: the untuned gains then
    score ``sum_m w_m`` per case.
    A settling time ``ts = inf`` (not settled within the run) counts as the case's ``t_end``.
    A diverged case scores ``divergence_penalty * (2 - t_fail / t_end)`` (worse the earlier it
    fails, so a search is led towards gains that survive longer); a candidate whose controller
    cannot be built or simulated (a ``ValueError``, e.g. an LQR without a solution) scores
    ``2 * divergence_penalty``; both are recorded with their message in the history.
:class:`TuningProblem`
    The base scenario, the parameters and the objective (an :class:`Objective` or a plain
    callable ``f(scenario) -> float`` of the candidate scenario, for analytic tests).
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from telecrane.disturbances import DISTURBANCES
from telecrane.errors import ConfigError
from telecrane.scenario import Scenario
from telecrane.tuning.paths import canonical, get_param, parse_path, resolve, set_param
from telecrane.tuning.scoring import (
    METRICS,
    aggregate_scores,
    case_metrics,
    check_quantile,
    score_case,
)
from telecrane.validation import real

__all__ = [
    "AGGREGATES",
    "NORMALIZE",
    "SCALES",
    "Case",
    "Objective",
    "Parameter",
    "TuningProblem",
]

#: Search scales of a :class:`Parameter`.
SCALES = ("linear", "log")
#: How the cases' scores are combined.
AGGREGATES = ("sum", "max", "quantile")
#: Metric normalisation of an :class:`Objective`.
NORMALIZE = ("none", "baseline")


@dataclass(frozen=True)
class Parameter:
    """One tuned quantity and its search box."""

    path: str
    """Path into the controller config, e.g. ``"controller.lam[1]"`` (see
    :mod:`telecrane.tuning.paths`)."""
    low: float
    """Lower bound of the box (units of the gain); > 0 for ``scale="log"``."""
    high: float
    """Upper bound of the box (units of the gain); > low."""
    scale: str = "linear"
    """Search scale: ``"linear"`` or ``"log"`` (uniform in log10 of the value)."""

    def __post_init__(self) -> None:
        fname, idx = parse_path(self.path)
        object.__setattr__(self, "path", canonical(fname, idx))
        where = f"parameter {self.path!r}"
        lo = real(self.low, f"{where}: low")
        hi = real(self.high, f"{where}: high")
        if not lo < hi:
            raise ConfigError(
                f"{where}: expected low < high, got low = {lo!r}, high = {hi!r}; give the box "
                "with low strictly below high."
            )
        if self.scale not in SCALES:
            raise ConfigError(f"{where}: scale expected one of {list(SCALES)}, got {self.scale!r}.")
        if self.scale == "log" and not lo > 0:
            raise ConfigError(
                f"{where}: a log scale needs low > 0, got low = {lo!r}; use scale = 'linear' "
                "or a positive lower bound."
            )
        object.__setattr__(self, "low", lo)
        object.__setattr__(self, "high", hi)

    def to_unit(self, value: float) -> float:
        """Search coordinate z (0 at low, 1 at high) of a value (not clipped)."""
        if self.scale == "log":
            return (math.log10(value) - math.log10(self.low)) / (
                math.log10(self.high) - math.log10(self.low)
            )
        return (value - self.low) / (self.high - self.low)

    def from_unit(self, z: float) -> float:
        """Value at search coordinate z in [0, 1] (clipped to the box)."""
        z = min(1.0, max(0.0, float(z)))
        if self.scale == "log":
            a, b = math.log10(self.low), math.log10(self.high)
            return float(min(self.high, max(self.low, 10.0 ** (a + z * (b - a)))))
        return float(self.low + z * (self.high - self.low))


def apply_overrides(scn: Scenario, overrides: Sequence[tuple[str, Any]], where: str) -> Scenario:
    """``scn`` with dotted-path overrides applied strictly (as the ``set`` of ``[base]``).

    :func:`telecrane.config.base.apply_set`: an unknown path lists the valid keys, a value of
    another type is refused; errors are named ``where``.
    """
    from telecrane.config.base import apply_set

    if not overrides:
        return scn
    d = apply_set(scn.to_dict(), tuple(overrides), where)
    try:
        return Scenario.from_dict(d)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


@dataclass(frozen=True)
class Case:
    """One scenario of the objective, derived from the problem's base scenario."""

    name: str = "nominal"
    """Label of the case (history columns are prefixed ``"<name>."``)."""
    weight: float = 1.0
    """w_c >= 0: weight of this case in the objective."""
    disturbance: str | None = None
    """``"none"``, ``"wind"``, ``"wind+faults"`` (the paper's pulse (62) / faults (8) with
    their default parameters, before ``set``) or None (keep the base scenario's)."""
    uncertainty: Mapping[str, float] | None = None
    """Relative changes of the true plant, e.g. ``{"mp": 1.0}``; None keeps the base's."""
    set: tuple[tuple[str, Any], ...] = ()
    """Dotted overrides of ``Scenario.to_dict()`` applied last, e.g. ``(("wind.t_on", 2.0),)``."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not re.fullmatch(r"[A-Za-z0-9_+\-]+", self.name):
            raise ConfigError(
                f"case name: expected a non-empty name of letters, digits, '_', '-', '+', got "
                f"{self.name!r}."
            )
        w = real(self.weight, f"case {self.name!r}: weight")
        if w < 0:
            raise ConfigError(f"case {self.name!r}: weight expected >= 0, got {w!r}.")
        object.__setattr__(self, "weight", w)
        if self.disturbance is not None and self.disturbance not in DISTURBANCES:
            raise ConfigError(
                f"case {self.name!r}: disturbance expected one of {list(DISTURBANCES)}, got "
                f"{self.disturbance!r}."
            )
        if self.uncertainty is not None:
            if not isinstance(self.uncertainty, Mapping):
                raise ConfigError(
                    f"case {self.name!r}: uncertainty expected a table such as {{mp = 1.0}}, "
                    f"got {self.uncertainty!r}."
                )
            object.__setattr__(
                self,
                "uncertainty",
                {
                    str(k): real(v, f"case {self.name!r}: uncertainty.{k}")
                    for k, v in self.uncertainty.items()
                },
            )
        s = self.set
        if isinstance(s, Mapping):
            s = tuple(s.items())
        object.__setattr__(self, "set", tuple((str(k), v) for k, v in s))

    def apply(self, base: Scenario) -> Scenario:
        """The case's scenario: ``base`` with this case's disturbance, uncertainty and overrides."""
        from telecrane.disturbances import ActuatorFaults, ParameterUncertainty, WindPulse

        scn = base
        if self.disturbance is not None:
            wind = WindPulse() if self.disturbance in ("wind", "wind+faults") else None
            faults = ActuatorFaults() if self.disturbance == "wind+faults" else None
            scn = dataclasses.replace(scn, wind=wind, faults=faults)
        if self.uncertainty is not None:
            unc = dict(self.uncertainty)
            try:
                plant = ParameterUncertainty(unc).apply(scn.nominal) if unc else scn.nominal
            except ConfigError as exc:
                raise ConfigError(f"case {self.name!r}: uncertainty: {exc}") from None
            scn = dataclasses.replace(scn, plant=plant, uncertainty=unc)
        scn = apply_overrides(scn, self.set, f"case {self.name!r}: set")
        return dataclasses.replace(scn, name=f"{base.name}-{self.name}")


@dataclass(frozen=True)
class Objective:
    """Weighted sum of run metrics over one or more cases (see the module docstring)."""

    terms: Mapping[str, float]
    """Metric name (one of :data:`METRICS`) -> weight w_m >= 0 (at least one > 0)."""
    cases: tuple[Case, ...] = (Case(),)
    """The cases the metrics are measured on (names unique)."""
    aggregate: str = "sum"
    """``"sum"``: sum of the weighted case scores; ``"max"``: the worst weighted case."""
    normalize: str = "none"
    """``"none"`` (raw metrics in their report units) or ``"baseline"`` (each metric divided by
    the untuned gains' value in the same case)."""
    divergence_penalty: float = 1e3
    """P > 0: score of a case that diverges at t_end (2 P if at t = 0; 2 P for an error)."""
    quantile: float | None = None
    """q in (0, 1] with ``aggregate="quantile"``: the objective is the empirical q-quantile of
    the weighted case scores (:func:`telecrane.tuning.scoring.aggregate_scores`)."""

    def __post_init__(self) -> None:
        if not isinstance(self.terms, Mapping) or not self.terms:
            raise ConfigError(
                f"objective.terms: expected a table metric -> weight such as "
                f"{{IAE_psi = 1.0}}, got {self.terms!r}; valid metrics: {', '.join(METRICS)}."
            )
        terms = {}
        for k, w in self.terms.items():
            if k not in METRICS:
                raise ConfigError(
                    f"objective.terms: unknown metric {k!r}; valid metrics: {', '.join(METRICS)} "
                    "(see telecrane.metrics.DEFINITIONS and telecrane.tuning.itae)."
                )
            w = real(w, f"objective.terms.{k}")
            if w < 0:
                raise ConfigError(f"objective.terms.{k}: expected a weight >= 0, got {w!r}.")
            terms[k] = w
        if not any(w > 0 for w in terms.values()):
            raise ConfigError("objective.terms: at least one weight must be > 0.")
        object.__setattr__(self, "terms", terms)
        cases = tuple(self.cases)
        if not cases or not all(isinstance(c, Case) for c in cases):
            raise ConfigError(f"objective.cases: expected one or more Case, got {self.cases!r}.")
        names = [c.name for c in cases]
        if len(set(names)) != len(names):
            raise ConfigError(f"objective.cases: case names must be unique, got {names}.")
        if not any(c.weight > 0 for c in cases):
            raise ConfigError("objective.cases: at least one case weight must be > 0.")
        object.__setattr__(self, "cases", cases)
        if self.aggregate not in AGGREGATES:
            raise ConfigError(
                f"objective.aggregate: expected one of {list(AGGREGATES)}, got {self.aggregate!r}."
            )
        if self.normalize not in NORMALIZE:
            raise ConfigError(
                f"objective.normalize: expected one of {list(NORMALIZE)}, got {self.normalize!r}."
            )
        p = real(self.divergence_penalty, "objective.divergence_penalty")
        if not p > 0:
            raise ConfigError(f"objective.divergence_penalty: expected > 0, got {p!r}.")
        object.__setattr__(self, "divergence_penalty", p)
        object.__setattr__(self, "quantile", check_quantile(self.aggregate, self.quantile))


#: A problem's parameters as given: ``{path: (low, high[, scale])}`` or Parameter objects
#: (a :class:`TuningProblem` holds them as a tuple of :class:`Parameter`).
ParameterSpec = (
    Mapping[str, Parameter | tuple[float, float] | tuple[float, float, str]] | Sequence[Parameter]
)


def _as_parameters(parameters: ParameterSpec) -> tuple[Parameter, ...]:
    if isinstance(parameters, Mapping):
        out = []
        for path, spec in parameters.items():
            if isinstance(spec, Parameter):
                out.append(spec)
                continue
            if not isinstance(spec, tuple | list) or len(spec) not in (2, 3):
                raise ConfigError(
                    f"parameter {path!r}: expected (low, high) or (low, high, scale), got {spec!r}."
                )
            out.append(Parameter(path, *spec))
        return tuple(out)
    params = tuple(parameters)
    if not all(isinstance(p, Parameter) for p in params):
        raise ConfigError(
            f"parameters: expected a dict path -> (low, high, scale) or Parameter objects, got "
            f"{parameters!r}."
        )
    return params


@dataclass(frozen=True)
class TuningProblem:
    """What to tune (``parameters``), where (``base`` and the objective's cases) and for what.

    Parameters
    ----------
    base
        The scenario whose controller is tuned (its controller config supplies the untuned
        baseline gains).
    parameters
        ``{path: (low, high)}``, ``{path: (low, high, "linear" | "log")}`` or a sequence of
        :class:`Parameter`. Paths must name distinct, tunable fields of ``base.controller``.
    objective
        An :class:`Objective`, or a callable ``f(scenario) -> float`` evaluated on the
        candidate scenario (base with the candidate gains); must be picklable for
        ``workers > 1``.
    """

    base: Scenario
    parameters: ParameterSpec
    objective: Objective | Callable[[Scenario], float]

    def __post_init__(self) -> None:
        if not isinstance(self.base, Scenario):
            raise ConfigError(f"TuningProblem.base: expected a Scenario, got {self.base!r}.")
        params = _as_parameters(self.parameters)
        if not params:
            raise ConfigError("TuningProblem.parameters: expected at least one parameter.")
        cfg = self.base.controller
        seen: dict[str, str] = {}
        for p in params:
            fname, idx = resolve(cfg, p.path)
            for other_path, other_field in seen.items():
                other_idx = parse_path(other_path)[1]
                if other_field == fname and (not idx or not other_idx or idx == other_idx):
                    raise ConfigError(
                        f"parameters {other_path!r} and {p.path!r} set the same entry of "
                        f"{fname!r}; tune each entry once (a path without index ties all)."
                    )
            seen[p.path] = fname
            for bound in (p.low, p.high):
                try:
                    set_param(cfg, p.path, bound)
                except ConfigError as exc:
                    raise ConfigError(
                        f"parameter {p.path!r}: the bound {bound!r} is not a valid gain: {exc}"
                    ) from None
            get_param(cfg, p.path)  # a tied path over unequal entries is an error
        object.__setattr__(self, "parameters", params)
        if isinstance(self.objective, Objective):
            for c in self.objective.cases:
                c.apply(self.base)  # validate every case now, not mid-search
        elif not callable(self.objective):
            raise ConfigError(
                f"TuningProblem.objective: expected an Objective or a callable f(scenario) -> "
                f"float, got {self.objective!r}."
            )

    # ------------------------------------------------------------------ helpers
    @property
    def paths(self) -> tuple[str, ...]:
        """The canonical parameter paths, in order."""
        return tuple(p.path for p in self.parameters)

    def baseline_values(self) -> dict[str, float]:
        """The untuned gains of ``base.controller`` at each parameter path."""
        return {p.path: get_param(self.base.controller, p.path) for p in self.parameters}

    def with_values(self, scn: Scenario, values: Mapping[str, float]) -> Scenario:
        """``scn`` with its controller's gains at ``values`` (path -> value)."""
        cfg = scn.controller
        for p in self.parameters:
            cfg = set_param(cfg, p.path, values[p.path])
        return dataclasses.replace(scn, controller=cfg)

    def scenario(self, values: Mapping[str, float]) -> Scenario:
        """The base scenario with the gains ``values`` (the 'resolved tuned scenario')."""
        return self.with_values(self.base, values)

    def evaluate(
        self, values: Mapping[str, float], scales: Mapping[str, float] | None = None
    ) -> dict[str, Any]:
        """Simulate every case at ``values`` and return one history record (a flat dict).

        ``scales`` maps ``"<case>.<metric>"`` to the normaliser (default 1). The record holds
        the parameter values, ``objective``, ``status`` and per case ``<case>.objective``,
        ``<case>.status``, ``<case>.message`` and ``<case>.<metric>`` (raw metric values in
        report units, before normalisation).
        """
        return self.score(self.measure(values), scales)

    def measure(self, values: Mapping[str, float]) -> dict[str, Any]:
        """The raw part of :meth:`evaluate`: run the cases, record metrics and statuses."""
        t0 = time.perf_counter()
        rec: dict[str, Any] = {p: float(values[p]) for p in self.paths}
        obj = self.objective
        if not isinstance(obj, Objective):
            try:
                val = float(obj(self.scenario(values)))
                status, msg = "ok", ""
            except (ValueError, ArithmeticError) as exc:
                val, status, msg = math.inf, "error", f"{type(exc).__name__}: {exc}"
            rec.update(objective=val, status=status, message=msg)
            rec["wall_time"] = time.perf_counter() - t0
            return rec
        from telecrane.simulation import simulate

        for case in obj.cases:
            pre = f"{case.name}."
            metrics = dict.fromkeys(obj.terms, float("nan"))
            frac = float("nan")
            try:
                scn = self.with_values(case.apply(self.base), values)
                res = simulate(scn)
            except (ValueError, ArithmeticError) as exc:
                status, msg = "error", f"{type(exc).__name__}: {exc}"
            else:
                if res.ok:
                    allm = case_metrics(res)
                    metrics = {m: allm[m] for m in obj.terms}
                    status, msg = "ok", ""
                else:
                    frac = float(res.t_fail) / scn.t_end if math.isfinite(res.t_fail) else 0.0
                    status, msg = "diverged", res.message
            rec[pre + "status"] = status
            rec[pre + "message"] = msg
            rec[pre + "t_fail_fraction"] = frac
            for m, v in metrics.items():
                rec[pre + m] = v
        rec["wall_time"] = time.perf_counter() - t0
        return rec

    def score(self, raw: Mapping[str, Any], scales: Mapping[str, float] | None) -> dict[str, Any]:
        """Add the case objectives and the total objective to a :meth:`measure` record."""
        rec = dict(raw)
        obj = self.objective
        if not isinstance(obj, Objective):
            return rec
        scores = []
        bad = []
        for case in obj.cases:
            pre = f"{case.name}."
            status = rec[pre + "status"]
            if status == "ok":
                score, status, msg = score_case(obj, rec, scales, pre, self._t_end(case))
                if status != "ok":
                    rec[pre + "status"], rec[pre + "message"] = status, msg
            elif status == "diverged":
                frac = min(1.0, max(0.0, float(rec[pre + "t_fail_fraction"])))
                score = obj.divergence_penalty * (2.0 - frac)
            else:
                score = 2.0 * obj.divergence_penalty
            if status != "ok":
                bad.append(status)
            rec[pre + "objective"] = score
            scores.append(case.weight * score)
        rec["objective"] = aggregate_scores(scores, obj.aggregate, obj.quantile)
        rec["status"] = "ok" if not bad else ",".join(sorted(set(bad)))
        return rec

    def _t_end(self, case: Case) -> float:
        cache = self.__dict__.setdefault("_t_end_cache", {})
        if case.name not in cache:
            cache[case.name] = case.apply(self.base).t_end
        return cache[case.name]
