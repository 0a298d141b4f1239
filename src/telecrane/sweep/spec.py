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

    [base]                             # the one [base] grammar: telecrane.config.base
    scenario = "paper"                 # "paper" | "inline" | a scenario file or shipped name
    disturbance = "wind+faults"        # (the default of sweeps)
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

The ``[base]`` table follows :mod:`telecrane.config.base` with the keys :data:`BASE_KEYS`
(a sweep's controllers and orders come from ``[controllers]``); a scenario file is read into an
inline base. The distributions are :mod:`telecrane.sweep.distributions`.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from telecrane.config.base import INLINE, PAPER, BaseSpec, flatten_set, parse_base
from telecrane.config.paths import assign as apply_path
from telecrane.config.paths import get as get_path
from telecrane.config.paths import leaf_paths
from telecrane.errors import ConfigError
from telecrane.sweep.distributions import (
    DISTRIBUTIONS,
    SCALES,
    Distribution,
    ParamSpec,
    parse_params,
)
from telecrane.validation import check_keys, expected, plain, real

__all__ = [
    "BASE_KEYS",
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

_DEFAULT_RUNNER = "telecrane.simulation:run_case"
#: Earlier names of a runner, accepted in files and recorded under the current name
#: (``telecrane.simulate`` is a deprecated shim of ``telecrane.simulation``).
_RUNNER_ALIASES = {"telecrane.simulate:run_case": _DEFAULT_RUNNER}
#: Runners a specification *file* may name without ``--allow-runner`` (see
#: :func:`register_runner`). Any other ``"module:function"`` is code the file would import and
#: call, so it is refused unless trusted explicitly.
_REGISTERED_RUNNERS: set[str] = {_DEFAULT_RUNNER}
#: Most runs (draws x controllers) one sweep may hold: every task's configuration is built in
#: memory before the first run (6.4 KiB each for the paper's scenario, measured with
#: tracemalloc), so 10^5 runs take about 0.6 GiB and 10^10 draws would need tens of TiB.
#: Split larger studies into several sweeps (other seeds).
MAX_RUNS = 100_000
#: Keys of a sweep's ``[base]`` (telecrane.config.base without ``controller``/``alpha``, which
#: come from ``[controllers]``, and ``uncertainty``: draw it in ``[params]`` or fix it in ``set``).
BASE_KEYS = ("scenario", "disturbance", "set", "config")
#: The disturbance of a paper base that names none.
DEFAULT_DISTURBANCE = "wind+faults"
_OLD_IAE = re.compile(r"^iae_[A-Za-z_]+$")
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
    """The metric names :func:`telecrane.simulation.run_case` returns, in its order.

    Derived from the code, not copied: ``run_case`` returns :func:`telecrane.metrics.summary`
    of the run plus the table columns ``status, message, t_fail, wall_time, seed``
    (:data:`RESERVED_COLUMNS`, not metrics). ``summary`` gives every key (NaN-valued) for a
    diverged run, so the keys are read from the summary of a one-sample diverged result.
    A spec may not name the lower-case ``iae_<output>`` aliases of ``IAE_<output>`` (being
    dropped from the metrics; :func:`_check_metric_names` gives the new name).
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
    """Unknown metric names of the default runner are an error before any run.

    The lower-case ``iae_<output>`` of earlier releases is refused with its new name
    ``IAE_<output>`` (the metrics keep one spelling).
    """
    for m in metrics:
        if _OLD_IAE.match(m):
            new = "IAE_" + m[4:]
            raise ConfigError(
                f"sweep.metrics: {m!r} is now called {new!r} (the metrics keep only the "
                f"upper-case IAE_<output>); write {new!r}."
            )
    valid = [m for m in run_case_metrics() if not _OLD_IAE.match(m)]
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
        given literally in ``[base.config]``, or read from the scenario file ``[base]`` names).
    disturbance : str
        ``"none"``, ``"wind"`` or ``"wind+faults"`` (paper mode; recorded as the default
        ``"wind+faults"`` in inline mode, where the configuration holds the disturbances).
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
            raise expected(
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
        return json.loads(json.dumps(d, default=plain))

    def digest(self) -> str:
        """SHA-256 of the canonical JSON of :meth:`to_dict`: what a result folder is bound to."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @property
    def base(self) -> BaseSpec:
        """The ``[base]`` as a :class:`telecrane.config.base.BaseSpec`.

        ``base.start(entry.controller, entry.alpha)`` is an entry's configuration before the
        overrides; ``base.resolve(entry.controller, entry.alpha, entry.set)`` after them.
        """
        if self.scenario == PAPER:
            return BaseSpec(PAPER, disturbance=self.disturbance, set=self.base_set)
        return BaseSpec(INLINE, disturbance=None, config=self.base_config, set=self.base_set)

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
            {p.path: plain(cols[j][i]) for j, p in enumerate(self.params)}
            for i in range(self.draws)
        ]


# ------------------------------------------------------------------------ parsing
def parse_spec(data: Mapping[str, Any], root: str | Path | None = None) -> SweepSpec:
    """Validate a parsed TOML document and return the :class:`SweepSpec`.

    Parameters
    ----------
    data
        The parsed TOML document.
    root
        The folder a relative ``base.scenario`` file path is resolved against (the spec's).

    Raises
    ------
    ConfigError
        For any unknown table or key, unknown distribution or design, non-positive number of
        draws, impossible distribution parameters or bad types; the message names the key.
    """
    check_keys(data, ("sweep", "base", "controllers", "params"), "sweep specification")
    sw = data.get("sweep", {})
    if not isinstance(sw, Mapping):
        raise expected("[sweep]", "a table", sw, "Write a [sweep] table.")
    check_keys(sw, ("name", "draws", "seed", "design", "metrics", "runner"), "[sweep]")
    head = _parse_sweep_table(sw)
    base = parse_base(
        data.get("base", {}), root=root, default_disturbance=DEFAULT_DISTURBANCE, keys=BASE_KEYS
    )
    entries = _parse_controllers(data.get("controllers"), paper=base.form == PAPER)
    pspecs = parse_params(data.get("params", {}))
    _check_set_vs_params(base.set, entries, pspecs)
    paper = base.form == PAPER
    return SweepSpec(
        **head,
        controllers=entries,
        params=pspecs,
        scenario=PAPER if paper else INLINE,
        disturbance=base.disturbance if paper else DEFAULT_DISTURBANCE,
        base_set=base.set,
        base_config=None if paper else base.config,
    )


def _parse_sweep_table(sw: Mapping[str, Any]) -> dict[str, Any]:
    """The ``[sweep]`` keys: name, draws, seed, design, metrics and runner, checked."""
    if "draws" not in sw:
        raise ConfigError("[sweep]: missing 'draws' (the number of draws, a positive integer).")
    draws = sw["draws"]
    if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
        raise expected(
            "sweep.draws", "a positive integer", draws, "Ask for at least one draw, e.g. 100."
        )
    seed = sw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise expected("sweep.seed", "a non-negative integer", seed, "Use e.g. seed = 2026.")
    design = sw.get("design", "random")
    if design not in DESIGNS:
        raise ConfigError(
            f"sweep.design: unknown design {design!r}; valid designs are {list(DESIGNS)}."
        )
    runner = sw.get("runner", _DEFAULT_RUNNER)
    runner = _RUNNER_ALIASES.get(runner, runner) if isinstance(runner, str) else runner
    if not isinstance(runner, str) or runner.count(":") != 1:
        raise expected(
            "sweep.runner", "'module:function'", runner, f"Default: {_DEFAULT_RUNNER!r}."
        )
    name = sw.get("name", "sweep")
    if not isinstance(name, str):
        raise expected("sweep.name", "a string", name, "Quote the name.")
    metrics = _parse_metrics(sw.get("metrics"), runner)
    return {
        "name": name,
        "draws": draws,
        "seed": seed,
        "design": design,
        "metrics": metrics,
        "runner": runner,
    }


def _parse_metrics(metrics: Any, runner: str) -> tuple[str, ...] | None:
    if metrics is None:
        return None
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise expected("sweep.metrics", "a list of metric names", metrics, 'e.g. ["Mp_psi"].')
    if not metrics:
        raise ConfigError("sweep.metrics: expected a non-empty list (or omit it for all).")
    clash = [m for m in metrics if m in RESERVED_COLUMNS]
    if clash:
        raise ConfigError(f"sweep.metrics: {clash} are table columns, not metrics.")
    if runner == _DEFAULT_RUNNER:
        # Known before any run for the default runner; another runner's outputs are checked
        # on its first successful run (telecrane.sweep._check_metrics).
        _check_metric_names(metrics)
    return tuple(metrics)


def _parse_controllers(ctrls: Any, paper: bool) -> tuple[ControllerEntry, ...]:
    """The ``[controllers.LABEL]`` tables (``controller``/``alpha`` only with a paper base)."""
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
            raise expected(where, "a table", tab, "Write [controllers.NAME] with controller = ...")
        check_keys(tab, ("controller", "alpha", "set"), where)
        ctrl = tab.get("controller")
        if paper and not isinstance(ctrl, str):
            raise expected(
                f"{where}.controller", "a controller name", ctrl, 'e.g. "nfoc" or "smc".'
            )
        if not paper and ("controller" in tab or "alpha" in tab):
            raise ConfigError(
                f"{where}: 'controller' and 'alpha' are only used with base.scenario = 'paper'; "
                "with an inline base (or a scenario file) set the controller's fields through "
                "set = { ... }."
            )
        alpha = tab.get("alpha")
        if alpha is not None:
            alpha = real(alpha, f"{where}.alpha")
            if not 0.0 < alpha <= 1.0:
                raise expected(f"{where}.alpha", "0 < alpha <= 1", alpha, "Use e.g. 0.95.")
        entries.append(
            ControllerEntry(
                label=label,
                controller=ctrl,
                alpha=alpha,
                set=flatten_set(tab.get("set", {}), f"{where}.set"),
            )
        )
    return tuple(entries)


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


def load_spec(path: str | Path, allow_runner: bool = False) -> SweepSpec:
    """Read and validate a sweep specification TOML file.

    ``path`` may also name a shipped example (``"paper_robustness"`` finds
    ``telecrane/scenarios/sweeps/paper_robustness.toml``). A file whose ``sweep.runner`` is
    not a registered runner (:func:`register_runner`) is refused unless ``allow_runner``: a
    specification file is data, except when it names a runner, which is code.
    """
    from telecrane.config.files import read_spec_file

    data, label, root = read_spec_file(path, "sweeps", "sweep specification", "examples")
    try:
        spec = parse_spec(data, root=root)
    except ConfigError as exc:
        raise ConfigError(f"{label}: {exc}") from None
    if not allow_runner:
        check_runner_trusted(spec.runner, label)
    return spec
