"""The TOML tuning specification: ``telecrane tune SPEC.toml`` (docs/tuning.md).

A specification holds ``description``, ``[tune]`` (name, method, budget, seed, workers,
popsize), ``[base]`` (the scenario whose controller is tuned), ``[parameters."<path>"]`` (one
box per gain), ``[objective]`` (terms, aggregate, normalize, divergence_penalty, quantile) and
either ``[cases.<name>]`` or a robust tuning's ``[draws]`` (:mod:`telecrane.tuning.draws`).
:func:`parse_tuning_spec` reads it strictly: every unknown key is a :class:`ConfigError` naming
it and listing the valid ones.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecrane.config.base import flatten_set
from telecrane.errors import ConfigError
from telecrane.scenario import Scenario
from telecrane.tuning.paths import fields_text, resolve
from telecrane.tuning.problem import Case, Objective, Parameter, TuningProblem
from telecrane.tuning.scoring import METRICS
from telecrane.tuning.search import METHODS
from telecrane.validation import check_keys

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.tuning.draws import DrawCases

__all__ = ["TuningSpec", "load_tuning_spec", "parse_tuning_spec", "shipped_specs"]

_TOP_KEYS = ("description", "tune", "base", "parameters", "objective", "cases", "draws")
_TUNE_KEYS = ("name", "method", "budget", "seed", "workers", "popsize")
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
    draws: DrawCases | None = None
    """The :class:`telecrane.tuning.draws.DrawCases` of a ``[draws]`` table (None: [cases])."""


def _keys(where: str, table: object, valid: Sequence[str]) -> dict[str, Any]:
    """``table`` as a dict, or a ConfigError: not a table, or a key not in ``valid``."""
    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: expected a table, got {table!r}.")
    check_keys(table, valid, where, each=True)
    return dict(table)


def _base_scenario(base: object, source: str, root: Path | None) -> Scenario:
    """The ``[base]`` scenario (:func:`telecrane.config.base.parse_base`; disturbance "none")."""
    from telecrane.config.base import parse_base

    try:
        return parse_base(base, root=root, default_disturbance="none").build()
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def _int_option(source: str, t: Mapping[str, Any], key: str, default: int, lo: int) -> int:
    v = t.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise ConfigError(f"{source}: [tune].{key} expected an integer >= {lo}, got {v!r}.")
    return v


def _tune_table(source: str, table: object) -> dict[str, Any]:
    """The checked ``[tune]`` settings: name, method, budget, seed, workers, popsize."""
    t = _keys(f"{source}: [tune]", table, _TUNE_KEYS)
    name = t.get("name", "tuning")
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{source}: [tune].name expected a non-empty string, got {name!r}.")
    method = t.get("method", "differential_evolution")
    if method not in METHODS:
        raise ConfigError(
            f"{source}: [tune].method expected one of {list(METHODS)}, got {method!r}."
        )
    out: dict[str, Any] = {"name": name, "method": method}
    for k, default, lo in (("budget", 100, 1), ("seed", 0, 0), ("workers", 1, 1)):
        out[k] = _int_option(source, t, k, default, lo)
    popsize = t.get("popsize")
    if popsize is not None and (
        isinstance(popsize, bool) or not isinstance(popsize, int) or popsize < 5
    ):
        raise ConfigError(f"{source}: [tune].popsize expected an integer >= 5, got {popsize!r}.")
    out["popsize"] = popsize
    # options that only some methods use are refused when set for another (never ignored)
    method_only = {
        "popsize": (("differential_evolution",), popsize is not None),
        "seed": (("differential_evolution", "random"), "seed" in t),
        "workers": (("differential_evolution", "random"), out["workers"] != 1),
    }
    for key, (methods, given) in method_only.items():
        if given and method not in methods:
            raise ConfigError(
                f"{source}: [tune].{key} applies to method(s) {', '.join(map(repr, methods))} "
                f"only; method {method!r} would ignore it. Remove {key} or change the method."
            )
    return out


def _parameters(source: str, ptab: object, base: Scenario) -> list[Parameter]:
    """The ``[parameters."<path>"]`` boxes, each checked against the base controller."""
    if not isinstance(ptab, Mapping) or not ptab:
        raise ConfigError(
            f"{source}: expected a [parameters] table with at least one entry such as "
            f'[parameters."controller.lam[1]"] low = 0.1, high = 2.0; tunable fields of '
            f"{base.controller.name!r}: {fields_text(base.controller)}."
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
            resolve(base.controller, p.path)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        params.append(p)
    return params


def _cases(
    source: str, d: Mapping[str, Any], base: Scenario
) -> tuple[list[Case], DrawCases | None]:
    """The objective's cases: the ``[draws]`` of a robust tuning or the named ``[cases]``."""
    cases: list[Case] = []
    draws = None
    if "draws" in d:
        from telecrane.tuning.draws import parse_draws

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
                    set=flatten_set(c.get("set"), f"{where}.set"),
                )
            )
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return cases, draws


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
    settings = _tune_table(source, d.get("tune", {}))
    if "base" not in d:
        raise ConfigError(
            f"{source}: missing [base] (the scenario to tune on, e.g. controller = 'smc')."
        )
    base = _base_scenario(d["base"], source, Path(root) if root is not None else None)
    params = _parameters(source, d.get("parameters"), base)
    o = _keys(f"{source}: [objective]", d.get("objective", {}), _OBJ_KEYS)
    if "terms" not in o:
        raise ConfigError(
            f"{source}: [objective] needs terms = {{ metric = weight, ... }}; valid metrics: "
            f"{', '.join(METRICS)}."
        )
    cases, draws = _cases(source, d, base)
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
    return TuningSpec(problem=problem, description=desc, draws=draws, **settings)


def shipped_specs() -> list[str]:
    """Names of the example specifications in ``telecrane/scenarios/tuning``."""
    from telecrane.scenarios import shipped

    return shipped("tuning")


def load_tuning_spec(path_or_name: str | Path) -> TuningSpec:
    """Load a tuning specification from a TOML file or by a shipped example's name."""
    from telecrane.config.files import read_spec_file

    doc, label, root = read_spec_file(path_or_name, "tuning", "tuning spec", "examples")
    return parse_tuning_spec(doc, source=label, root=root)
