"""The one ``[base]`` grammar: the scenario a sweep, tuning spec or comparison starts from.

Every specification file that runs scenarios names its starting point in a ``[base]`` table,
parsed by :func:`parse_base` into a frozen :class:`BaseSpec`::

    [base]
    scenario = "paper"               # "paper" (default) | "inline" | a scenario file / name
    controller = "smc"               # \\
    alpha = 1.0                      #  | only with scenario = "paper": the arguments of
    disturbance = "wind+faults"      #  | telecrane.scenario.paper_scenario
    uncertainty = { mp = 0.5 }       # /  (relative changes of the true plant, Section 4.3)
    set = { t_end = 18.0, "wind.t_on" = 6.0, "x0.1" = 0.5 }   # dotted-path overrides

The three forms of ``scenario``:

``"paper"`` (the default)
    ``paper_scenario(controller, alpha, disturbance, uncertainty)``: the paper's Section 4.1
    scenario. ``disturbance`` defaults to the *use's* documented default (``"wind+faults"`` for
    sweeps and comparisons, ``"none"`` for tuning specs); ``controller`` and ``alpha`` to
    ``paper_scenario``'s (``"nfoc"``, the controller's own order).
``"inline"``
    The literal scenario in a ``[base.config]`` table (a ``Scenario.to_dict()``; a sweep with
    its own runner may give any table its runner reads)::

        [base]
        scenario = "inline"
        [base.config]
        t_end = 5.0
        controller = { name = "smc" }
``<path or name>``
    A scenario file (``telecrane.config.load_scenario``): a path relative to the specification
    file's folder (or absolute), or the name of a shipped scenario (``"paper_smc"``). The file
    holds the controller and the disturbances, so the preset keys are refused with it.

``set`` then overrides single values by dotted path (:mod:`telecrane.config.paths`:
``x0.1``, ``controller.rho[0][1]`` and ``controller.rho.0.1`` are one path), strictly: an
unknown path lists the valid keys, a value of another type than the one it replaces is refused
(:func:`telecrane.validation.check_like`), an integer may replace a float. Unquoted
``a.b = 1`` inside ``set = {...}`` is the same path as ``"a.b" = 1``.

A use may restrict the keys (``parse_base(..., keys=...)``): a sweep takes its controllers
from ``[controllers]``, so ``controller``/``alpha`` in a sweep's ``[base]`` are unknown keys
there. Everything else (forms, checks, messages) is shared.

Python use::

    from telecrane.config.base import parse_base

    base = parse_base(doc["base"], root=spec_file.parent, default_disturbance="none")
    scn = base.build()                       # a validated telecrane.scenario.Scenario
    d = base.resolve(controller="smc")       # its Scenario.to_dict(), set applied
    d0 = base.start(controller="smc")        # the same before set (what a sweep overrides)

Every message names the key (``base.scenario: ...``); the caller prefixes its source (the file
name). ``where`` changes the table's name in messages (default ``"base"``).
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecrane.config.paths import Part, get, parse, unknown_path_error
from telecrane.config.preset import PRESET_KEYS, check_preset
from telecrane.disturbances import DISTURBANCES
from telecrane.errors import ConfigError
from telecrane.validation import check_keys, check_like, short, type_name

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.scenario import Scenario

__all__ = [
    "BASE_KEYS",
    "INLINE",
    "PAPER",
    "BaseSpec",
    "apply_set",
    "flatten_set",
    "parse_base",
]

#: ``scenario = "paper"``: the paper's Section 4.1 scenario (``paper_scenario``).
PAPER = "paper"
#: ``scenario = "inline"``: the literal scenario in ``[base.config]``.
INLINE = "inline"
#: Every key of the ``[base]`` grammar.
BASE_KEYS: tuple[str, ...] = ("scenario", *PRESET_KEYS, "set", "config")

Override = tuple[str, Any]


@dataclasses.dataclass(frozen=True)
class BaseSpec:
    """A parsed ``[base]`` table (see the module docstring for the grammar).

    Attributes
    ----------
    scenario : str
        ``"paper"``, ``"inline"`` or the scenario file it was read from (a path resolved
        against the specification's folder, or a shipped name).
    controller : str or None
        Paper form: the controller (None: ``paper_scenario``'s default, ``"nfoc"``).
    alpha : float or None
        Paper form: the fractional order, 0 < alpha <= 1 (None: the controller's default).
    disturbance : str or None
        Paper form: one of :data:`telecrane.disturbances.DISTURBANCES` (the use's default
        applied); None for the other forms (their scenario holds the disturbances).
    uncertainty : tuple of (str, float)
        Paper form: relative changes of the true plant, e.g. ``(("mp", 0.5),)``.
    config : dict or None
        Inline form: the literal table; file form: the file's ``Scenario.to_dict()``.
    set : tuple of (path, value)
        The dotted-path overrides, in the file's order.
    where : str
        The table's name in messages.
    """

    scenario: str = PAPER
    controller: str | None = None
    alpha: float | None = None
    disturbance: str | None = "none"
    uncertainty: tuple[tuple[str, float], ...] = ()
    config: dict[str, Any] | None = None
    set: tuple[Override, ...] = ()
    where: str = dataclasses.field(default="base", compare=False, repr=False)

    @property
    def form(self) -> str:
        """``"paper"``, ``"inline"`` or ``"file"``."""
        return self.scenario if self.scenario in (PAPER, INLINE) else "file"

    def preset(self, controller: str | None = None, alpha: float | None = None) -> dict[str, Any]:
        """The keyword arguments of ``paper_scenario`` (``controller``/``alpha`` given win)."""
        kw: dict[str, Any] = {}
        ctrl = controller if controller is not None else self.controller
        a = alpha if alpha is not None else self.alpha
        if ctrl is not None:
            kw["controller"] = ctrl
        if a is not None:
            kw["alpha"] = a
        if self.disturbance is not None:
            kw["disturbance"] = self.disturbance
        if self.uncertainty:
            kw["uncertainty"] = dict(self.uncertainty)
        return kw

    def paper(self, controller: str | None = None, alpha: float | None = None) -> Scenario:
        """Paper form: the ``paper_scenario`` of :meth:`preset` (its errors name ``[base]``)."""
        from telecrane.scenario import paper_scenario

        try:
            return paper_scenario(**self.preset(controller, alpha))
        except (ConfigError, TypeError) as exc:
            raise ConfigError(f"[{self.where}]: {exc}") from None

    def start(self, controller: str | None = None, alpha: float | None = None) -> dict[str, Any]:
        """The scenario dictionary before ``set`` (a fresh copy; the paper form's to_dict)."""
        if self.form == PAPER:
            return self.paper(controller, alpha).to_dict()
        return copy.deepcopy(self.config or {})

    def resolve(
        self,
        controller: str | None = None,
        alpha: float | None = None,
        overrides: Sequence[Override] = (),
    ) -> dict[str, Any]:
        """:meth:`start` with ``set``, then ``overrides``, applied strictly (:func:`apply_set`)."""
        d = self.start(controller, alpha)
        d = apply_set(d, self.set, f"{self.where}.set")
        return apply_set(d, overrides, "overrides") if overrides else d

    def build(self, controller: str | None = None, alpha: float | None = None) -> Scenario:
        """The validated :class:`~telecrane.scenario.Scenario` of :meth:`resolve`.

        Without ``set`` the paper form returns ``paper_scenario(...)`` itself.
        """
        from telecrane.scenario import Scenario

        if self.form == PAPER and not self.set:
            return self.paper(controller, alpha)
        d = self.resolve(controller, alpha)
        try:
            return Scenario.from_dict(d)
        except ConfigError as exc:
            raise ConfigError(f"[{self.where}]: {exc}") from None
        except (TypeError, ValueError, KeyError) as exc:
            raise ConfigError(f"[{self.where}]: {type(exc).__name__}: {exc}") from None


# ------------------------------------------------------------------------------ parsing
def parse_base(
    table: Any,
    *,
    root: str | Path | None = None,
    default_disturbance: str = "none",
    keys: Sequence[str] = BASE_KEYS,
    where: str = "base",
) -> BaseSpec:
    """Check a ``[base]`` table and return its :class:`BaseSpec`.

    Parameters
    ----------
    table
        The parsed TOML table (None or absent: ``{}``, the paper's scenario).
    root
        The folder a relative scenario-file path is resolved against (the spec's folder).
    default_disturbance
        The use's disturbance when the paper form gives none.
    keys
        The keys this use accepts (a subset of :data:`BASE_KEYS`); others are unknown keys.
    where
        The table's name in messages.

    Raises
    ------
    ConfigError
        An unknown key, a scenario that is neither form, preset keys with a file or inline
        scenario, ``config`` outside the inline form, a bad preset value or a ``set`` that is
        not a table of dotted paths.
    """
    if table is None:
        table = {}
    if not isinstance(table, Mapping):
        raise ConfigError(
            f"[{where}]: expected a table, got {short(table)}. Write a [{where}] table."
        )
    check_keys(table, keys, f"[{where}]")
    scenario = table.get("scenario", PAPER)
    if not isinstance(scenario, str) or not scenario:
        raise ConfigError(
            f"{where}.scenario: expected {PAPER!r}, {INLINE!r} or a scenario file (a path or a "
            f"shipped name), got {type_name(scenario)} {short(scenario)}."
        )
    overrides = flatten_set(table.get("set", {}), f"{where}.set")
    kw = check_preset(table, "", prefix=where)  # a bad value is named as such in every form
    file = None if scenario in (PAPER, INLINE) else _scenario_path(scenario, root)
    loaded = _load(file, where) if file is not None else None
    given = [k for k in PRESET_KEYS if k in table]
    if scenario != PAPER and given:
        holder = f"[{where}.config]" if scenario == INLINE else "the scenario file"
        raise ConfigError(
            f"{where}.{given[0]}: the preset keys {given} are only used with {where}.scenario "
            f"= 'paper'; scenario = {scenario!r} excludes them ({holder} holds the controller "
            "and the disturbances). Set them there, or drop them."
        )
    config = table.get("config")
    if scenario != INLINE and config is not None:
        raise ConfigError(f"{where}.config: only used with scenario = 'inline'; remove it.")
    common: dict[str, Any] = {"set": overrides, "where": where}
    if scenario == PAPER:
        kw.setdefault("disturbance", default_disturbance)
        if kw["disturbance"] not in DISTURBANCES:  # a bad default is the caller's bug
            raise ConfigError(f"{where}.disturbance: default {kw['disturbance']!r} unknown.")
        unc = tuple(kw.pop("uncertainty", {}).items())
        return BaseSpec(scenario=PAPER, uncertainty=unc, **kw, **common)
    if scenario == INLINE:
        if not isinstance(config, Mapping):
            raise ConfigError(
                f"{where}.config: scenario = 'inline' needs the literal base configuration in a "
                f"[{where}.config] table."
            )
        loaded = copy.deepcopy(dict(config))
    return BaseSpec(scenario=file or INLINE, disturbance=None, config=loaded, **common)


def _scenario_path(name: str, root: str | Path | None) -> str:
    p = Path(name)
    if root is not None and not p.is_absolute() and (Path(root) / p).is_file():
        return str(Path(root) / p)
    return name


def _load(path: str, where: str) -> dict[str, Any]:
    from telecrane.config.files import load_scenario

    try:
        return load_scenario(path).to_dict()
    except ConfigError as exc:
        raise ConfigError(
            f"{where}.scenario: expected {PAPER!r}, {INLINE!r} or a readable scenario file; {exc}"
        ) from None


def flatten_set(table: Any, where: str) -> tuple[Override, ...]:
    """The ``(path, value)`` pairs of a ``set = {...}`` table, in order, paths checked.

    TOML turns an unquoted ``a.b = 1`` into nested tables; they are flattened back to the
    dotted path ``"a.b"``. Every path must follow :func:`telecrane.config.paths.parse`.
    """
    if table is None:
        return ()
    if not isinstance(table, Mapping):
        raise ConfigError(
            f"{where}: expected a table of dotted paths and values, got {short(table)}. "
            'Write set = { "t_end" = 5.0 }.'
        )
    flat: list[Override] = []

    def walk(node: Mapping[str, Any], prefix: str) -> None:
        for k, v in node.items():
            if isinstance(v, Mapping):
                walk(v, f"{prefix}{k}.")
            else:
                flat.append((f"{prefix}{k}", v))

    walk(table, "")
    for path, _ in flat:
        try:
            parse(path)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return tuple(flat)


def apply_set(tree: Mapping[str, Any], pairs: Sequence[Override], where: str) -> dict[str, Any]:
    """A copy of ``tree`` with the ``(path, value)`` overrides applied strictly.

    Paths of table keys only (``t_end``, ``wind.t_on``) are merged as scenario files are
    (:func:`telecrane.config.paths.merge_strict`: an unknown key lists the valid keys at its
    level, a value of another type is refused); paths with a list index (``x0.1``,
    ``controller.rho[0][1]``) replace that element, checked against the value it replaces.

    Raises
    ------
    ConfigError
        Named ``where`` and the path.
    """
    from telecrane.config.files import merge_overrides

    keyed = {p: v for p, v in pairs if not any(isinstance(x, int) for x in parse(p))}
    out = merge_overrides(tree, keyed, where)
    for path, value in pairs:
        parts = parse(path)
        if any(isinstance(x, int) for x in parts):
            out = _assign_checked(out, parts, path, value, where)
    return out


def _assign_checked(
    tree: dict[str, Any], parts: tuple[Part, ...], path: str, value: Any, where: str
) -> dict[str, Any]:
    out = copy.deepcopy(tree)
    try:
        old = get(out, parts)
    except KeyError:
        raise unknown_path_error(path, out, where) from None
    check_like(old, value, f"{where}: {path}")
    parent = get(out, parts[:-1]) if len(parts) > 1 else out
    if isinstance(old, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    parent[parts[-1]] = value  # type: ignore[index]
    return out
