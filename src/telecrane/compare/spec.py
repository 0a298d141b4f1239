"""The comparison specification: TOML in, a validated :class:`CompareSpec` out.

A comparison is a sweep with a purpose: every controller, each at its stated gains, on the same
*held-out* draws. The file uses the sweep's grammar (``[base]``, ``[params."path"]``
distributions, docs/sweeps.md) with a ``[compare]`` table instead of ``[sweep]`` and three more
keys per controller::

    [compare]
    name = "paper-uncertainty"
    draws = 64                     # draws of the uncertain quantities (each run by every entry)
    seed = 9001                    # held out: must differ from every tuning spec's seed
    design = "lhs"                 # "random" | "lhs" | "sobol"
    reference = "nfoc"             # paired differences against this entry (default: the first)
    deviations = true              # also run each draw without faults / without wind: Aw, Af
    rank_by = ["ess_q", "Aw_q"]    # metrics of the ranking (default: RANK_BY)
    tuning_specs = []              # more tuning specs whose seeds the held-out seed must avoid

    [base]                         # as in a sweep (telecrane.config.base), paper form only:
    scenario = "paper"             # every entry names its controller
    disturbance = "wind+faults"
    set = { t_end = 45.0, Ts = 0.001 }

    [controllers.smc]
    controller = "smc"
    gains = "smc_robust"           # "printed" (default) | a shipped tuned name | a TOML file
    # alpha = 1.0, use_estimator = false, set = { ... } as needed

The specification is turned into a :class:`telecrane.sweep.spec.SweepSpec` (the gains become
``controller.*`` overrides of the entry) and run by the sweep engine, so pairing, resumption and
the executors are the sweep's.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecrane.config.base import PAPER, flatten_set
from telecrane.config.files import read_spec_file
from telecrane.errors import ConfigError
from telecrane.scenarios import shipped
from telecrane.validation import check_keys, expected

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.sweep.spec import SweepSpec

__all__ = [
    "COMPARE_KEYS",
    "ENTRY_KEYS",
    "RANK_BY",
    "CompareSpec",
    "Entry",
    "load_compare_spec",
    "parse_compare_spec",
    "shipped_compare_specs",
    "shipped_tuned",
    "tuning_seeds",
]

#: Keys of the ``[compare]`` table.
COMPARE_KEYS = (
    "name",
    "draws",
    "seed",
    "design",
    "reference",
    "deviations",
    "rank_by",
    "tuning_specs",
)
#: Keys of a ``[controllers.LABEL]`` table.
ENTRY_KEYS = ("controller", "alpha", "gains", "use_estimator", "set")
_TOP_KEYS = ("description", "compare", "base", "controllers", "params")

#: Default metrics of the ranking: final errors, deviations under wind and faults, IAE, effort
#: and chattering (every one "smaller is better").
RANK_BY: tuple[str, ...] = (
    "ess_psi",
    "ess_q",
    "ess_s",
    "ess_theta",
    "Aw_psi",
    "Aw_q",
    "Aw_s",
    "Af_psi",
    "Af_q",
    "Af_s",
    "IAE_psi",
    "IAE_q",
    "IAE_s",
    "IAE_theta",
    "effort_Mh",
    "effort_Fl",
    "effort_Fe",
    "chattering_Mh",
    "chattering_Fl",
    "chattering_Fe",
)

_RUNNERS = {
    True: "telecrane.compare.runner:run_with_deviations",
    False: "telecrane.compare.runner:run_single",
}


@dataclass(frozen=True)
class Entry:
    """One controller of the comparison.

    Attributes
    ----------
    label : str
        Its name in the tables (the TOML table name).
    controller : str
        Registry name (``"nfoc"``, ``"smc"``, ``"pid-stabilised"``, ``"nfoc-robust"``, ...).
    alpha : float or None
        Fractional order: the entry's, else the gains file's (None: the default).
    gains : str
        ``"printed"`` (the paper's Table 2 / the registry defaults), a shipped tuned name
        (``telecrane/scenarios/tuned/<name>.toml``) or the path of a TOML file with a
        ``[controller]`` table (e.g. ``telecrane tune``'s ``best.toml``).
    gains_source : str
        Where the gains were read from (a path, or ``"printed"``).
    use_estimator : bool or None
        Sets ``controller.use_estimator`` (None: leave the gains' value).
    overrides : tuple of (path, value)
        The gains, ``use_estimator`` and the entry's ``set``, as sweep overrides, in order.
    """

    label: str
    controller: str
    alpha: float | None
    gains: str
    gains_source: str
    use_estimator: bool | None
    overrides: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class CompareSpec:
    """A validated comparison (see the module docstring for the TOML form).

    Attributes
    ----------
    name, description : str
        Free text.
    sweep : SweepSpec
        The runs, as a sweep specification (entries with their gains as overrides).
    entries : tuple of Entry
        The controllers, in table order.
    reference : str
        Label of the entry the paired differences are taken against.
    deviations : bool
        Whether each draw is also run without faults and without wind (Aw, Af).
    rank_by : tuple of str
        Metrics of the ranking.
    checked_seeds : dict
        ``{source: seed}`` of every tuning seed the held-out seed was checked against.
    """

    name: str
    description: str
    sweep: SweepSpec
    entries: tuple[Entry, ...]
    reference: str
    deviations: bool
    rank_by: tuple[str, ...]
    checked_seeds: dict[str, int]

    @property
    def labels(self) -> list[str]:
        """The entry labels, in order."""
        return [e.label for e in self.entries]


def _keys(table: Any, allowed: tuple[str, ...], where: str) -> dict[str, Any]:
    if not isinstance(table, Mapping):
        raise expected(where, "a table", table, "See docs/compare.md.")
    check_keys(table, allowed, where)
    return dict(table)


# ------------------------------------------------------------------------ shipped files
def _shipped(folder: str) -> dict[str, Any]:
    """The shipped TOML files of ``telecrane/scenarios/<folder>`` by name."""
    root = resources.files("telecrane.scenarios").joinpath(folder)
    return {name: root.joinpath(f"{name}.toml") for name in shipped(folder)}


def shipped_tuned() -> list[str]:
    """Names of the shipped tuned gains (``telecrane/scenarios/tuned/*.toml``)."""
    return shipped("tuned")


def shipped_compare_specs() -> list[str]:
    """Names of the shipped comparison specs (``telecrane/scenarios/compare/*.toml``)."""
    return shipped("compare")


def _seeds_of_tuning_doc(doc: Mapping[str, Any]) -> list[tuple[str, int]]:
    out = []
    draws = doc.get("draws")
    if isinstance(draws, Mapping) and isinstance(draws.get("seed", 0), int):
        out.append(("[draws].seed", int(draws.get("seed", 0))))
    tune = doc.get("tune")
    if isinstance(tune, Mapping) and isinstance(tune.get("seed", 0), int):
        out.append(("[tune].seed", int(tune.get("seed", 0))))
    return out


def tuning_seeds(extra: tuple[str | Path, ...] = ()) -> dict[str, int]:
    """Every seed of the shipped tuning specs (and of ``extra`` spec files).

    Read from the raw TOML (``[draws].seed``: the design of a robust tuning's draws;
    ``[tune].seed``: the search), so a spec whose controller is not registered still counts.
    Returns ``{"<spec> <key>": seed}``.
    """
    out: dict[str, int] = {}
    sources = [(name, p.read_text(encoding="utf-8")) for name, p in _shipped("tuning").items()]
    for path in extra:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(
                f"compare.tuning_specs: {str(path)!r} is not a file; give the path of a tuning "
                "spec TOML."
            )
        sources.append((str(p), p.read_text(encoding="utf-8")))
    for name, text in sorted(sources):
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"tuning spec {name}: not valid TOML: {exc}") from None
        for key, seed in _seeds_of_tuning_doc(doc):
            out[f"{name} {key}"] = seed
    return out


def _gains(
    entry: str, gains: Any, controller: str, root: Path | None
) -> tuple[dict, str, int | None]:
    """Read the ``[controller]`` table of a gains file; returns (table, source, draws seed)."""
    where = f"controllers.{entry}.gains"
    if not isinstance(gains, str):
        raise expected(where, "'printed', a shipped tuned name or a file path", gains)
    shipped = _shipped("tuned")
    if gains in shipped:
        text, source = shipped[gains].read_text(encoding="utf-8"), f"tuned/{gains}.toml (shipped)"
        summary = None
    else:
        p = Path(gains)
        if root is not None and not p.is_absolute() and (root / p).is_file():
            p = root / p
        if not p.is_file():
            raise ConfigError(
                f"{where}: {gains!r} is neither 'printed', a shipped tuned name "
                f"{shipped_tuned()} nor a file. Give one of those."
            )
        text, source = p.read_text(encoding="utf-8"), str(p)
        summary = p.parent / "summary.json"
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where}: {source} is not valid TOML: {exc}") from None
    table = doc.get("controller")
    if not isinstance(table, Mapping):
        raise ConfigError(f"{where}: {source} has no [controller] table (a best.toml has one).")
    name = table.get("name")
    if name != controller:
        raise ConfigError(
            f"{where}: {source} holds gains of controller {name!r}, the entry is {controller!r}. "
            "Point it at gains of the same controller."
        )
    table = {k: v for k, v in table.items() if k != "name"}
    for dotted in doc.get("unset", []) or []:
        if isinstance(dotted, str) and dotted.startswith("controller."):
            table[dotted.split(".", 1)[1]] = None
    seed = None
    if summary is not None and summary.is_file():
        try:
            seed = (json.loads(summary.read_text()).get("draws") or {}).get("seed")
        except (json.JSONDecodeError, AttributeError):
            seed = None
    return table, source, seed


def _entry(label: str, tab: Any, root: Path | None) -> tuple[Entry, dict[str, Any], int | None]:
    where = f"controllers.{label}"
    t = _keys(tab, ENTRY_KEYS, where)
    ctrl = t.get("controller")
    if not isinstance(ctrl, str):
        raise expected(f"{where}.controller", "a controller name", ctrl, 'e.g. "nfoc" or "smc".')
    alpha = t.get("alpha")
    gains = t.get("gains", "printed")
    overrides: list[tuple[str, Any]] = []
    source, seed, table = "printed", None, {}
    if gains != "printed":
        table, source, seed = _gains(label, gains, ctrl, root)
        g_alpha = table.get("alpha")
        if alpha is not None and g_alpha is not None and float(g_alpha) != float(alpha):
            raise ConfigError(
                f"{where}: alpha = {alpha} but the gains ({source}) were tuned at alpha = "
                f"{g_alpha}. Drop alpha (the gains' is used) or use gains tuned at {alpha}."
            )
        overrides += [(f"controller.{k}", v) for k, v in table.items()]
    use_est = t.get("use_estimator")
    if use_est is not None:
        if not isinstance(use_est, bool):
            raise expected(f"{where}.use_estimator", "true or false", use_est)
        overrides.append(("controller.use_estimator", use_est))
    overrides += list(flatten_set(t.get("set", {}), f"{where}.set"))
    sweep_tab: dict[str, Any] = {"controller": ctrl, "set": dict(overrides)}
    if alpha is not None:
        sweep_tab["alpha"] = alpha
    if alpha is None and gains != "printed" and table.get("alpha") is not None:
        alpha_shown = float(table["alpha"])  # the gains' order (set by their overrides)
    else:
        alpha_shown = None if alpha is None else float(alpha)
    entry = Entry(
        label=label,
        controller=ctrl,
        alpha=alpha_shown,
        gains=str(gains),
        gains_source=source,
        use_estimator=use_est,
        overrides=tuple(overrides),
    )
    return entry, sweep_tab, seed


def parse_compare_spec(
    doc: Mapping[str, Any], source: str = "<compare spec>", root: str | Path | None = None
) -> CompareSpec:
    """Validate a parsed TOML document and return the :class:`CompareSpec`.

    Raises
    ------
    ConfigError
        An unknown table or key, an invalid sweep part (distribution, path, design, draws),
        unreadable gains, an unknown reference or ranking metric, or a held-out seed equal to
        the seed of a tuning spec.
    """
    from telecrane.sweep.engine import base_configs
    from telecrane.sweep.spec import parse_spec

    d = _keys(doc, _TOP_KEYS, source)
    c = _keys(d.get("compare", {}), COMPARE_KEYS, f"{source}: [compare]")
    if "seed" not in c:
        raise ConfigError(
            f"{source}: [compare] needs a seed (the held-out draws; it must differ from every "
            "tuning spec's seed)."
        )
    deviations = c.get("deviations", True)
    if not isinstance(deviations, bool):
        raise expected(f"{source}: compare.deviations", "true or false", deviations)
    rootp = Path(root) if root is not None else None
    ctrls = d.get("controllers")
    if not isinstance(ctrls, Mapping) or not ctrls:
        raise ConfigError(
            f"{source}: expected at least one [controllers.LABEL] table with controller = ..."
        )
    entries, tabs, gain_seeds = [], {}, {}
    for label, tab in ctrls.items():
        entry, sweep_tab, seed = _entry(label, tab, rootp)
        entries.append(entry)
        tabs[label] = sweep_tab
        if seed is not None:
            gain_seeds[f"{entry.gains_source} (its tuning's [draws].seed)"] = int(seed)
    sweep_doc = {
        "sweep": {
            "name": c.get("name", "compare"),
            "draws": c.get("draws"),
            "seed": c["seed"],
            "design": c.get("design", "lhs"),
            "runner": _RUNNERS[deviations],
        },
        "base": d.get("base", {}),
        "controllers": tabs,
        "params": d.get("params", {}),
    }
    base = d.get("base", {})
    if isinstance(base, Mapping) and base.get("scenario", PAPER) != PAPER:
        raise ConfigError(
            f"{source}: base.scenario: a comparison runs every entry's controller (with its "
            f"gains) on the paper's scenario, so base.scenario must be 'paper', got "
            f"{base.get('scenario')!r}. Put fixed changes of the scenario in base.set."
        )
    try:
        sweep = parse_spec(sweep_doc, root=rootp)
        if deviations and sweep.disturbance != "wind+faults":
            raise ConfigError(
                "compare.deviations = true needs base.disturbance = 'wind+faults' (Aw and Af "
                "compare the run with the same draw without faults and without wind); set "
                "deviations = false otherwise."
            )
        base_configs(sweep)  # every path checked now, before anything runs
    except ConfigError as exc:
        raise ConfigError(f"{source}: {str(exc).replace('sweep.', 'compare.')}") from None
    labels = [e.label for e in entries]
    reference = c.get("reference", labels[0])
    if reference not in labels:
        raise ConfigError(
            f"{source}: compare.reference = {reference!r} is not a controller label; valid: "
            f"{labels}."
        )
    rank_by = _rank_by(c, deviations, source)
    seeds = _held_out(c, sweep.seed, rootp, gain_seeds, source)
    desc = d.get("description")
    return CompareSpec(
        name=str(c.get("name", "compare")),
        description=str(desc),
        sweep=sweep,
        entries=tuple(entries),
        reference=reference,
        deviations=deviations,
        rank_by=tuple(rank_by),
        checked_seeds=seeds,
    )


def _rank_by(c: Mapping[str, Any], deviations: bool, source: str) -> list[str]:
    """The ranking metrics of ``[compare]``, checked against the metrics the runs return."""
    from telecrane.sweep.spec import run_case_metrics

    default = [m for m in RANK_BY if deviations or m[:3] not in ("Aw_", "Af_")]
    rank_by = c.get("rank_by", default)
    valid = [*run_case_metrics(), *(f"{a}_{o}" for a in ("Aw", "Af") for o in _OUTPUTS)]
    if not isinstance(rank_by, list) or not rank_by or not all(isinstance(m, str) for m in rank_by):
        raise expected(
            f"{source}: compare.rank_by", "a non-empty list of metric names", rank_by, ""
        )
    bad = [m for m in rank_by if m not in valid or (m[:3] in ("Aw_", "Af_") and not deviations)]
    if bad:
        raise ConfigError(
            f"{source}: compare.rank_by: {bad} are not metrics of this comparison (Aw_/Af_ need "
            f"deviations = true); valid: {', '.join(valid)}."
        )
    return rank_by


def _held_out(
    c: Mapping[str, Any], seed: int, rootp: Path | None, gain_seeds: dict[str, int], source: str
) -> dict[str, int]:
    """Every tuning seed; a ConfigError if the comparison's seed is one of them."""
    extra = c.get("tuning_specs", [])
    if not isinstance(extra, list):
        raise expected(f"{source}: compare.tuning_specs", "a list of file paths", extra)
    extra_paths = tuple(
        str(rootp / p) if rootp is not None and (rootp / p).is_file() else p for p in extra
    )
    seeds = {**tuning_seeds(extra_paths), **gain_seeds}
    clash = [k for k, v in seeds.items() if v == seed]
    if clash:
        raise ConfigError(
            f"{source}: compare.seed = {seed} is also the seed of {clash}; the comparison "
            "must run on held-out draws the tuning never saw. Choose another compare.seed."
        )
    return seeds


_OUTPUTS = ("psi", "q", "s", "theta")


def load_compare_spec(path_or_name: str | Path) -> CompareSpec:
    """Read a comparison spec from a TOML file or by a shipped name (``paper_uncertainty``)."""
    doc, label, root = read_spec_file(path_or_name, "compare", "compare spec", "specs")
    return parse_compare_spec(doc, source=label, root=root)
