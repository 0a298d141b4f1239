"""Scenario files: TOML <-> :class:`telecrane.scenario.Scenario`, with strict validation.

A scenario file describes one simulation run. Two layouts are accepted:

*Preset file* (what a person writes). A ``[preset]`` table names the arguments of
:func:`telecrane.scenario.paper_scenario` (the Section 4.1 scenario of the paper); every other
key overrides one field of the resolved scenario, in the layout of ``Scenario.to_dict()``::

    # my_run.toml
    description = "NFOC at alpha = 0.9 with a heavier payload"
    t_end = 30.0

    [preset]
    controller = "nfoc"          # nfoc | nfoc-robust | foc | smc | pid | pid-stabilised
    alpha = 0.9                  # 0 < alpha <= 1
    disturbance = "wind+faults"  # none | wind | wind+faults
    uncertainty = { mp = 0.5 }   # relative parameter changes of the true plant

    [controller]                 # fields of the controller's configuration
    use_estimator = false

*Resolved file* (what :func:`dump_scenario` writes). No ``[preset]``; the whole file is the
``Scenario.to_dict()`` mapping, passed to ``Scenario.from_dict``. TOML has no null, so fields
whose value is ``None`` are listed by dotted path in a top-level ``unset = [...]`` array.

Validation (every problem is a :class:`telecrane.errors.ConfigError` naming the file and the
dotted key):

* unknown keys, at any depth, are errors listing the valid keys at that level;
* a value whose type differs from the resolved scenario's (a string where a number belongs, a
  table where a list belongs, ...) is an error stating both types;
* preset choices (controller, alpha, disturbance) are checked here with the valid choices in
  the message; ranges of every other field are checked by the dataclasses' ``__post_init__``
  (always on), whose messages are passed on prefixed with the file name.

Files shipped with the package live in :mod:`telecrane.scenarios`; ``load_scenario("paper")``
loads ``scenarios/paper.toml``. :func:`shipped_scenarios` lists them.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecrane.config.paths import merge_strict, nest, parse
from telecrane.config.preset import PRESET_KEYS, check_preset
from telecrane.disturbances import DISTURBANCES
from telecrane.errors import ConfigError
from telecrane.validation import plain, type_name

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.scenario import Scenario

__all__ = [
    "DISTURBANCES",
    "PRESET_KEYS",
    "dump_scenario",
    "dumps_toml",
    "load_scenario",
    "merge_overrides",
    "read_spec_file",
    "scenario_from_mapping",
    "shipped_scenarios",
]

#: Top-level keys that belong to the file, not to the Scenario.
FILE_KEYS: tuple[str, ...] = ("format", "description", "preset", "unset")
#: Fields a file without ``[preset]`` must give (or list in ``unset``): what defines the case.
RESOLVED_REQUIRED: tuple[str, ...] = ("name", "controller", "wind", "faults")
#: The file-format version written by :func:`dump_scenario`.
FORMAT_VERSION = 1


# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------
def shipped_scenarios() -> list[str]:
    """Return the names of the scenario files shipped in :mod:`telecrane.scenarios`."""
    from telecrane.scenarios import shipped

    return shipped()


def _resolve_path(path_or_name: str | Path) -> tuple[str, str]:
    """Return ``(label, text)`` of a scenario file given as a path or a shipped name."""
    p = Path(path_or_name)
    name = str(path_or_name)
    names = shipped_scenarios()
    is_path = isinstance(path_or_name, Path) or p.suffix == ".toml" or len(p.parts) > 1
    if is_path or (name not in names and (p.is_file() or p.is_dir())):
        if p.is_dir():
            raise ConfigError(
                f"scenario file {str(p)!r} is a folder, not a file; give the path of a .toml "
                "file inside it (e.g. the scenario.toml of a result folder)"
            )
        if not p.is_file():
            raise ConfigError(
                f"scenario file {str(p)!r} does not exist; give the path of a .toml file or the "
                f"name of a shipped scenario: {names}"
            )
        return str(p), read_text_file(p, "scenario file")
    if name not in names:
        raise ConfigError(
            f"unknown scenario {name!r}: expected a path to a .toml file or one of the shipped "
            f"scenarios {names}"
        )
    res = resources.files("telecrane.scenarios").joinpath(f"{name}.toml")
    return f"{name} (shipped: scenarios/{name}.toml)", res.read_text(encoding="utf-8")


def read_text_file(path: str | Path, what: str = "file") -> str:
    """Read a UTF-8 text file (a leading byte-order mark is accepted and dropped).

    Raises
    ------
    ConfigError
        The file is not UTF-8 text (e.g. Latin-1): the message names the file, the line and
        column of the first bad byte, and the fix. OS errors (permission, a folder) propagate
        as :class:`OSError` carrying the file name.
    """
    p = Path(path)
    data = p.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        start = exc.start + (3 if data.startswith(b"\xef\xbb\xbf") else 0)
        before = data[:start]
        line = before.count(b"\n") + 1
        col = start - (before.rfind(b"\n") + 1) + 1
        raise ConfigError(
            f"{what} {str(p)!r}: not UTF-8 text (byte 0x{data[start]:02x} at line {line}, "
            f"column {col}); save the file as UTF-8 (e.g. from Latin-1: iconv -f latin1 -t utf-8)"
        ) from None


def read_spec_file(
    path_or_name: str | Path, folder: str, what: str, listing: str
) -> tuple[dict[str, Any], str, Path | None]:
    """Read a TOML specification from a file, or a shipped one by name.

    Parameters
    ----------
    path_or_name
        A ``.toml`` path, or the stem of a file in ``telecrane/scenarios/<folder>``.
    folder
        The shipped subfolder (``"tuning"``, ``"compare"``).
    what
        What the file is, for messages (``"tuning spec"``).
    listing
        What the shipped files are called in the message (``"examples"``, ``"specs"``).

    Returns
    -------
    (doc, label, root)
        The parsed TOML, the name messages use (the path, or ``"<name> (shipped)"``) and the
        folder relative paths inside it resolve against (None for a shipped file).
    """
    from telecrane.scenarios import shipped

    p = Path(path_or_name)
    if p.is_dir():
        raise ConfigError(
            f"{what} {str(p)!r} is a folder, not a file; give the path of a .toml file."
        )
    names = shipped(folder)
    if p.is_file():
        label, text, root = str(p), read_text_file(p, what), p.parent
    elif str(path_or_name) in names:
        res = resources.files("telecrane.scenarios").joinpath(folder, f"{path_or_name}.toml")
        label, text, root = f"{path_or_name} (shipped)", res.read_text(encoding="utf-8"), None
    else:
        raise ConfigError(
            f"{what} {str(path_or_name)!r} does not exist; give the path of a .toml file or "
            f"one of the shipped {listing} {names}."
        )
    try:
        return tomllib.loads(text), label, root
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: not valid TOML: {exc}") from None


def load_scenario(path_or_name: str | Path) -> Scenario:
    """Load a scenario from a TOML file or by the name of a shipped scenario.

    Parameters
    ----------
    path_or_name : str or pathlib.Path
        A path to a ``.toml`` file, or the name of a file in :mod:`telecrane.scenarios`
        (e.g. ``"paper"``; see :func:`shipped_scenarios`).

    Returns
    -------
    telecrane.scenario.Scenario
        The fully resolved, validated scenario.

    Raises
    ------
    telecrane.errors.ConfigError
        If the file is missing, is not valid TOML, or holds an unknown key, a value of the wrong
        type or out of range; the message names the file and the dotted key.
    """
    label, text = _resolve_path(path_or_name)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: not valid TOML: {exc}") from None
    return scenario_from_mapping(doc, source=label)


def scenario_from_mapping(doc: Mapping[str, Any], source: str = "<mapping>") -> Scenario:
    """Build a :class:`~telecrane.scenario.Scenario` from a parsed scenario file.

    ``doc`` has the layout described in the module docstring (preset or resolved). ``source``
    labels error messages (usually the file name).
    """
    from telecrane.scenario import Scenario, paper_scenario

    if not isinstance(doc, Mapping):
        raise ConfigError(f"{source}: expected a table at the top level, got {type(doc).__name__}")
    doc = dict(doc)
    fmt = doc.pop("format", FORMAT_VERSION)
    if fmt != FORMAT_VERSION or isinstance(fmt, bool):
        raise ConfigError(
            f"{source}: key 'format' must be {FORMAT_VERSION} (the only scenario-file format), "
            f"got {fmt!r}"
        )
    desc = doc.pop("description", "")
    if not isinstance(desc, str):
        raise ConfigError(f"{source}: key 'description' must be a string, got {type_name(desc)}")
    unset = doc.pop("unset", [])
    if not isinstance(unset, list) or not all(isinstance(u, str) for u in unset):
        raise ConfigError(
            f"{source}: key 'unset' must be a list of dotted key names (strings), got {unset!r}"
        )
    preset = doc.pop("preset", None)

    if preset is not None:
        kwargs = _validate_preset(preset, source)
        try:
            base = paper_scenario(**kwargs).to_dict()
        except ConfigError as exc:
            raise ConfigError(f"{source}: [preset]: {exc}") from None
        _check_preset_contradictions(preset, base, doc, source)
        merged = merge_strict(base, doc, source, extra_keys=FILE_KEYS)
    else:
        merged = doc
    for dotted in unset:
        _apply_unset(merged, dotted, source)
    try:
        scn = Scenario.from_dict(merged)
        if preset is None:
            _check_complete(doc, unset, source)
        return scn
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None
    except (ValueError, TypeError, KeyError) as exc:
        # Validation errors of the parameter dataclasses (ModelError, plain ValueError) are
        # passed on with the file name; they name the field themselves.
        raise ConfigError(f"{source}: {type(exc).__name__}: {exc}") from None


def _check_complete(doc: Mapping[str, Any], unset: list[str], source: str) -> None:
    """A file without ``[preset]`` is a *resolved* scenario: it must say what it runs.

    An empty or comment-only file, or a ``[controller]`` table alone, would otherwise run as
    "paper" without the paper's wind and faults (silently). Such a file must give the fields
    that define the case, :data:`RESOLVED_REQUIRED` (``wind``/``faults`` may be listed in
    ``unset``, as :func:`dump_scenario` does); the other fields take the defaults of
    :class:`~telecrane.scenario.Scenario`. Otherwise it is refused, naming what is missing
    and the two ways to fix it.
    """
    given = set(doc) | {u.split(".")[0] for u in unset}
    missing = [k for k in RESOLVED_REQUIRED if k not in given]
    if not missing:
        return
    if not doc:
        head = "the file sets nothing (it is empty or holds only comments/format/description)"
    else:
        head = (
            f"a file without a [preset] table is a resolved scenario and must give {missing} "
            "(wind/faults may be listed in unset = [...])"
        )
    raise ConfigError(
        f"{source}: {head}. Add a [preset] table to start from the paper's Section 4.1 "
        '(e.g. [preset] controller = "nfoc", disturbance = "wind+faults"; the other fields '
        "are then the paper's), or write a complete file with telecrane.config.dump_scenario"
    )


def _validate_preset(preset: Any, source: str) -> dict[str, Any]:
    if not isinstance(preset, Mapping):
        raise ConfigError(f"{source}: 'preset' must be a table, got {type_name(preset)}")
    unknown = sorted(set(preset) - set(PRESET_KEYS))
    if unknown:
        raise ConfigError(
            f"{source}: unknown key(s) {unknown} in [preset]; valid keys are {list(PRESET_KEYS)}"
        )
    return check_preset(preset, source)


def _check_preset_contradictions(
    preset: Mapping[str, Any], base: Mapping[str, Any], doc: Mapping[str, Any], source: str
) -> None:
    """Refuse override tables that contradict the preset they override.

    The other tables override *fields* of the preset's scenario; they must not switch the
    controller (``[controller].name``) or switch a disturbance on that the preset leaves off
    (a ``[wind]`` or ``[faults]`` table under ``preset.disturbance = "none"``), since the run
    would keep the preset's name (e.g. ``nfoc-a0.9-none``) while running something else.
    """
    given = "preset.controller" if "controller" in preset else "preset.controller (default)"
    ctl = doc.get("controller")
    base_ctl = base["controller"]["name"] if isinstance(base.get("controller"), Mapping) else None
    if isinstance(ctl, Mapping) and "name" in ctl and ctl["name"] != base_ctl:
        n = ctl["name"]
        raise ConfigError(
            f"{source}: [controller].name = {n!r} contradicts {given} = {base_ctl!r}: the "
            "[controller] table overrides fields of the preset's controller and cannot switch "
            f"controllers; set preset.controller = {_string(str(n))} (or drop [controller].name)"
        )
    dist = preset.get("disturbance", "none")
    dgiven = "preset.disturbance" if "disturbance" in preset else "preset.disturbance (default)"
    need = {"wind": '"wind" or "wind+faults"', "faults": '"wind+faults"'}
    for key in ("wind", "faults"):
        if key in doc and base.get(key) is None:
            raise ConfigError(
                f"{source}: a [{key}] table with {dgiven} = {dist!r} would switch the {key} on "
                f"while the run keeps the name {base.get('name')!r}; set preset.disturbance = "
                f"{need[key]} to run with the {key} (its fields can then be overridden in "
                f"[{key}]), or drop the [{key}] table"
            )


def merge_overrides(
    base: Mapping[str, Any], overrides: Mapping[str, Any], source: str = "overrides"
) -> dict:
    """Return a copy of ``base`` (a ``Scenario.to_dict()``) with dotted-key overrides applied.

    ``overrides`` maps dotted paths to values, e.g. ``{"controller.use_model": False,
    "Ts": 2e-3}``. The same strict rules as for files apply: an unknown key is an error listing
    the valid keys, a value of another type is an error stating both types.
    """
    return merge_strict(dict(base), nest(overrides, source), source, extra_keys=FILE_KEYS)


def _apply_unset(d: dict, dotted: str, source: str) -> None:
    """Set the value at the dotted key path ``dotted`` of ``d`` to None (a TOML null)."""
    try:
        parts = [str(p) for p in parse(dotted)]
    except ConfigError as exc:
        raise ConfigError(f"{source}: 'unset' entry {dotted!r}: {exc}") from None
    cur: Any = d
    for i, p in enumerate(parts[:-1]):
        nxt = cur.get(p) if isinstance(cur, dict) else None
        if not isinstance(nxt, dict):
            raise ConfigError(
                f"{source}: 'unset' entry {dotted!r}: {'.'.join(parts[: i + 1])!r} is not a table"
            )
        cur = nxt
    cur[parts[-1]] = None


# --------------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------------
def dump_scenario(scn: Scenario, path: str | Path, description: str = "") -> Path:
    """Write the fully resolved scenario to a TOML file that :func:`load_scenario` reads back.

    The file is the ``Scenario.to_dict()`` mapping (resolved layout, no preset); ``None`` values
    are listed in ``unset``. Loading it gives a scenario equal to ``scn``.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    d = scn.to_dict()
    unset: list[str] = []
    clean = _strip_none(d, "", unset)
    doc: dict[str, Any] = {"format": FORMAT_VERSION}
    if description:
        doc["description"] = description
    if unset:
        doc["unset"] = unset
    doc.update(clean)
    p = Path(path)
    header = (
        "# telecrane scenario (resolved; written by telecrane.config.dump_scenario)\n"
        "# Load it with telecrane.config.load_scenario(path) or `telecrane simulate FILE`.\n"
    )
    p.write_text(header + dumps_toml(doc), encoding="utf-8")
    return p


def _strip_none(d: Mapping, path: str, unset: list[str]) -> dict:
    out = {}
    for k, v in d.items():
        if v is None:
            unset.append(f"{path}{k}")
        elif isinstance(v, Mapping):
            out[k] = _strip_none(v, f"{path}{k}.", unset)
        else:
            out[k] = v
    return out


def dumps_toml(doc: Mapping[str, Any]) -> str:
    """Serialise a mapping of plain values (str, bool, int, float, lists, tables) to TOML.

    A small writer for the subset scenario files use, so that writing TOML needs no extra
    dependency (``tomllib`` reads it; ``tomli_w`` is not required). Scalars and arrays of a
    table come first, sub-tables follow as ``[a.b]`` sections; floats are written with
    ``repr`` (shortest round-trip form), so a file read back gives bit-identical numbers.
    """
    lines: list[str] = []
    _emit_table(doc, [], lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def _emit_table(d: Mapping, prefix: list[str], lines: list[str]) -> None:
    scalars = [(k, v) for k, v in d.items() if not isinstance(v, Mapping)]
    tables = [(k, v) for k, v in d.items() if isinstance(v, Mapping)]
    if prefix and (scalars or not tables):
        lines.append("")
        lines.append("[" + ".".join(_key(p) for p in prefix) + "]")
    for k, v in scalars:
        where = ".".join([*prefix, k])
        lines.append(f"{_key(k)} = {_value(v, where)}")
    for k, v in tables:
        _emit_table(v, [*prefix, k], lines)


def _key(k: str) -> str:
    if not isinstance(k, str):
        raise ConfigError(f"TOML keys must be strings, got {k!r}")
    if k and all(c.isalnum() or c in "-_" for c in k) and k.isascii():
        return k
    return _string(k)


def _string(s: str) -> str:
    esc = (
        s.replace("\\", "\\\\")
        .replace('"', '\\"')
        .replace("\n", "\\n")
        .replace("\t", "\\t")
        .replace("\r", "\\r")
    )
    return f'"{esc}"'


def _value(v: Any, where: str) -> str:
    v = plain(v)  # NumPy scalars and arrays to Python values
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list | tuple):
        if any(isinstance(x, Mapping) for x in v):
            return "[" + ", ".join(_inline_table(x, where) for x in v) + "]"
        return "[" + ", ".join(_value(x, where) for x in v) + "]"
    if v is None:
        raise ConfigError(f"cannot write None at {where!r} to TOML; list it in 'unset'")
    raise ConfigError(f"cannot write a {type(v).__name__} at {where!r} to TOML")


def _inline_table(d: Any, where: str) -> str:
    if not isinstance(d, Mapping):
        return _value(d, where)
    return "{ " + ", ".join(f"{_key(k)} = {_value(x, where)}" for k, x in d.items()) + " }"
