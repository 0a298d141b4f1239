"""The sweep specification: TOML in, a validated :class:`SweepSpec` out.

A specification names the controllers, the uncertain quantities with their distributions, the
sampling design, the number of draws, the seed and the metrics to collect. Every table and key
is checked; an unknown key, distribution or design, a bad number of draws or an impossible
distribution parameter is a :class:`~telecrane.errors.ConfigError` that names the key and says
what is valid. Names of uncertain quantities are dotted paths into the ``Scenario.to_dict()``
dictionary (``"plant.mp"``, ``"wind.qw"``, ``"x0.1"`` for a list element); they are checked
against the base configuration of every controller in :func:`validate_paths`.

Example (the shipped ``scenarios/sweeps/paper_robustness.toml`` is a complete one)::

    [sweep]
    name = "mass-and-wind"
    draws = 200
    seed = 2026
    design = "lhs"                     # "random" | "lhs" | "sobol"
    metrics = ["Mp_psi", "ess_q"]      # omitted: every numeric output of run_case

    [base]
    scenario = "paper"                 # paper_scenario(controller, alpha, disturbance)
    disturbance = "wind+faults"
    set = { t_end = 45.0 }             # fixed dotted-path overrides for every run

    [controllers.nfoc]
    controller = "nfoc"
    alpha = 0.95

    [controllers.smc]
    controller = "smc"

    [params."plant.mp"]
    dist = "uniform"
    low = -0.5
    high = 1.0
    scale = "relative"                 # value = nominal * (1 + draw)
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import hashlib
import json
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from telecrane.config.paths import assign as apply_path
from telecrane.config.paths import get as get_path
from telecrane.config.paths import leaf_paths, parse
from telecrane.disturbances import DISTURBANCES
from telecrane.errors import ConfigError

__all__ = [
    "DESIGNS",
    "DISTRIBUTIONS",
    "SCALES",
    "ControllerEntry",
    "Distribution",
    "ParamSpec",
    "SweepSpec",
    "apply_path",
    "get_path",
    "leaf_paths",
    "load_spec",
    "parse_spec",
    "run_case_metrics",
]

#: Sampling designs of the unit hypercube. ``random``: independent uniforms
#: (``numpy.random.Generator.random``); ``lhs``: Latin hypercube
#: (``scipy.stats.qmc.LatinHypercube``); ``sobol``: scrambled Sobol' sequence
#: (``scipy.stats.qmc.Sobol``; its balance properties need a power-of-two number of draws).
DESIGNS = ("random", "lhs", "sobol")

#: Distributions and their parameters (each is sampled by its inverse CDF from one design column).
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "std"),  # optional truncation: "low" and/or "high"
    "loguniform": ("low", "high"),
    "choice": ("values",),
}
_OPTIONAL_DIST_KEYS = {"normal": ("low", "high")}

#: How a drawn number becomes the value at its path. ``absolute``: value = draw;
#: ``relative``: value = nominal * (1 + draw) (a relative change, as in the paper's Section 4.3,
#: "+100 %" = 1.0); ``factor``: value = nominal * draw.
SCALES = ("absolute", "relative", "factor")

_DEFAULT_RUNNER = "telecrane.simulate:run_case"
#: Runners a specification *file* may name without ``--allow-runner`` (see
#: :func:`register_runner`). Any other ``"module:function"`` is code the file would import and
#: call, so it is refused unless trusted explicitly.
_REGISTERED_RUNNERS: set[str] = {_DEFAULT_RUNNER}
#: Most runs (draws x controllers) one sweep may hold: every task's configuration is built in
#: memory before the first run (6.4 KiB each for the paper's scenario, measured with
#: tracemalloc), so 10^5 runs take about 0.6 GiB and 10^10 draws would need tens of TiB.
#: Split larger studies into several sweeps (other seeds).
MAX_RUNS = 100_000
_SCENARIO_MODES = ("paper", "inline")
_LABEL_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]*$")
#: Columns of the result table that are not metrics (a metric may not take these names).
RESERVED_COLUMNS = (
    "run_id",
    "draw",
    "controller",
    "seed",
    "status",
    "message",
    "t_fail",
    "wall_time",
)


def register_runner(name: str) -> None:
    """Let specification files name the runner ``"module:function"`` without ``--allow-runner``.

    Call it from the module that defines the runner (a plug-in) before loading the files.
    """
    if not isinstance(name, str) or name.count(":") != 1:
        raise ConfigError(f"register_runner: expected 'module:function', got {name!r}.")
    _REGISTERED_RUNNERS.add(name)


def registered_runners() -> list[str]:
    """The runners a specification file may name without ``allow_runner``."""
    return sorted(_REGISTERED_RUNNERS)


def check_runner_trusted(runner: str, where: str) -> None:
    """Refuse an unregistered runner named by a file (it would import and call any code)."""
    if runner in _REGISTERED_RUNNERS:
        return
    raise ConfigError(
        f"{where}: sweep.runner = {runner!r} is not a registered runner ({registered_runners()}); "
        "a specification that names another runner is code (its module is imported and the "
        "function called). If you trust this file, pass --allow-runner (run_sweep(..., "
        "allow_runner=True)); otherwise remove the runner line."
    )


def run_case_metrics() -> tuple[str, ...]:
    """The metric names :func:`telecrane.simulate.run_case` returns, in its order.

    Derived from the code, not copied: ``run_case`` returns :func:`telecrane.metrics.summary`
    of the run plus the table columns ``status, message, t_fail, wall_time, seed``
    (:data:`RESERVED_COLUMNS`, not metrics). ``summary`` gives every key (NaN-valued) for a
    diverged run, so the keys are read from the summary of a one-sample diverged result.
    """
    global _RUN_CASE_METRICS
    if _RUN_CASE_METRICS is None:
        from telecrane.metrics import summary
        from telecrane.results import SimulationResult

        failed = SimulationResult(
            t=np.zeros(1),
            x=np.zeros((1, 10)),
            u=np.zeros((1, 3)),
            ref=np.zeros(5),
            e=np.zeros((1, 3)),
            Lhat=np.zeros((1, 3)),
            status="diverged",
        )
        _RUN_CASE_METRICS = tuple(k for k in summary(failed) if k not in RESERVED_COLUMNS)
    return _RUN_CASE_METRICS


_RUN_CASE_METRICS: tuple[str, ...] | None = None


def _check_metric_names(metrics: Sequence[str]) -> None:
    """Unknown metric names of the default runner are an error before any run."""
    valid = run_case_metrics()
    unknown = [m for m in metrics if m not in valid]
    if not unknown:
        return
    hints = []
    for m in unknown:
        close = difflib.get_close_matches(m, valid, n=3, cutoff=0.6)
        if close:
            hints.append(f"{m!r}: did you mean {close}?")
    hint = (" " + " ".join(hints)) if hints else ""
    raise ConfigError(
        f"sweep.metrics: unknown metric name(s) {unknown}; {_DEFAULT_RUNNER} returns "
        f"{', '.join(valid)}.{hint} Fix the list (or omit it to keep every metric)."
    )


def _err(where: str, expected: str, got: Any, fix: str) -> ConfigError:
    return ConfigError(f"{where}: expected {expected}, got {got!r}. {fix}")


def _check_keys(table: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    unknown = [k for k in table if k not in allowed]
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {unknown}; valid keys are {sorted(allowed)}. "
            "Remove or rename them."
        )


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _err(where, "a number", value, "Write a TOML integer or float.")
    x = float(value)
    if not math.isfinite(x):
        raise _err(where, "a finite number", value, "Use a finite value.")
    return x


@dataclasses.dataclass(frozen=True)
class Distribution:
    """A one-dimensional distribution, sampled by its inverse CDF (``ppf``).

    Attributes
    ----------
    kind : str
        One of :data:`DISTRIBUTIONS`.
    params : tuple of (str, value) pairs
        The distribution's parameters, e.g. ``(("low", -0.5), ("high", 1.0))``; for ``choice``
        ``(("values", (v0, v1, ...)),)``. Units are those of the drawn number (see the scale
        of the owning :class:`ParamSpec`).
    """

    kind: str
    params: tuple[tuple[str, Any], ...]

    def __post_init__(self) -> None:
        if self.kind not in DISTRIBUTIONS:
            raise ConfigError(
                f"Distribution: unknown distribution {self.kind!r}; valid ones are "
                f"{sorted(DISTRIBUTIONS)}."
            )
        p = dict(self.params)
        if self.kind in ("uniform", "loguniform"):
            if not p["low"] < p["high"]:
                raise ConfigError(
                    f"Distribution {self.kind}: expected low < high, got low={p['low']}, "
                    f"high={p['high']}. Swap or widen the bounds."
                )
            if self.kind == "loguniform" and p["low"] <= 0:
                raise ConfigError(
                    f"Distribution loguniform: expected 0 < low, got low={p['low']}. "
                    "A log-uniform distribution needs positive bounds; use 'uniform' otherwise."
                )
        elif self.kind == "normal":
            if not p["std"] > 0:
                raise ConfigError(
                    f"Distribution normal: expected std > 0, got std={p['std']}. "
                    "Use a positive standard deviation."
                )
            lo, hi = p.get("low", -math.inf), p.get("high", math.inf)
            if not lo < hi:
                raise ConfigError(
                    f"Distribution normal: expected low < high for the truncation, got "
                    f"low={lo}, high={hi}."
                )
        elif self.kind == "choice" and len(p["values"]) == 0:
            raise ConfigError("Distribution choice: expected a non-empty list 'values', got [].")

    @property
    def numeric(self) -> bool:
        """True when every possible draw is a number (all but ``choice`` of non-numbers)."""
        if self.kind != "choice":
            return True
        return all(
            isinstance(v, int | float) and not isinstance(v, bool)
            for v in dict(self.params)["values"]
        )

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Map uniforms ``u`` in [0, 1) to draws (inverse CDF); returns an object array for choice.

        Parameters
        ----------
        u : ndarray, shape (n,)
            Points of one design column, 0 <= u < 1.
        """
        from scipy import stats

        u = np.asarray(u, dtype=float)
        p = dict(self.params)
        if self.kind == "uniform":
            return p["low"] + (p["high"] - p["low"]) * u
        if self.kind == "loguniform":
            lo, hi = math.log(p["low"]), math.log(p["high"])
            return np.exp(lo + (hi - lo) * u)
        if self.kind == "normal":
            lo, hi = p.get("low", -math.inf), p.get("high", math.inf)
            if math.isinf(lo) and math.isinf(hi):
                return stats.norm.ppf(u, loc=p["mean"], scale=p["std"])
            a, b = (lo - p["mean"]) / p["std"], (hi - p["mean"]) / p["std"]
            return stats.truncnorm.ppf(u, a, b, loc=p["mean"], scale=p["std"])
        values = p["values"]
        idx = np.minimum((u * len(values)).astype(int), len(values) - 1)
        out = np.empty(len(u), dtype=object)
        for i, j in enumerate(idx):
            out[i] = values[j]
        return out


@dataclasses.dataclass(frozen=True)
class ParamSpec:
    """One uncertain quantity.

    Attributes
    ----------
    path : str
        Dotted path into ``Scenario.to_dict()``, e.g. ``"plant.mp"`` (a list element by its
        index: ``"x0.1"``).
    dist : Distribution
        How the number is drawn.
    scale : str
        One of :data:`SCALES`: ``absolute`` (value = draw, in the quantity's SI unit),
        ``relative`` (value = nominal * (1 + draw), draw dimensionless) or ``factor``
        (value = nominal * draw).
    """

    path: str
    dist: Distribution
    scale: str = "absolute"

    def __post_init__(self) -> None:
        if self.scale not in SCALES:
            raise ConfigError(
                f"params.{self.path}.scale: expected one of {list(SCALES)}, got {self.scale!r}."
            )
        if self.scale != "absolute" and not self.dist.numeric:
            raise ConfigError(
                f"params.{self.path}: scale {self.scale!r} needs numeric values; got a "
                "choice of non-numbers. Use scale = 'absolute'."
            )

    def value(self, draw: Any, nominal: Any) -> Any:
        """The value written at :attr:`path` for a drawn number and the base (nominal) value."""
        if self.scale == "absolute":
            return _plain(draw)
        if self.scale == "relative":
            return float(nominal) * (1.0 + float(draw))
        return float(nominal) * float(draw)


@dataclasses.dataclass(frozen=True)
class ControllerEntry:
    """One controller of the sweep; every draw is run with every controller (paired design).

    Attributes
    ----------
    label : str
        The name in the result table (the TOML table name, e.g. ``nfoc-0.95``).
    controller : str or None
        Controller name for ``paper_scenario`` (``"nfoc"``, ``"smc"``, ...); None in inline mode.
    alpha : float or None
        Fractional order for ``paper_scenario`` (dimensionless, 0 < alpha <= 1); None: default.
    set : tuple of (path, value) pairs
        Fixed overrides for this controller, applied after the base overrides.
    """

    label: str
    controller: str | None = None
    alpha: float | None = None
    set: tuple[tuple[str, Any], ...] = ()


@dataclasses.dataclass(frozen=True)
class SweepSpec:
    """A validated sweep specification (see the module docstring for the TOML form).

    Attributes
    ----------
    name : str
        Free-text name of the sweep.
    draws : int
        Number of draws of the uncertain quantities (each run with every controller).
    seed : int
        Seed of the design and of the per-draw seeds passed to ``run_case`` (sensor noise).
    design : str
        One of :data:`DESIGNS`.
    controllers : tuple of ControllerEntry
        The controllers, in table order.
    params : tuple of ParamSpec
        The uncertain quantities, in table order (one design column each).
    metrics : tuple of str or None
        Metrics to keep from ``run_case``'s output; None keeps every numeric one.
    scenario : str
        ``"paper"`` (base from ``telecrane.scenario.paper_scenario``) or ``"inline"`` (base
        given literally in ``[base.config]``).
    disturbance : str
        ``"none"``, ``"wind"`` or ``"wind+faults"`` (paper mode).
    base_set : tuple of (path, value) pairs
        Fixed overrides applied to every run's configuration.
    base_config : dict or None
        The literal base configuration (inline mode).
    runner : str
        ``"module:function"`` of the pure function ``f(config: dict, seed: int) -> dict``.
    """

    name: str
    draws: int
    seed: int
    design: str
    controllers: tuple[ControllerEntry, ...]
    params: tuple[ParamSpec, ...]
    metrics: tuple[str, ...] | None = None
    scenario: str = "paper"
    disturbance: str = "wind+faults"
    base_set: tuple[tuple[str, Any], ...] = ()
    base_config: dict[str, Any] | None = None
    runner: str = _DEFAULT_RUNNER

    def __post_init__(self) -> None:
        if isinstance(self.draws, bool) or not isinstance(self.draws, int) or self.draws < 1:
            raise _err(
                "sweep.draws", "a positive integer", self.draws, "Ask for at least one draw."
            )
        n_runs = self.draws * max(1, len(self.controllers))
        if n_runs > MAX_RUNS:
            raise ConfigError(
                f"sweep.draws: {self.draws} draws x {len(self.controllers)} controller(s) = "
                f"{n_runs} runs, more than one sweep holds ({MAX_RUNS}; every run's "
                "configuration is built in memory first, about 6 KiB each). Ask for fewer "
                "draws, or split the study into several sweeps with different seeds."
            )
        if self.design not in DESIGNS:
            raise ConfigError(
                f"sweep.design: unknown design {self.design!r}; valid designs are {list(DESIGNS)}."
            )
        if not self.controllers:
            raise ConfigError("controllers: expected at least one [controllers.NAME] table.")

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (JSON-able); :meth:`digest` hashes it."""
        d = dataclasses.asdict(self)
        return json.loads(json.dumps(d, default=_plain))

    def digest(self) -> str:
        """SHA-256 of the canonical JSON of :meth:`to_dict`: what a result folder is bound to."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def input_names(self) -> list[str]:
        """Column names of the uncertain inputs in the result table (their paths)."""
        return [p.path for p in self.params]

    def unit_samples(self) -> np.ndarray:
        """The design on the unit hypercube, shape (draws, n_params), reproducible from the seed."""
        d = len(self.params)
        if d == 0:
            return np.zeros((self.draws, 0))
        rng = np.random.default_rng(np.random.SeedSequence(self.seed))
        if self.design == "random":
            return rng.random((self.draws, d))
        from scipy.stats import qmc

        if self.design == "lhs":
            return qmc.LatinHypercube(d, rng=rng).random(self.draws)
        import warnings

        with warnings.catch_warnings():
            # scipy warns when n is not a power of two (balance is lost); the spec docs say so.
            warnings.simplefilter("ignore", UserWarning)
            return qmc.Sobol(d, scramble=True, rng=rng).random(self.draws)

    def draw_seeds(self) -> list[int]:
        """One seed per draw (passed to ``run_case``; the same for every controller)."""
        return [
            int(np.random.SeedSequence(self.seed, spawn_key=(i,)).generate_state(1)[0])
            for i in range(self.draws)
        ]

    def samples(self) -> list[dict[str, Any]]:
        """The drawn numbers (before scaling), one dict ``{path: draw}`` per draw."""
        u = self.unit_samples()
        cols = [p.dist.ppf(u[:, j]) for j, p in enumerate(self.params)]
        return [
            {p.path: _plain(cols[j][i]) for j, p in enumerate(self.params)}
            for i in range(self.draws)
        ]


def _plain(v: Any) -> Any:
    """NumPy scalars to Python scalars (JSON-able); other values unchanged."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


# ------------------------------------------------------------------------ parsing
def _parse_dist(path: str, table: Mapping[str, Any]) -> ParamSpec:
    where = f'params."{path}"'
    if not isinstance(table, Mapping):
        raise _err(where, "a table with 'dist' and its parameters", table, "See docs/sweeps.md.")
    kind = table.get("dist")
    if kind not in DISTRIBUTIONS:
        raise ConfigError(
            f"{where}.dist: unknown distribution {kind!r}; valid distributions are "
            f"{sorted(DISTRIBUTIONS)} (with parameters "
            + ", ".join(f"{k}: {list(v)}" for k, v in DISTRIBUTIONS.items())
            + ")."
        )
    required = DISTRIBUTIONS[kind]
    optional = _OPTIONAL_DIST_KEYS.get(kind, ())
    _check_keys(table, ("dist", "scale", *required, *optional), where)
    missing = [k for k in required if k not in table]
    if missing:
        raise ConfigError(
            f"{where}: distribution {kind!r} needs {list(required)}; missing {missing}."
        )
    params: list[tuple[str, Any]] = []
    for k in (*required, *optional):
        if k not in table:
            continue
        if k == "values":
            vals = table[k]
            if not isinstance(vals, list):
                raise _err(f"{where}.values", "a list", vals, "Write values = [v0, v1, ...].")
            params.append((k, tuple(vals)))
        else:
            params.append((k, _number(table[k], f"{where}.{k}")))
    try:
        dist = Distribution(kind, tuple(params))
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    scale = table.get("scale", "absolute")
    if scale not in SCALES:
        raise ConfigError(f"{where}.scale: expected one of {list(SCALES)}, got {scale!r}.")
    return ParamSpec(path=path, dist=dist, scale=scale)


def _parse_set(table: Any, where: str) -> tuple[tuple[str, Any], ...]:
    if not isinstance(table, Mapping):
        raise _err(
            where, "a table of dotted paths and values", table, 'Write set = { "t_end" = 5.0 }.'
        )
    # TOML turns unquoted a.b = 1 into nested tables: flatten them back to dotted paths.
    flat: list[tuple[str, Any]] = []

    def walk(node: Mapping[str, Any], prefix: str) -> None:
        for k, v in node.items():
            if isinstance(v, Mapping):
                walk(v, f"{prefix}{k}.")
            else:
                flat.append((f"{prefix}{k}", v))

    walk(table, "")
    return tuple(flat)


def parse_spec(data: Mapping[str, Any]) -> SweepSpec:
    """Validate a parsed TOML document and return the :class:`SweepSpec`.

    Raises
    ------
    ConfigError
        For any unknown table or key, unknown distribution or design, non-positive number of
        draws, impossible distribution parameters or bad types; the message names the key.
    """
    _check_keys(data, ("sweep", "base", "controllers", "params"), "sweep specification")
    sw = data.get("sweep", {})
    if not isinstance(sw, Mapping):
        raise _err("[sweep]", "a table", sw, "Write a [sweep] table.")
    _check_keys(sw, ("name", "draws", "seed", "design", "metrics", "runner"), "[sweep]")
    if "draws" not in sw:
        raise ConfigError("[sweep]: missing 'draws' (the number of draws, a positive integer).")
    draws = sw["draws"]
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
        raise _err(
            "sweep.draws", "a positive integer", draws, "Ask for at least one draw, e.g. 100."
        )
    seed = sw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _err("sweep.seed", "a non-negative integer", seed, "Use e.g. seed = 2026.")
    design = sw.get("design", "random")
    if design not in DESIGNS:
        raise ConfigError(
            f"sweep.design: unknown design {design!r}; valid designs are {list(DESIGNS)}."
        )
    metrics = sw.get("metrics")
    if metrics is not None:
        if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
            raise _err("sweep.metrics", "a list of metric names", metrics, 'e.g. ["Mp_psi"].')
        if not metrics:
            raise ConfigError("sweep.metrics: expected a non-empty list (or omit it for all).")
        clash = [m for m in metrics if m in RESERVED_COLUMNS]
        if clash:
            raise ConfigError(f"sweep.metrics: {clash} are table columns, not metrics.")
        metrics = tuple(metrics)
    runner = sw.get("runner", _DEFAULT_RUNNER)
    if not isinstance(runner, str) or runner.count(":") != 1:
        raise _err("sweep.runner", "'module:function'", runner, f"Default: {_DEFAULT_RUNNER!r}.")
    if metrics is not None and runner == _DEFAULT_RUNNER:
        # Known before any run for the default runner; another runner's outputs are checked
        # on its first successful run (telecrane.sweep._check_metrics).
        _check_metric_names(metrics)
    name = sw.get("name", "sweep")
    if not isinstance(name, str):
        raise _err("sweep.name", "a string", name, "Quote the name.")

    base = data.get("base", {})
    if not isinstance(base, Mapping):
        raise _err("[base]", "a table", base, "Write a [base] table.")
    _check_keys(base, ("scenario", "disturbance", "set", "config"), "[base]")
    scenario = base.get("scenario", "paper")
    if scenario not in _SCENARIO_MODES:
        raise ConfigError(
            f"base.scenario: expected one of {list(_SCENARIO_MODES)}, got {scenario!r}."
        )
    disturbance = base.get("disturbance", "wind+faults")
    if disturbance not in DISTURBANCES:
        raise ConfigError(
            f"base.disturbance: expected one of {list(DISTURBANCES)}, got {disturbance!r}."
        )
    if scenario == "inline" and "disturbance" in base:
        raise ConfigError(
            "base.disturbance: only used with base.scenario = 'paper'; an inline base holds its "
            "disturbances in [base.config]. Remove it."
        )
    base_config = base.get("config")
    if scenario == "inline":
        if not isinstance(base_config, Mapping):
            raise ConfigError(
                "base.config: scenario = 'inline' needs the literal base configuration in a "
                "[base.config] table."
            )
        base_config = copy.deepcopy(dict(base_config))
    elif base_config is not None:
        raise ConfigError("base.config: only used with scenario = 'inline'; remove it.")
    base_set = _parse_set(base.get("set", {}), "base.set")

    ctrls = data.get("controllers")
    if not isinstance(ctrls, Mapping) or not ctrls:
        raise ConfigError(
            "controllers: expected at least one [controllers.NAME] table, e.g. "
            '[controllers.nfoc] controller = "nfoc"  alpha = 0.95.'
        )
    entries = []
    for label, tab in ctrls.items():
        where = f"controllers.{label}"
        if not _LABEL_RE.match(label):
            raise ConfigError(f"{where}: a label may hold letters, digits and _ . + - only.")
        if not isinstance(tab, Mapping):
            raise _err(where, "a table", tab, "Write [controllers.NAME] with controller = ...")
        _check_keys(tab, ("controller", "alpha", "set"), where)
        ctrl = tab.get("controller")
        if scenario == "paper" and not isinstance(ctrl, str):
            raise _err(f"{where}.controller", "a controller name", ctrl, 'e.g. "nfoc" or "smc".')
        if scenario == "inline" and ("controller" in tab or "alpha" in tab):
            raise ConfigError(
                f"{where}: 'controller' and 'alpha' are only used with base.scenario = 'paper'; "
                "with an inline base set the controller's fields through set = { ... }."
            )
        alpha = tab.get("alpha")
        if alpha is not None:
            alpha = _number(alpha, f"{where}.alpha")
            if not 0.0 < alpha <= 1.0:
                raise _err(f"{where}.alpha", "0 < alpha <= 1", alpha, "Use e.g. 0.95.")
        entries.append(
            ControllerEntry(
                label=label,
                controller=ctrl,
                alpha=alpha,
                set=_parse_set(tab.get("set", {}), f"{where}.set"),
            )
        )

    params = data.get("params", {})
    if not isinstance(params, Mapping):
        raise _err("[params]", "a table of quantities", params, 'Write [params."plant.mp"].')
    pspecs = []
    for path, tab in _flatten_params(params):
        parse(path)
        pspecs.append(_parse_dist(path, tab))
    _check_set_vs_params(base_set, entries, pspecs)
    return SweepSpec(
        name=name,
        draws=draws,
        seed=seed,
        design=design,
        controllers=tuple(entries),
        params=tuple(pspecs),
        metrics=metrics,
        scenario=scenario,
        disturbance=disturbance,
        base_set=base_set,
        base_config=base_config,
        runner=runner,
    )


def _check_set_vs_params(
    base_set: Sequence[tuple[str, Any]],
    entries: Sequence[ControllerEntry],
    pspecs: Sequence[ParamSpec],
) -> None:
    """A path both fixed (``set``) and drawn (``[params]``) is ambiguous: refuse it."""
    drawn = {p.path for p in pspecs}
    tables = [("base.set", base_set)]
    tables += [(f"controllers.{e.label}.set", e.set) for e in entries]
    for where, pairs in tables:
        for path, _ in pairs:
            clash = [d for d in drawn if d == path or d.startswith(path + ".")]
            if clash:
                raise ConfigError(
                    f"{where}: {path!r} is fixed there and drawn in [params] ({clash}); the "
                    "draw would replace the fixed value in every run. Keep one of them: "
                    f"remove {path!r} from the set table or its [params] entry."
                )


def _flatten_params(params: Mapping[str, Any]) -> list[tuple[str, Any]]:
    """``[params."plant.mp"]`` and ``[params.plant.mp]`` both name the path ``plant.mp``."""
    out: list[tuple[str, Any]] = []

    def walk(node: Mapping[str, Any], prefix: str) -> None:
        for k, v in node.items():
            if isinstance(v, Mapping) and "dist" not in v:
                walk(v, f"{prefix}{k}.")
            else:
                out.append((f"{prefix}{k}", v))

    walk(params, "")
    return out


def load_spec(path: str | Path, allow_runner: bool = False) -> SweepSpec:
    """Read and validate a sweep specification TOML file.

    ``path`` may also name a shipped example (``"paper_robustness"`` finds
    ``telecrane/scenarios/sweeps/paper_robustness.toml``). A file whose ``sweep.runner`` is
    not a registered runner (:func:`register_runner`) is refused unless ``allow_runner``: a
    specification file is data, except when it names a runner, which is code.
    """
    from telecrane.config import read_text_file

    p = Path(path)
    if p.is_dir():
        raise ConfigError(
            f"sweep specification {str(p)!r} is a folder, not a file; give the path of a "
            ".toml file (or the name of a shipped example)."
        )
    if not p.exists():
        shipped = Path(__file__).resolve().parent.parent / "scenarios" / "sweeps"
        cand = shipped / (p.name if p.suffix == ".toml" else f"{p.name}.toml")
        if cand.exists():
            p = cand
        else:
            avail = sorted(x.stem for x in shipped.glob("*.toml")) if shipped.exists() else []
            raise FileNotFoundError(
                f"sweep specification {str(path)!r} not found (shipped examples: {avail})."
            )
    try:
        data = tomllib.loads(read_text_file(p, "sweep specification"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML: {exc}") from None
    try:
        spec = parse_spec(data)
    except ConfigError as exc:
        raise ConfigError(f"{p}: {exc}") from None
    if not allow_runner:
        check_runner_trusted(spec.runner, str(p))
    return spec
