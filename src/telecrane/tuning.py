"""Controller gain tuning: a weighted sum of closed-loop metrics minimised over gain boxes.

Not part of the paper (whose Table 2 gains are hand-picked). Tuning exists so that NFOC, the
sliding-mode controller and the PIDs can be compared *each at its best* over the same cases,
not one at tuned gains against others at defaults. The pieces:

:class:`Parameter`
    One tuned quantity: a path into the controller config, ``"controller.lam[1]"`` (an entry
    of a vector gain), ``"controller.rho[0][1]"`` (an entry of a matrix gain),
    ``"controller.alpha"`` (a scalar field) or ``"controller.K"`` (a *tied* vector: every
    entry set to the same value), with a box ``low < high`` searched on a ``"linear"`` or
    ``"log"`` scale. Paths are read with :func:`get_param` and written with :func:`set_param`
    (``dataclasses.replace`` on the frozen config, so ``__post_init__`` validates every
    candidate).
:class:`Case`
    One scenario of the objective, derived from the base scenario: a disturbance
    (``"none" | "wind" | "wind+faults"``), a parameter uncertainty of the true plant and any
    dotted overrides of ``Scenario.to_dict()`` (``{"wind.t_on": 2.0}``).
:class:`Objective`
    ``J = AGG_c [ w_c * sum_m w_m * metric_{c,m} / scale_{c,m} ]`` over the cases ``c``, with
    ``AGG`` the sum (``aggregate="sum"``) or the maximum (``"max"``, worst case) and metric
    names from :func:`telecrane.metrics.summary` (``IAE_psi``, ``Mp_q``, ``ts_s``,
    ``effort_Fl``, ``chattering_Fe``, ...) plus ``ITAE_{psi,q,s,theta}`` (:func:`itae`).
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
:func:`tune`
    Runs the search and returns a :class:`TuningResult`: best parameters and objective, every
    evaluation as a pandas DataFrame (``history``), the baseline (untuned) objective measured
    in the same run, the improvement ``1 - J_best / J_baseline`` and the tuned Scenario.

Search coordinates: every parameter is mapped to ``z in [0, 1]``, linearly in the value or in
its logarithm; the optimisers work on that unit box. Methods:

``"differential_evolution"``
    :func:`scipy.optimize.differential_evolution` with ``polish=False``,
    ``updating="deferred"``, ``tol=atol=0`` (the whole budget is used) and an explicit initial
    population: a Latin hypercube of ``popsize`` points (seeded) whose first row is replaced by
    the baseline gains (clipped into the box), so the result is never worse than the baseline
    point when it lies in the box. ``maxiter = budget // popsize - 1``. Candidates of a
    generation are evaluated through a map (a process pool when ``workers > 1``), so
    ``workers=1`` and ``workers=N`` give identical histories.
``"nelder-mead"``
    :func:`scipy.optimize.minimize` (Nelder-Mead with the unit-box bounds) started at the
    baseline gains with an initial simplex of edge 0.15; serial (``workers`` must be 1).
``"random"``
    ``budget`` uniform points of the unit box from ``numpy.random.default_rng(seed)``.

``budget`` counts the evaluations the optimiser requests (history rows of phase ``"search"``);
the baseline evaluation comes on top. Search points are rounded to 1e-12 in ``z``; a point
requested twice is served from a cache (column ``cached``); the search stops hard at ``budget``
rows. Everything is deterministic for a given
seed (the simulations are bit-reproducible); only the ``wall_time`` column varies.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from telecrane.errors import ConfigError
from telecrane.results import INPUT_NAMES, OUTPUT_NAMES, STATE_NAMES
from telecrane.scenario import DISTURBANCES, Scenario

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from telecrane.results import SimulationResult

__all__ = [
    "AGGREGATES",
    "METHODS",
    "METRICS",
    "NORMALIZE",
    "SCALES",
    "Case",
    "Objective",
    "Parameter",
    "TuningProblem",
    "TuningResult",
    "TuningSpec",
    "case_metrics",
    "get_param",
    "itae",
    "load_tuning_spec",
    "parse_tuning_spec",
    "set_param",
    "shipped_specs",
    "tunable_fields",
    "tune",
]

#: Optimisers of :func:`tune`.
METHODS = ("differential_evolution", "nelder-mead", "random")
#: Search scales of a :class:`Parameter`.
SCALES = ("linear", "log")
#: How the cases' scores are combined.
AGGREGATES = ("sum", "max", "quantile")
#: Metric normalisation of an :class:`Objective`.
NORMALIZE = ("none", "baseline")

#: Every metric an :class:`Objective` may weight: the keys of ``telecrane.metrics.summary``
#: (without the lower-case ``iae_`` aliases) and the ITAE of each output (:func:`itae`).
METRICS: tuple[str, ...] = (
    *(f"{m}_{o}" for m in ("Mp", "ts", "ess", "IAE", "ITAE") for o in OUTPUT_NAMES),
    *(f"{m}_{i}" for m in ("peak", "effort", "chattering") for i in INPUT_NAMES),
)

_ANGLES = ("phi", "psi", "theta")


# ============================================================================ parameter paths
_PATH_RE = re.compile(r"^controller\.([A-Za-z_][A-Za-z0-9_]*)((?:\[\s*\d+\s*(?:,\s*\d+\s*)?\])*)$")


def _parse_path(path: Any) -> tuple[str, tuple[int, ...]]:
    """``"controller.rho[0][1]"`` / ``"controller.rho[0, 1]"`` -> ``("rho", (0, 1))``."""
    if not isinstance(path, str):
        raise ConfigError(
            f"parameter path: expected a string such as 'controller.lam[1]', got {path!r}."
        )
    p = path.strip()
    # also accept the sweep's dotted indices: controller.lam.1
    p = re.sub(r"\.(\d+)(?=\.|$|\[)", r"[\1]", p)
    m = _PATH_RE.match(p)
    if m is None:
        raise ConfigError(
            f"parameter path {path!r}: expected 'controller.<field>' with optional indices, "
            "e.g. 'controller.lam[1]', 'controller.rho[0][1]', 'controller.K' (all entries tied) "
            "or 'controller.alpha'; only controller gains are tunable."
        )
    idx = tuple(int(i) for i in re.findall(r"\d+", m.group(2)))
    return m.group(1), idx


def _canonical(fname: str, idx: tuple[int, ...]) -> str:
    return "controller." + fname + "".join(f"[{i}]" for i in idx)


def _is_real(v: Any) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) and not isinstance(
        v, bool | np.bool_
    )


def _shape(v: Any) -> tuple[int, ...] | None:
    """Shape of a real scalar / tuple / tuple-of-tuples value, or None if not numeric."""
    if _is_real(v):
        return ()
    if isinstance(v, tuple | list) and v:
        if all(_is_real(x) for x in v):
            return (len(v),)
        if all(isinstance(r, tuple | list) and r and all(_is_real(x) for x in r) for r in v):
            n = len(v[0])
            if all(len(r) == n for r in v):
                return (len(v), n)
    return None


def tunable_fields(cfg: Any) -> dict[str, tuple[int, ...]]:
    """The numeric fields of a controller config and their shapes, e.g. ``{"lam": (3,), ...}``.

    Scalars have shape ``()``; vectors ``(n,)``; matrices ``(n, m)``. String, boolean and
    ``None`` fields are not tunable.
    """
    out = {}
    for f in dataclasses.fields(cfg):
        s = _shape(getattr(cfg, f.name))
        if s is not None:
            out[f.name] = s
    return out


def _fields_text(cfg: Any) -> str:
    tf = tunable_fields(cfg)
    return ", ".join(f"{k} {'scalar' if not s else s}" for k, s in tf.items())


def _resolve(cfg: Any, path: str) -> tuple[str, tuple[int, ...]]:
    """Check ``path`` against ``cfg``; return (field, indices) or raise ConfigError."""
    fname, idx = _parse_path(path)
    tf = tunable_fields(cfg)
    name = getattr(cfg, "name", type(cfg).__name__)
    if fname not in tf:
        raise ConfigError(
            f"parameter path {path!r}: the {name!r} controller has no tunable field {fname!r}; "
            f"tunable fields (shape): {_fields_text(cfg)}. Index entries as "
            "'controller.lam[1]' / 'controller.rho[0][1]'."
        )
    shape = tf[fname]
    if idx and len(idx) != len(shape):
        raise ConfigError(
            f"parameter path {path!r}: {fname!r} of {name!r} has shape {shape or 'scalar'}, so it "
            f"takes {len(shape)} index(es), got {len(idx)}; e.g. "
            f"{_canonical(fname, tuple(0 for _ in shape))!r}, or {_canonical(fname, ())!r} to "
            "tie all entries."
        )
    for i, (k, n) in enumerate(zip(idx, shape)):
        if not 0 <= k < n:
            raise ConfigError(
                f"parameter path {path!r}: index {k} (axis {i}) is out of range for {fname!r} "
                f"of shape {shape}; valid 0..{n - 1}."
            )
    return fname, idx


def get_param(cfg: Any, path: str) -> float:
    """The value at ``path`` of a controller config (``"controller.lam[1]"``).

    A path without indices into a vector/matrix field (a *tied* parameter) reads the first
    entry and requires all entries to be equal (else ``ConfigError``: the tie is ambiguous).
    """
    fname, idx = _resolve(cfg, path)
    v = getattr(cfg, fname)
    if idx:
        for k in idx:
            v = v[k]
        return float(v)
    flat = np.asarray(v, dtype=float).ravel()
    if not np.all(flat == flat[0]):
        raise ConfigError(
            f"parameter path {path!r}: {fname!r} = {list(v)} has unequal entries, so a tied value "
            f"is undefined; tune the entries one by one ({_canonical(fname, (0,) * np.ndim(v))!r}, "
            "...)."
        )
    return float(flat[0])


def set_param(cfg: Any, path: str, value: float) -> Any:
    """A copy of the frozen controller config with ``path`` set to ``value``.

    Uses :func:`dataclasses.replace`, so the config's ``__post_init__`` validates the result
    (a value out of the field's range raises its ``ConfigError``). A path without indices into
    a vector/matrix field sets every entry.
    """
    fname, idx = _resolve(cfg, path)
    if not _is_real(value) or not math.isfinite(float(value)):
        raise ConfigError(f"set_param {path!r}: expected a finite real number, got {value!r}.")
    value = float(value)
    old = getattr(cfg, fname)
    if not idx:
        shape = np.shape(old)
        new: Any = value if shape == () else np.full(shape, value).tolist()
    else:
        arr = np.array(old, dtype=float)
        arr[idx] = value
        new = arr.tolist()
    if isinstance(new, list):
        new = tuple(tuple(r) if isinstance(r, list) else r for r in new)
    return dataclasses.replace(cfg, **{fname: new})


# ============================================================================ problem pieces
def _real(where: str, v: Any) -> float:
    if not _is_real(v) or not math.isfinite(float(v)):
        raise ConfigError(f"{where}: expected a finite real number, got {v!r}.")
    return float(v)


@dataclass(frozen=True)
class Parameter:
    """One tuned quantity and its search box."""

    path: str
    """Path into the controller config, e.g. ``"controller.lam[1]"`` (see the module docstring)."""
    low: float
    """Lower bound of the box (units of the gain); > 0 for ``scale="log"``."""
    high: float
    """Upper bound of the box (units of the gain); > low."""
    scale: str = "linear"
    """Search scale: ``"linear"`` or ``"log"`` (uniform in log10 of the value)."""

    def __post_init__(self) -> None:
        fname, idx = _parse_path(self.path)
        object.__setattr__(self, "path", _canonical(fname, idx))
        where = f"parameter {self.path!r}"
        lo = _real(f"{where}: low", self.low)
        hi = _real(f"{where}: high", self.high)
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


def _apply_overrides(scn: Scenario, overrides: Sequence[tuple[str, Any]], where: str) -> Scenario:
    from telecrane.config import merge_overrides

    if not overrides:
        return scn
    d = merge_overrides(scn.to_dict(), dict(overrides), source=where)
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
        w = _real(f"case {self.name!r}: weight", self.weight)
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
                    str(k): _real(f"case {self.name!r}: uncertainty.{k}", v)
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
        scn = _apply_overrides(scn, self.set, f"case {self.name!r}: set")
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
    the weighted case scores (:func:`telecrane.tuning_draws.aggregate_scores`)."""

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
            w = _real(f"objective.terms.{k}", w)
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
        p = _real("objective.divergence_penalty", self.divergence_penalty)
        if not p > 0:
            raise ConfigError(f"objective.divergence_penalty: expected > 0, got {p!r}.")
        object.__setattr__(self, "divergence_penalty", p)
        from telecrane.tuning_draws import check_quantile

        object.__setattr__(self, "quantile", check_quantile(self.aggregate, self.quantile))


# ============================================================================ metrics
def itae(t, y, target: float) -> float:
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


# ============================================================================ the problem
def _as_parameters(parameters: Any) -> tuple[Parameter, ...]:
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
    parameters: Any
    objective: Any

    def __post_init__(self) -> None:
        if not isinstance(self.base, Scenario):
            raise ConfigError(f"TuningProblem.base: expected a Scenario, got {self.base!r}.")
        params = _as_parameters(self.parameters)
        if not params:
            raise ConfigError("TuningProblem.parameters: expected at least one parameter.")
        cfg = self.base.controller
        seen: dict[str, str] = {}
        for p in params:
            fname, idx = _resolve(cfg, p.path)
            for other_path, other_field in seen.items():
                other_idx = _parse_path(other_path)[1]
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
        from telecrane.simulate import simulate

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
                score, status, msg = _score(obj, rec, scales, pre, self._t_end(case))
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
        from telecrane.tuning_draws import aggregate_scores

        rec["objective"] = aggregate_scores(scores, obj.aggregate, obj.quantile)
        rec["status"] = "ok" if not bad else ",".join(sorted(set(bad)))
        return rec

    def _t_end(self, case: Case) -> float:
        cache = self.__dict__.setdefault("_t_end_cache", {})
        if case.name not in cache:
            cache[case.name] = case.apply(self.base).t_end
        return cache[case.name]


def _score(
    obj: Objective, rec: Mapping[str, Any], scales: Mapping[str, float] | None, pre: str,
    t_end: float,
) -> tuple[float, str, str]:  # fmt: skip
    total = 0.0
    for m, w in obj.terms.items():
        v = float(rec[pre + m])
        if m.startswith("ts_") and v == math.inf:
            v = t_end
        if not math.isfinite(v):
            return 2.0 * obj.divergence_penalty, "nonfinite-metric", f"{m} = {v!r}"
        scale = 1.0 if scales is None else float(scales.get(pre + m, 1.0))
        total += w * v / scale
    return total, "ok", ""


def _baseline_scales(obj: Objective, rec: Mapping[str, Any]) -> tuple[dict[str, float], list[str]]:
    scales: dict[str, float] = {}
    notes: list[str] = []
    for c in obj.cases:
        for m in obj.terms:
            key = f"{c.name}.{m}"
            v = rec.get(key, float("nan"))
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


# ============================================================================ the search
def _snap(z: Any) -> np.ndarray:
    """A search point clipped to the unit box and rounded to 1e-12 (so that points equal up to
    rounding, e.g. scipy's rescaling of an initial population, share one cache entry)."""
    return np.round(np.clip(np.asarray(z, dtype=float), 0.0, 1.0), 12)


class _BudgetSpent(Exception):
    """Raised inside the optimiser when the evaluation budget is used up."""


class _Evaluator:
    """Picklable ``z -> record`` map for the process pool."""

    def __init__(self, problem: TuningProblem, scales: Mapping[str, float] | None) -> None:
        self.problem = problem
        self.scales = scales

    def values(self, z: Sequence[float]) -> dict[str, float]:
        return {p.path: p.from_unit(zi) for p, zi in zip(self.problem.parameters, z)}

    def __call__(self, z: Sequence[float]) -> dict[str, Any]:
        return self.problem.evaluate(self.values(z), self.scales)


class _Driver:
    """Evaluates batches of unit-box points, keeps the history and enforces the budget."""

    def __init__(self, evaluator: _Evaluator, budget: int, mapper: Callable) -> None:
        self.evaluator = evaluator
        self.budget = budget
        self.mapper = mapper
        self.rows: list[dict[str, Any]] = []
        self.cache: dict[bytes, dict[str, Any]] = {}

    @staticmethod
    def _key(z: np.ndarray) -> bytes:
        return np.ascontiguousarray(z, dtype=np.float64).tobytes()

    def add(self, rec: dict[str, Any], phase: str, cached: bool) -> None:
        row = {"eval": len(self.rows), "phase": phase, "cached": cached}
        row.update(rec)
        if cached:
            row["wall_time"] = 0.0
        self.rows.append(row)

    def n_search(self) -> int:
        return sum(1 for r in self.rows if r["phase"] == "search")

    def batch(self, Z: Sequence[np.ndarray], phase: str = "search") -> list[float]:
        """Evaluate the points (fresh ones through the map), add their rows, return J."""
        Z = [_snap(z) for z in Z]
        stop = False
        if phase == "search":
            left = self.budget - self.n_search()
            if len(Z) > left:
                Z, stop = Z[: max(left, 0)], True
        keys = [self._key(z) for z in Z]
        fresh: dict[bytes, np.ndarray] = {}
        for k, z in zip(keys, Z):
            if k not in self.cache and k not in fresh:
                fresh[k] = z
        if fresh:
            recs = self.mapper(self.evaluator, [tuple(float(a) for a in z) for z in fresh.values()])
            for k, rec in zip(list(fresh), recs):
                self.cache[k] = rec
        out = []
        for k in keys:
            self.add(self.cache[k], phase, cached=k not in fresh)
            fresh.pop(k, None)
            out.append(float(self.cache[k]["objective"]))
        if stop:
            raise _BudgetSpent
        return out

    def objective_of(self, z: np.ndarray) -> float:
        """The cached objective of a point already evaluated in a batch."""
        return float(self.cache[self._key(_snap(z))]["objective"])


@dataclass(frozen=True)
class TuningResult:
    """The outcome of :func:`tune` (every number measured in the same run)."""

    best_params: dict[str, float]
    """Gains of the best evaluation (path -> value)."""
    best_objective: float
    """Objective J of ``best_params`` (lower is better)."""
    baseline_params: dict[str, float]
    """The untuned gains (path -> value)."""
    baseline_objective: float
    """Objective J of the untuned gains, measured in this run (same scales)."""
    improvement: float
    """``1 - best_objective / baseline_objective`` (> 0: tuning helped; NaN if J_base is 0 or
    not finite)."""
    history: pd.DataFrame
    """One row per evaluation: eval, phase ('baseline' | 'search'), cached, the parameter
    values, objective, best_so_far, status, wall_time and per-case columns."""
    scenario: Scenario
    """The base scenario with the best gains (the resolved tuned scenario)."""
    method: str
    """The optimiser used."""
    budget: int
    """The search budget (evaluations requested by the optimiser)."""
    seed: int
    """The seed of the search."""
    scales: dict[str, float] = field(default_factory=dict)
    """Normalisers per ``"<case>.<metric>"`` (empty when none were used)."""
    notes: tuple[str, ...] = ()
    """Remarks on the run (unnormalised terms, baseline outside the box, early stops)."""
    n_simulated: int = 0
    """Evaluations actually computed (the rest were served from the cache)."""

    best_eval: int = -1
    """``eval`` number (history index) of the best search evaluation (the first of ties)."""

    @property
    def best_row(self) -> pd.Series:
        """The history row of the best evaluation."""
        return self.history.loc[self.best_eval]

    @property
    def baseline_row(self) -> pd.Series:
        """The history row of the baseline evaluation."""
        return self.history.loc[0]


def _make_mapper(workers: int):
    if workers == 1:
        return (lambda f, xs: [f(x) for x in xs]), None
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from telecrane.exit_codes import ignore_sigint

    # Workers leave Ctrl-C to this process (one line, exit 130; no traceback per worker).
    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=ignore_sigint,
    )

    def mapper(f, xs):
        xs = list(xs)
        chunk = max(1, len(xs) // (4 * workers))
        return list(pool.map(f, xs, chunksize=chunk))

    return mapper, pool


def _rng_kw(fn: Callable, seed: int) -> dict[str, Any]:
    """``rng=`` (scipy >= 1.15) or ``seed=`` (older scipy): the same seeded Generator."""
    import inspect

    key = "rng" if "rng" in inspect.signature(fn).parameters else "seed"
    return {key: np.random.default_rng(seed)}


def _lhs(d: int, n: int, seed: int) -> np.ndarray:
    """A seeded Latin hypercube of n points in [0, 1]^d (the initial population)."""
    from scipy.stats import qmc

    return qmc.LatinHypercube(d=d, **_rng_kw(qmc.LatinHypercube, seed)).random(n)


def _check_int(name: str, v: Any, minimum: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < minimum:
        raise ConfigError(f"tune: {name} expected an integer >= {minimum}, got {v!r}.")
    return int(v)


def tune(
    problem: TuningProblem,
    method: str = "differential_evolution",
    budget: int = 100,
    seed: int = 0,
    workers: int = 1,
    popsize: int | None = None,
) -> TuningResult:
    """Minimise the problem's objective over its parameter box.

    Parameters
    ----------
    problem
        The :class:`TuningProblem`.
    method
        ``"differential_evolution"``, ``"nelder-mead"`` or ``"random"`` (module docstring).
    budget
        Number of evaluations the optimiser may request (the baseline evaluation is extra).
    seed
        Seed of the search (initial population, mutations, random points). Same seed, same
        history (except ``wall_time``). Nelder-Mead is deterministic: a seed other than 0 is a
        ConfigError there (it would be ignored).
    workers
        1: evaluate in this process; N > 1: a process pool of N (differential evolution and
        random search; Nelder-Mead is serial and needs 1).
    popsize
        Differential evolution's population (absolute number of points, >= 5); default
        ``max(5, min(4 * n_parameters, budget // 4))``. Given with another method it is a
        ConfigError (it would be ignored).

    Returns
    -------
    TuningResult
    """
    import pandas as pd
    import scipy.optimize

    if not isinstance(problem, TuningProblem):
        raise ConfigError(f"tune: expected a TuningProblem, got {problem!r}.")
    if method not in METHODS:
        raise ConfigError(f"tune: method expected one of {list(METHODS)}, got {method!r}.")
    budget = _check_int("budget", budget, 1)
    seed = _check_int("seed", seed, 0)
    workers = _check_int("workers", workers, 1)
    if method == "nelder-mead" and workers != 1:
        raise ConfigError(
            "tune: nelder-mead evaluates one point at a time, so workers must be 1 (got "
            f"{workers}); use differential_evolution or random for a process pool."
        )
    if popsize is not None and method != "differential_evolution":
        raise ConfigError(
            f"tune: popsize (= {popsize!r}) applies to method 'differential_evolution' only; "
            f"method {method!r} would ignore it. Drop popsize or use differential_evolution."
        )
    if method == "nelder-mead" and seed != 0:
        raise ConfigError(
            f"tune: seed (= {seed}) applies to methods 'differential_evolution' and 'random' "
            "only; nelder-mead is deterministic (it starts at the baseline gains) and would "
            "ignore it. Drop the seed or use another method."
        )
    n = len(problem.parameters)
    notes: list[str] = []

    base_vals = problem.baseline_values()
    z0_raw = np.array([p.to_unit(base_vals[p.path]) for p in problem.parameters])
    z0 = np.clip(z0_raw, 0.0, 1.0)
    if np.any(z0 != z0_raw):
        outside = [p.path for p, a, b in zip(problem.parameters, z0, z0_raw) if a != b]
        notes.append(
            f"baseline gains outside the box for {outside}: the baseline is evaluated at its "
            "true values; the search starts from them clipped into the box."
        )

    # the baseline, at its true (unclipped) values; scales from it when normalising
    base_raw = problem.measure(base_vals)
    scales: dict[str, float] = {}
    obj = problem.objective
    if isinstance(obj, Objective) and obj.normalize == "baseline":
        scales, more = _baseline_scales(obj, base_raw)
        notes.extend(more)
    base_rec = problem.score(base_raw, scales or None)
    evaluator = _Evaluator(problem, scales or None)

    mapper, pool = _make_mapper(workers)
    drv = _Driver(evaluator, budget, mapper)
    drv.add(base_rec, "baseline", cached=False)
    if np.array_equal(z0, z0_raw):
        drv.cache[drv._key(_snap(z0))] = base_rec
    try:
        if method == "differential_evolution":
            npop = popsize if popsize is not None else max(5, min(4 * n, budget // 4))
            npop = _check_int("popsize", npop, 5)
            if budget < 2 * npop:
                raise ConfigError(
                    f"tune: differential_evolution needs budget >= 2 * popsize = {2 * npop} (one "
                    f"initial population and one generation), got budget = {budget}; raise the "
                    "budget or lower popsize (>= 5)."
                )
            maxiter = budget // npop - 1
            init = _lhs(n, npop, seed)
            init[0] = z0

            def de_map(func, iterable):
                pts = [np.asarray(x, dtype=float) for x in iterable]
                drv.batch(pts)
                return [func(x) for x in pts]

            try:
                scipy.optimize.differential_evolution(
                    drv.objective_of,
                    bounds=[(0.0, 1.0)] * n,
                    maxiter=maxiter,
                    popsize=npop,
                    init=init,
                    tol=0.0,
                    atol=0.0,
                    polish=False,
                    updating="deferred",
                    workers=de_map,
                    **_rng_kw(scipy.optimize.differential_evolution, seed),
                )
            except _BudgetSpent:
                pass
        elif method == "nelder-mead":
            simplex = [z0.copy()]
            for i in range(n):
                v = z0.copy()
                v[i] = v[i] + 0.15 if v[i] + 0.15 <= 1.0 else v[i] - 0.15
                simplex.append(v)

            def nm_f(z):
                return drv.batch([z])[0]

            try:
                scipy.optimize.minimize(
                    nm_f,
                    z0,
                    method="Nelder-Mead",
                    bounds=[(0.0, 1.0)] * n,
                    options={
                        "maxfev": budget,
                        "initial_simplex": np.array(simplex),
                        "xatol": 1e-6,
                        "fatol": 0.0,
                    },
                )
            except _BudgetSpent:
                pass
            if drv.n_search() < budget:
                notes.append(
                    f"nelder-mead converged after {drv.n_search()} of {budget} evaluations."
                )
        else:
            rng = np.random.default_rng(seed)
            try:
                drv.batch(list(rng.random((budget, n))))
            except _BudgetSpent:  # pragma: no cover - exactly budget points
                pass
    except BaseException:
        if pool is not None:  # Ctrl-C or an error: do not wait for the queued evaluations
            procs = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()
        raise
    else:
        if pool is not None:
            pool.shutdown()

    hist = pd.DataFrame(drv.rows).set_index("eval", drop=False)
    hist.index.name = None
    search = hist[hist["phase"] == "search"]
    if search.empty:  # pragma: no cover - budget >= 1 always gives a row
        raise RuntimeError("tune: the optimiser requested no evaluation")
    objs = hist["objective"].to_numpy(dtype=float)
    hist["best_so_far"] = np.minimum.accumulate(objs)
    ib = int(search["objective"].to_numpy(dtype=float).argmin())
    best_row = search.iloc[ib]
    best_eval = int(best_row["eval"])
    best_params = {p: float(best_row[p]) for p in problem.paths}
    j_best = float(best_row["objective"])
    j_base = float(base_rec["objective"])
    improvement = 1.0 - j_best / j_base if math.isfinite(j_base) and j_base != 0 else float("nan")
    if not improvement > 0:
        notes.append(
            f"the search found nothing better than the baseline (J_best = {j_best:.6g}, "
            f"J_baseline = {j_base:.6g})."
        )
    return TuningResult(
        best_params=best_params,
        best_objective=j_best,
        baseline_params=dict(base_vals),
        baseline_objective=j_base,
        improvement=float(improvement),
        history=hist,
        scenario=problem.scenario(best_params),
        method=method,
        budget=budget,
        seed=seed,
        scales=dict(scales),
        notes=tuple(notes),
        best_eval=best_eval,
        n_simulated=1 + sum(1 for r in drv.rows if r["phase"] == "search" and not r["cached"]),
    )


# ============================================================================ the TOML spec
_TOP_KEYS = ("description", "tune", "base", "parameters", "objective", "cases", "draws")
_TUNE_KEYS = ("name", "method", "budget", "seed", "workers", "popsize")
_BASE_KEYS = ("scenario", "controller", "alpha", "disturbance", "uncertainty", "set")
_PARAM_KEYS = ("low", "high", "scale")
_OBJ_KEYS = ("terms", "aggregate", "normalize", "divergence_penalty", "quantile")
_CASE_KEYS = ("weight", "disturbance", "uncertainty", "set")


@dataclass(frozen=True)
class TuningSpec:
    """A parsed tuning specification: the problem and the search settings."""

    name: str
    """Label of the tuning run."""
    problem: TuningProblem
    """The problem to solve."""
    method: str = "differential_evolution"
    """Optimiser (:data:`METHODS`)."""
    budget: int = 100
    """Search budget (evaluations)."""
    seed: int = 0
    """Seed of the search."""
    workers: int = 1
    """Process-pool size."""
    popsize: int | None = None
    """Differential evolution's population (None: default)."""
    description: str = ""
    """Free text from the file."""
    draws: Any = None
    """The :class:`telecrane.tuning_draws.DrawCases` of a ``[draws]`` table (None: [cases])."""


def _keys(where: str, table: Any, valid: Sequence[str]) -> dict:
    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: expected a table, got {table!r}.")
    for k in table:
        if k not in valid:
            raise ConfigError(
                f"{where}: unknown key {k!r}; valid keys: {', '.join(valid)}. Check the "
                "spelling (keys are case-sensitive)."
            )
    return dict(table)


def _set_items(where: str, s: Any) -> tuple[tuple[str, Any], ...]:
    if s is None:
        return ()
    if not isinstance(s, Mapping):
        raise ConfigError(
            f"{where}.set: expected a table of dotted overrides such as {{ t_end = 8.0 }}, got "
            f"{s!r}."
        )
    out = []

    def walk(prefix: str, d: Mapping) -> None:
        for k, v in d.items():
            key = f"{prefix}{k}"
            if isinstance(v, Mapping):
                walk(key + ".", v)
            else:
                out.append((key, v))

    walk("", s)
    return tuple(out)


def _base_scenario(base: Mapping[str, Any], source: str, root: Path | None) -> Scenario:
    from telecrane.config import load_scenario
    from telecrane.scenario import paper_scenario

    where = f"{source}: [base]"
    b = _keys(where, base, _BASE_KEYS)
    overrides = _set_items(where, b.pop("set", None))
    if "scenario" in b:
        extra = sorted(set(b) - {"scenario"})
        if extra:
            raise ConfigError(
                f"{where}: 'scenario' (a scenario file) excludes the preset keys {extra}; set "
                "those in the scenario file or drop 'scenario' and use controller/alpha/"
                "disturbance/uncertainty."
            )
        name = b["scenario"]
        if not isinstance(name, str):
            raise ConfigError(
                f"{where}.scenario: expected a file path or shipped name, got {name!r}."
            )
        p = Path(name)
        if root is not None and not p.is_absolute() and (root / p).is_file():
            name = str(root / p)
        scn = load_scenario(name)
    else:
        try:
            scn = paper_scenario(**b)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        except TypeError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return _apply_overrides(scn, overrides, f"{where}.set")


def parse_tuning_spec(
    doc: Mapping[str, Any], source: str = "<spec>", root: str | Path | None = None
) -> TuningSpec:
    """Build a :class:`TuningSpec` from a parsed TOML document (strictly).

    Every unknown key is a :class:`ConfigError` naming it and listing the valid ones; an
    unknown parameter path lists the tunable fields of the base controller; ``low >= high``,
    an unknown metric or method are errors. ``root`` is the folder relative scenario paths
    are resolved against (the spec file's folder).
    """
    d = _keys(source, doc, _TOP_KEYS)
    desc = d.get("description", "")
    if not isinstance(desc, str):
        raise ConfigError(f"{source}: description expected a string, got {desc!r}.")
    t = _keys(f"{source}: [tune]", d.get("tune", {}), _TUNE_KEYS)
    name = t.get("name", "tuning")
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{source}: [tune].name expected a non-empty string, got {name!r}.")
    method = t.get("method", "differential_evolution")
    if method not in METHODS:
        raise ConfigError(
            f"{source}: [tune].method expected one of {list(METHODS)}, got {method!r}."
        )
    ints = {}
    for k, default, lo in (("budget", 100, 1), ("seed", 0, 0), ("workers", 1, 1)):
        v = t.get(k, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ConfigError(f"{source}: [tune].{k} expected an integer >= {lo}, got {v!r}.")
        ints[k] = v
    popsize = t.get("popsize")
    if popsize is not None and (
        isinstance(popsize, bool) or not isinstance(popsize, int) or popsize < 5
    ):
        raise ConfigError(f"{source}: [tune].popsize expected an integer >= 5, got {popsize!r}.")
    # options that only some methods use are refused when set for another (never ignored)
    method_only = {
        "popsize": (("differential_evolution",), popsize is not None),
        "seed": (("differential_evolution", "random"), "seed" in t),
        "workers": (("differential_evolution", "random"), ints["workers"] != 1),
    }
    for key, (methods, given) in method_only.items():
        if given and method not in methods:
            raise ConfigError(
                f"{source}: [tune].{key} applies to method(s) {', '.join(map(repr, methods))} "
                f"only; method {method!r} would ignore it. Remove {key} or change the method."
            )
    if "base" not in d:
        raise ConfigError(
            f"{source}: missing [base] (the scenario to tune on, e.g. controller = 'smc')."
        )
    base = _base_scenario(d["base"], source, Path(root) if root is not None else None)

    ptab = d.get("parameters")
    if not isinstance(ptab, Mapping) or not ptab:
        raise ConfigError(
            f"{source}: expected a [parameters] table with at least one entry such as "
            f'[parameters."controller.lam[1]"] low = 0.1, high = 2.0; tunable fields of '
            f"{base.controller.name!r}: {_fields_text(base.controller)}."
        )
    params = []
    for path, spec in ptab.items():
        where = f"{source}: [parameters.{path!r}]"
        s = _keys(where, spec, _PARAM_KEYS)
        for k in ("low", "high"):
            if k not in s:
                raise ConfigError(f"{where}: missing {k!r}; give low, high (and scale).")
        try:
            p = Parameter(path, s["low"], s["high"], s.get("scale", "linear"))
            _resolve(base.controller, p.path)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        params.append(p)

    o = _keys(f"{source}: [objective]", d.get("objective", {}), _OBJ_KEYS)
    if "terms" not in o:
        raise ConfigError(
            f"{source}: [objective] needs terms = {{ metric = weight, ... }}; valid metrics: "
            f"{', '.join(METRICS)}."
        )
    cases = []
    draws = None
    if "draws" in d:
        from telecrane.tuning_draws import parse_draws

        if "cases" in d:
            raise ConfigError(
                f"{source}: [draws] and [cases] both given; the draws are the cases of a robust "
                "tuning. Keep one of them."
            )
        draws = parse_draws(d["draws"], base, f"{source}: [draws]")
    ctab = d.get("cases", {"nominal": {}}) if draws is None else {}
    if not isinstance(ctab, Mapping) or (not ctab and draws is None):
        raise ConfigError(f"{source}: [cases] expected a table of named cases, got {ctab!r}.")
    if draws is not None:
        cases.extend(draws.cases)
    for cname, spec in ctab.items():
        where = f"{source}: [cases.{cname}]"
        c = _keys(where, spec, _CASE_KEYS)
        try:
            cases.append(
                Case(
                    name=cname,
                    weight=c.get("weight", 1.0),
                    disturbance=c.get("disturbance"),
                    uncertainty=c.get("uncertainty"),
                    set=_set_items(where, c.get("set")),
                )
            )
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    try:
        objective = Objective(
            terms=o["terms"],
            cases=tuple(cases),
            aggregate=o.get("aggregate", "sum"),
            normalize=o.get("normalize", "none"),
            divergence_penalty=o.get("divergence_penalty", 1e3),
            quantile=o.get("quantile"),
        )
        problem = TuningProblem(base=base, parameters=tuple(params), objective=objective)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    return TuningSpec(
        name=name,
        problem=problem,
        method=method,
        budget=ints["budget"],
        seed=ints["seed"],
        workers=ints["workers"],
        popsize=popsize,
        description=desc,
        draws=draws,
    )


def shipped_specs() -> list[str]:
    """Names of the example specifications in ``telecrane/scenarios/tuning``."""
    from importlib import resources

    root = resources.files("telecrane.scenarios").joinpath("tuning")
    try:
        return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))
    except (FileNotFoundError, NotADirectoryError):  # pragma: no cover
        return []


def load_tuning_spec(path_or_name: str | Path) -> TuningSpec:
    """Load a tuning specification from a TOML file or by a shipped example's name."""
    from importlib import resources

    from telecrane.config import read_text_file

    p = Path(path_or_name)
    if p.is_dir():
        raise ConfigError(
            f"tuning spec {str(p)!r} is a folder, not a file; give the path of a .toml file."
        )
    if p.is_file():
        label, text, root = str(p), read_text_file(p, "tuning spec"), p.parent
    elif str(path_or_name) in shipped_specs():
        res = resources.files("telecrane.scenarios").joinpath("tuning", f"{path_or_name}.toml")
        label, text, root = f"{path_or_name} (shipped)", res.read_text(encoding="utf-8"), None
    else:
        raise ConfigError(
            f"tuning spec {str(path_or_name)!r} does not exist; give the path of a .toml file or "
            f"one of the shipped examples {shipped_specs()}."
        )
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: not valid TOML: {exc}") from None
    return parse_tuning_spec(doc, source=label, root=root)
