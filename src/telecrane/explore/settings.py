"""The explorer's setting: what the controls hold, its URL form and the scenarios it means.

A *setting* is a flat ``dict`` from a key to a value. Two groups of keys exist:

* per side (``a.`` for controller A, ``b.`` for controller B): ``controller`` (a registry name),
  ``alpha`` (used by the fractional-order laws only) and the controller's *main gains*
  (:data:`MAIN_GAINS`, e.g. ``a.lam``, ``a.eta`` for NFOC; tuples of floats);
* shared by both sides (:data:`SHARED`): wind, faults, payload and stiffness mismatch, ``Ts``,
  sensor noise, seed and horizon, each with its unit, default and range.

The defaults are the paper's Section 4.1 case with wind and faults: :func:`scenario_for` of the
default setting equals ``paper_scenario(controller, alpha, "wind+faults")`` field by field (a
test checks it). The URL carries the keys whose value differs from the default
(:func:`to_query`, :func:`parse_query`); a bad URL value is reported and replaced by the
default, never a failure of the page.

Mapping of the controls to the scenario (:func:`scenario_for`):

* ``wind.qw = 0`` means no wind (``Scenario.wind = None``), else ``WindPulse(qw, t_on, t_off)``
  with the other Table 1 coefficients;
* fault sizes are given in units of 1e-5 (Table 1: 1.5, 1.2, 1.4); all three zero means no
  faults; the luffing fault lasts 5 s after its onset, as in the paper (25 s to 30 s);
* payload and stiffness mismatch are relative changes in % of the true plant
  (``Scenario.uncertainty``), the controller keeping the nominal model;
* ``noise.angle`` [mrad] is the standard deviation on phi, psi, theta; ``noise.length`` [mm] on
  q and s (rates are not perturbed).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlencode

from telecrane.errors import ConfigError

__all__ = [
    "MAIN_GAINS",
    "SHARED",
    "SIDES",
    "Control",
    "default_setting",
    "format_gains",
    "parse_gains",
    "parse_query",
    "scenario_for",
    "side_keys",
    "to_query",
    "update_value",
]

#: The two sides of the page.
SIDES: tuple[str, ...] = ("a", "b")
#: Default controller of each side.
DEFAULT_CONTROLLERS: dict[str, str] = {"a": "nfoc", "b": "smc"}
#: The gains each controller shows (fields of its config dataclass, Table 2 defaults).
MAIN_GAINS: dict[str, tuple[str, ...]] = {
    "nfoc": ("lam", "eta"),
    "nfoc-robust": ("eta", "observer_bandwidth"),
    "foc": ("lam", "eta"),
    "smc": ("lam", "K"),
    "pid": ("Kp", "Kd"),
    "pid-stabilised": ("q_ea", "r"),
}
#: Choices of the controller period [ms] (each divides every horizon offered).
TS_CHOICES_MS: tuple[float, ...] = (0.5, 1.0, 2.0, 5.0)
#: The stiffnesses that ``unc.k*`` change (rope, luffing cylinder, telescopic cylinder).
STIFFNESSES: tuple[str, ...] = ("kp", "kl", "ke")


@dataclass(frozen=True)
class Control:
    """One shared control: a number with a unit, a default and a range (a slider)."""

    key: str
    """Key in the setting and in the URL."""
    label: str
    """Text beside the control."""
    unit: str
    """Unit of the value as shown (not necessarily SI: the mapping is in :func:`scenario_for`)."""
    default: float
    """Default value (the paper's)."""
    lo: float
    """Smallest value offered."""
    hi: float
    """Largest value offered."""
    step: float
    """Slider step."""
    integer: bool = False
    """True for an integer value (the seed)."""


#: The shared controls, in the order of the page.
SHARED: tuple[Control, ...] = (
    Control("wind.qw", "wind intensity q_w (0 = off)", "N/m^2", 250.0, 0.0, 1500.0, 10.0),
    Control("wind.t_on", "wind from", "s", 20.0, 0.0, 60.0, 0.5),
    Control("wind.t_off", "wind until", "s", 25.0, 0.0, 60.0, 0.5),
    Control("faults.d1", "fault size Delta1 (drum)", "1e-5", 1.5, 0.0, 20.0, 0.1),
    Control("faults.d2", "fault size Delta2 (luff)", "1e-5", 1.2, 0.0, 20.0, 0.1),
    Control("faults.d3", "fault size Delta3 (extension)", "1e-5", 1.4, 0.0, 20.0, 0.1),
    Control("faults.t1", "fault 1 onset", "s", 30.0, 0.0, 60.0, 0.5),
    Control("faults.t2", "fault 2 onset (lasts 5 s)", "s", 25.0, 0.0, 60.0, 0.5),
    Control("faults.t3", "fault 3 onset", "s", 32.0, 0.0, 60.0, 0.5),
    Control("unc.mp", "payload mass change", "%", 0.0, -50.0, 300.0, 5.0),
    Control("unc.kp", "rope stiffness kp change", "%", 0.0, -10.0, 10.0, 0.5),
    Control("unc.kl", "luffing stiffness kl change", "%", 0.0, -10.0, 10.0, 0.5),
    Control("unc.ke", "extension stiffness ke change", "%", 0.0, -10.0, 10.0, 0.5),
    Control("noise.angle", "sensor noise on angles (std)", "mrad", 0.0, 0.0, 5.0, 0.1),
    Control("noise.length", "sensor noise on lengths (std)", "mm", 0.0, 0.0, 20.0, 0.5),
    Control("seed", "noise seed", "-", 0.0, 0.0, 10_000.0, 1.0, integer=True),
    Control("t_end", "horizon", "s", 45.0, 5.0, 60.0, 5.0),
)
_SHARED_BY_KEY: dict[str, Control] = {c.key: c for c in SHARED}
#: Key of the controller period [ms] (a choice, not a slider).
TS_KEY = "Ts_ms"


def _config_defaults(controller: str) -> Any:
    from telecrane.controllers import make_config

    return make_config(controller)


def side_keys(setting: Mapping[str, Any], side: str) -> tuple[str, ...]:
    """The keys of one side for the controller it holds: controller, alpha, main gains."""
    ctrl = setting[f"{side}.controller"]
    return (f"{side}.controller", f"{side}.alpha", *(f"{side}.{g}" for g in MAIN_GAINS[ctrl]))


def _side_defaults(side: str, controller: str) -> dict[str, Any]:
    cfg = _config_defaults(controller)
    out: dict[str, Any] = {
        f"{side}.controller": controller,
        f"{side}.alpha": float(getattr(cfg, "alpha", 0.9)),
    }
    for g in MAIN_GAINS[controller]:
        out[f"{side}.{g}"] = tuple(float(v) for v in getattr(cfg, g))
    return out


def default_setting() -> dict[str, Any]:
    """The paper's case (Section 4.1, wind and faults): NFOC (alpha 0.9) beside SMC."""
    out: dict[str, Any] = {}
    for side in SIDES:
        out.update(_side_defaults(side, DEFAULT_CONTROLLERS[side]))
    for c in SHARED:
        out[c.key] = int(c.default) if c.integer else float(c.default)
    out[TS_KEY] = 1.0
    return out


# ------------------------------------------------------------------------ values and text
def format_gains(values: tuple[float, ...]) -> str:
    """``(1.5, 0.25, 2.0)`` -> ``"1.5, 0.25, 2.0"`` (shortest round-trip repr of each)."""
    return ", ".join(repr(float(v)) for v in values)


def parse_gains(key: str, text: str) -> tuple[float, ...]:
    """``"1.5, 0.25, 2.0"`` -> a tuple of finite floats; a bad entry is a ConfigError."""
    parts = [p.strip() for p in str(text).replace(";", ",").split(",") if p.strip()]
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        raise ConfigError(
            f"{key}: expected numbers separated by commas (e.g. 0.9, 0.35, 0.6), got {text!r}."
        ) from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise ConfigError(
            f"{key}: expected finite numbers separated by commas (e.g. 0.9, 0.35, 0.6), got "
            f"{text!r}."
        )
    return vals


def _number(key: str, raw: Any, control: Control | None) -> float | int:
    try:
        v = float(raw)
    except (TypeError, ValueError):
        raise ConfigError(f"{key}: expected a number, got {raw!r}.") from None
    if not math.isfinite(v):
        raise ConfigError(f"{key}: expected a finite number, got {raw!r}.")
    if control is not None:
        if not control.lo <= v <= control.hi:
            raise ConfigError(
                f"{key}: expected {control.lo:g} <= value <= {control.hi:g} {control.unit}, "
                f"got {raw!r}."
            )
        if control.integer:
            if v != int(v):
                raise ConfigError(f"{key}: expected an integer, got {raw!r}.")
            return int(v)
    return v


def update_value(setting: dict[str, Any], key: str, raw: Any) -> None:
    """Set ``setting[key]`` from a control's or the URL's raw value (checked; in place).

    Choosing another controller for a side resets that side's gains to the new controller's
    Table 2 values (the gains of two controllers are different quantities).

    Parameters
    ----------
    setting : dict
        The setting to change (left unchanged when the value is refused).
    key : str
        ``a.controller``, ``a.alpha``, ``a.<gain>`` (B likewise), a key of :data:`SHARED` or
        ``Ts_ms``.
    raw : str, float, int or tuple
        The value as a widget or the URL gives it (text is parsed).

    Raises
    ------
    telecrane.errors.ConfigError
        One line naming the key, what was expected and what came.
    """
    from telecrane.controllers import CONTROLLERS

    side, _, name = key.partition(".")
    if side in SIDES and name == "controller":
        if raw not in CONTROLLERS:
            raise ConfigError(f"{key}: expected one of {', '.join(CONTROLLERS)}, got {raw!r}.")
        if raw != setting.get(key):
            alpha = setting.get(f"{side}.alpha")
            for k in [k for k in setting if k.startswith(f"{side}.")]:
                del setting[k]
            setting.update(_side_defaults(side, raw))
            if alpha is not None:
                setting[f"{side}.alpha"] = alpha
        return
    if side in SIDES and name == "alpha":
        v = _number(key, raw, None)
        if not 0.0 < v <= 1.0:
            raise ConfigError(f"{key}: expected 0 < alpha <= 1 (the paper: 0.9), got {raw!r}.")
        setting[key] = v
        return
    if side in SIDES:
        ctrl = setting[f"{side}.controller"]
        if name not in MAIN_GAINS[ctrl]:
            raise ConfigError(
                f"{key}: {ctrl} has no gain {name!r} here; its gains are "
                f"{', '.join(MAIN_GAINS[ctrl])}."
            )
        setting[key] = raw if isinstance(raw, tuple) else parse_gains(key, raw)
        return
    if key == TS_KEY:
        v = _number(key, raw, None)
        if v not in TS_CHOICES_MS:
            raise ConfigError(
                f"{key}: expected one of {', '.join(f'{c:g}' for c in TS_CHOICES_MS)} ms, "
                f"got {raw!r}."
            )
        setting[key] = v
        return
    control = _SHARED_BY_KEY.get(key)
    if control is None:
        valid = ["a.controller", "a.alpha", "a.<gain>", "b.<...>", *_SHARED_BY_KEY, TS_KEY]
        raise ConfigError(f"unknown setting {key!r}; valid keys: {', '.join(valid)}.")
    setting[key] = _number(key, raw, control)


# ------------------------------------------------------------------------------- URL
def _text(key: str, value: Any) -> str:
    if isinstance(value, tuple):
        return ",".join(repr(float(v)) for v in value)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def to_query(setting: Mapping[str, Any]) -> str:
    """The URL query string of a setting: the keys whose value differs from the default.

    A side's gains are compared with the Table 2 values of the controller it holds (what
    :func:`parse_query` starts from after reading the controller, which comes first).
    """
    base = default_setting()
    items: list[tuple[str, str]] = []
    for side in SIDES:
        ctrl = setting[f"{side}.controller"]
        side_base = {**_side_defaults(side, ctrl), f"{side}.alpha": base[f"{side}.alpha"]}
        for k in side_keys(setting, side):
            if setting[k] != side_base[k] or (k.endswith(".controller") and ctrl != base[k]):
                items.append((k, _text(k, setting[k])))
    for k in (*_SHARED_BY_KEY, TS_KEY):
        if setting[k] != base[k]:
            items.append((k, _text(k, setting[k])))
    return urlencode(items, safe=",")


def parse_query(args: Mapping[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """A setting from URL arguments; controllers are applied before the other keys.

    Parameters
    ----------
    args : mapping
        ``{key: value}`` with values str, bytes or lists of them (the last one counts), as
        Bokeh's ``session_context.request.arguments`` holds them.

    Returns
    -------
    setting : dict
        The default setting with every accepted argument applied.
    errors : list of str
        One message per refused argument (which keeps its default).
    """
    setting = default_setting()
    errors: list[str] = []

    def one(v: Any) -> str:
        if isinstance(v, list | tuple):
            v = v[-1] if v else ""
        return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)

    flat = {str(k): one(v) for k, v in args.items()}
    ordered = sorted(flat, key=lambda k: (not k.endswith(".controller"), k))
    for k in ordered:
        try:
            update_value(setting, k, flat[k])
        except ConfigError as exc:
            errors.append(f"URL: {exc} (the default is used)")
    return setting, errors


# -------------------------------------------------------------------------- scenario
def _wind(setting: Mapping[str, Any]) -> Any:
    from telecrane.disturbances import WindPulse

    if setting["wind.qw"] == 0:
        return None
    return WindPulse(
        qw=float(setting["wind.qw"]),
        t_on=float(setting["wind.t_on"]),
        t_off=float(setting["wind.t_off"]),
    )


def _faults(setting: Mapping[str, Any]) -> Any:
    from telecrane.disturbances import ActuatorFaults

    sizes = tuple(float(setting[f"faults.d{i}"]) / 1e5 for i in (1, 2, 3))
    if not any(sizes):
        return None
    base = ActuatorFaults()
    onsets = tuple(float(setting[f"faults.t{i}"]) for i in (1, 2, 3))
    # the luffing fault keeps the paper's duration (25 s -> 30 s); the others never end
    dur = base.t_off[1] - base.t_on[1]
    t_off = (base.t_off[0], onsets[1] + dur, base.t_off[2])
    return dataclasses.replace(base, delta=sizes, t_on=onsets, t_off=t_off)


def _uncertainty(setting: Mapping[str, Any]) -> dict[str, float]:
    out = {}
    for name in ("mp", *STIFFNESSES):
        v = float(setting[f"unc.{name}"])
        if v != 0:
            out[name] = v / 100.0
    return out


def _noise(setting: Mapping[str, Any]) -> Any:
    from telecrane.scenario import SensorNoise

    ang = float(setting["noise.angle"]) / 1e3
    lin = float(setting["noise.length"]) / 1e3
    return SensorNoise(std_phi=ang, std_psi=ang, std_theta=ang, std_q=lin, std_s=lin)


def scenario_for(setting: Mapping[str, Any], side: str) -> Any:
    """The :class:`~telecrane.scenario.Scenario` of one side of a setting.

    Built with :func:`telecrane.scenario.paper_scenario` (so the paper's initial state and
    target) and the shared controls mapped as in the module docstring.

    Parameters
    ----------
    setting : mapping
        A setting (:func:`default_setting` with changes by :func:`update_value`).
    side : {"a", "b"}
        Which controller.

    Returns
    -------
    telecrane.scenario.Scenario
        The resolved scenario, named ``explore-A-<controller>`` (or B).

    Raises
    ------
    telecrane.errors.ConfigError
        One line naming the field, for an invalid combination (e.g. a wind window that ends
        before it starts).
    """
    from telecrane.scenario import paper_scenario

    if side not in SIDES:
        raise ConfigError(f"side: expected one of {SIDES}, got {side!r}.")
    ctrl = setting[f"{side}.controller"]
    has_alpha = hasattr(_config_defaults(ctrl), "alpha")
    gains = {g: tuple(setting[f"{side}.{g}"]) for g in MAIN_GAINS[ctrl]}
    return paper_scenario(
        controller=ctrl,
        alpha=float(setting[f"{side}.alpha"]) if has_alpha else None,
        disturbance="none",
        uncertainty=_uncertainty(setting) or None,
        name=f"explore-{side.upper()}-{ctrl}",
        wind=_wind(setting),
        faults=_faults(setting),
        sensor_noise=_noise(setting),
        seed=int(setting["seed"]),
        Ts=float(setting[TS_KEY]) / 1e3,
        t_end=float(setting["t_end"]),
        **gains,
    )
