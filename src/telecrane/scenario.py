"""The fully resolved description of one closed-loop run.

A :class:`Scenario` names everything a run depends on: the true plant (after any parameter
uncertainty) and the controller's nominal model, the model readings, the controller and its
configuration, the initial state and target (``None`` = the paper's, Section 4.1), the wind and
the actuator faults (applied to the plant only), actuator limits, sensor noise with its seed, the
sampling period, the integrator substeps, the horizon, the scheme (sampled-data or continuous)
and the divergence bounds. It is a frozen dataclass validated on construction; variants are made
with :func:`dataclasses.replace`.

:meth:`Scenario.to_dict` gives plain JSON/TOML-able types (every field), saved beside every
result; :meth:`Scenario.from_dict` reads such a dict back strictly: an unknown key is a
:class:`~telecrane.errors.ConfigError` naming the key and listing the valid ones, a wrong type
or range is a ``ConfigError`` naming the key. Missing keys take their defaults (those of the
paper's scenario), so a partial dict (a short TOML file) is a valid scenario.

:func:`paper_scenario` builds the Section 4.1 cases: ``controller`` x ``alpha`` x
``disturbance in {"none", "wind", "wind+faults"}`` x ``uncertainty``.

On ``plant`` and ``uncertainty``: ``plant`` is the true plant and is authoritative;
``uncertainty`` records the relative changes that turned ``nominal`` into ``plant``
(``{"mp": 1.0}`` = +100 %). In :meth:`Scenario.from_dict`, a dict without ``plant`` gets
``plant = uncertainty applied to nominal``; a dict with both must have them agree (else
``ConfigError``: a sweep that changes one must drop or change the other), so that nothing is
silently ignored.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from telecrane.crane.model import STATE_NAMES
from telecrane.crane.params import CraneParams, ModelOptions
from telecrane.disturbances import DISTURBANCES
from telecrane.errors import ConfigError
from telecrane.validation import check_fields, is_number, short

__all__ = [
    "DISTURBANCES",
    "MODES",
    "DivergenceBounds",
    "Scenario",
    "SensorNoise",
    "paper_scenario",
]

#: Values of ``paper_scenario(disturbance=...)``.
#: Simulation schemes (spec section 3, "Numerics").
MODES = ("sampled", "continuous")
_PHI_D_MODES = ("consistent", "paper")
#: Accepted controller periods Ts [s]: below 1 us the run is all overhead, above 1 s no crane
#: controller samples.
TS_RANGE = (1e-6, 1.0)
#: Most RK4 substeps per period accepted (RK4 at h = Ts / substeps converges long before).
MAX_SUBSTEPS = 10_000


def _real(cls: str, name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ConfigError(
            f"{cls}.{name}: expected a real number, got {value!r} ({type(value).__name__})."
        )
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(f"{cls}.{name}: expected a finite number, got {value!r}.")
    return v


@dataclass(frozen=True)
class SensorNoise:
    """Additive white Gaussian measurement noise on each state the controller sees.

    The controller is given ``x + n_k`` at sample ``k``, with ``n_k ~ N(0, diag(std^2))``
    drawn from ``numpy.random.default_rng(Scenario.seed)`` (one (n, 10) draw per run, the same
    for every engine: same seed, same trajectory). The plant is never perturbed. All zero by
    default (the paper's case).
    """

    std_phi: float = 0.0
    """sigma_phi: noise on the drum angle phi [rad]."""
    std_psi: float = 0.0
    """sigma_psi: noise on the luff angle psi [rad]."""
    std_q: float = 0.0
    """sigma_q: noise on the extension q [m]."""
    std_s: float = 0.0
    """sigma_s: noise on the rope length s [m]."""
    std_theta: float = 0.0
    """sigma_theta: noise on the swing angle theta [rad]."""
    std_phi_dot: float = 0.0
    """noise on the drum rate [rad/s]."""
    std_psi_dot: float = 0.0
    """noise on the luff rate [rad/s]."""
    std_q_dot: float = 0.0
    """noise on the extension rate [m/s]."""
    std_s_dot: float = 0.0
    """noise on the rope rate [m/s]."""
    std_theta_dot: float = 0.0
    """noise on the swing rate [rad/s]."""

    def __post_init__(self) -> None:
        for f in fields(self):
            v = _real("SensorNoise", f.name, getattr(self, f.name))
            if v < 0:
                raise ConfigError(
                    f"SensorNoise.{f.name}: expected a standard deviation >= 0, got {v!r}."
                )
            object.__setattr__(self, f.name, v)

    @property
    def std(self) -> np.ndarray:
        """The ten standard deviations in state order (SI units)."""
        return np.array([getattr(self, f"std_{n}") for n in STATE_NAMES])

    @property
    def active(self) -> bool:
        """True when any standard deviation is non-zero."""
        return bool(np.any(self.std > 0))


@dataclass(frozen=True)
class DivergenceBounds:
    """When a run counts as diverged (it then stops, keeping every sample up to then).

    Checked on the true plant state at every control sample, and on the inputs: a non-finite
    state or input, a rope length ``s <= s_min``, a swing ``|theta| > theta_max``, a luff
    angle outside ``[psi_min, psi_max]`` or a boom extension outside ``[q_min, q_max]``.
    """

    theta_max: float = 0.5 * math.pi
    """|theta| bound [rad]: past pi/2 the payload would be above the rope point."""
    psi_min: float = -0.5 * math.pi
    """lower luff bound [rad] (boom pointing straight down)."""
    psi_max: float = 0.5 * math.pi
    """upper luff bound [rad] (boom vertical)."""
    s_min: float = 0.0
    """minimum rope length [m]; the model needs s > 0."""
    q_min: float = -9.0
    """lower extension bound [m]: at q = -(lt + lb)/2 = -9 m (Table 1) the boom tip reaches the
    pivot (L = 0) and the kinematics of the model lose their meaning."""
    q_max: float = 50.0
    """upper extension bound [m]: beyond any telescopic boom of this class (the LTF 1060's is
    48 m long at full extension); a larger q is a runaway, not a crane."""

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(
                self, f.name, _real("DivergenceBounds", f.name, getattr(self, f.name))
            )
        if not self.theta_max > 0:
            raise ConfigError(
                f"DivergenceBounds.theta_max: expected > 0 rad, got {self.theta_max!r}."
            )
        if not self.psi_min < self.psi_max:
            raise ConfigError(
                f"DivergenceBounds: expected psi_min < psi_max, got {self.psi_min!r} >= "
                f"{self.psi_max!r}."
            )
        if self.s_min < 0:
            raise ConfigError(f"DivergenceBounds.s_min: expected >= 0 m, got {self.s_min!r}.")
        if not self.q_min < self.q_max:
            raise ConfigError(
                f"DivergenceBounds: expected q_min < q_max, got {self.q_min!r} >= {self.q_max!r}."
            )

    @property
    def packed(self) -> np.ndarray:
        """[theta_max, psi_min, psi_max, s_min, q_min, q_max] for the compiled loop."""
        return np.array(
            [self.theta_max, self.psi_min, self.psi_max, self.s_min, self.q_min, self.q_max]
        )


def _default_controller():
    from telecrane.controllers import make_config

    return make_config("nfoc")


@dataclass(frozen=True)
class Scenario:
    """One closed-loop run, fully resolved (see the module docstring).

    Wind, faults and parameter changes act on the plant only; the controller sees
    ``nominal`` (that is the point of the paper). Time grid: ``t_k = k Ts``,
    ``k = 0 .. round(t_end / Ts)``.
    """

    name: str = "paper"
    """A label for tables and file names."""
    controller: Any = field(default_factory=_default_controller)
    """Controller configuration (a config dataclass of :mod:`telecrane.controllers` with a
    ``name``); NFOC with Table 2's values by default."""
    plant: CraneParams = field(default_factory=CraneParams)
    """The true plant's parameters (after any uncertainty)."""
    nominal: CraneParams = field(default_factory=CraneParams)
    """The controller's model parameters (Table 1)."""
    model_options: ModelOptions = field(default_factory=ModelOptions)
    """Model readings (spec section 2), shared by plant and nominal model."""
    x0: tuple[float, ...] | None = None
    """Initial state (10,) [SI]; None = the paper's, ``crane.scenario.initial_state(plant)``
    (the true plant starts at its static equilibrium)."""
    ref: tuple[float, ...] | None = None
    """Target (5,); None = the paper's, ``crane.scenario.target(plant, phi_d_mode)``."""
    phi_d_mode: str = "consistent"
    """Drum target reading (spec item 5): 'consistent' or 'paper' (2 a / Rh)."""
    wind: Any = None
    """Wind pulse (62) (:class:`telecrane.disturbances.WindPulse`) or None."""
    faults: Any = None
    """Actuator faults (8) (:class:`telecrane.disturbances.ActuatorFaults`) or None."""
    uncertainty: dict = field(default_factory=dict)
    """Recorded relative parameter changes that made ``plant`` from ``nominal``."""
    limits: Any = None
    """Actuator limits (:class:`telecrane.controllers.ActuatorLimits`) or None."""
    sensor_noise: SensorNoise = field(default_factory=SensorNoise)
    """Measurement noise seen by the controller (seeded by ``seed``)."""
    seed: int = 0
    """Seed of the sensor-noise generator (``numpy.random.default_rng``)."""
    Ts: float = 1e-3
    """Controller period [s] (zero-order hold between samples)."""
    substeps: int = 1
    """RK4 steps per control period."""
    t_end: float = 45.0
    """Horizon [s], a multiple of Ts."""
    store_every: int = 1
    """Keep every N-th control sample in the result (k = 0, N, 2N, ...; 1 = all). Storage only:
    the run and every kept sample's value are those of the full run."""
    mode: str = "sampled"
    """'sampled' (digital controller, ZOH) or 'continuous' (integer-order controllers only)."""
    bounds: DivergenceBounds = field(default_factory=DivergenceBounds)
    """When the run counts as diverged."""

    def __post_init__(self) -> None:
        c = "Scenario"
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"{c}.name: expected a non-empty string, got {self.name!r}.")
        if not (dataclasses.is_dataclass(self.controller) and hasattr(self.controller, "name")):
            raise ConfigError(
                f"{c}.controller: expected a controller config dataclass of "
                f"telecrane.controllers (e.g. make_controller('nfoc').config), got "
                f"{self.controller!r}."
            )
        for name, cls in (
            ("plant", CraneParams),
            ("nominal", CraneParams),
            ("model_options", ModelOptions),
            ("sensor_noise", SensorNoise),
            ("bounds", DivergenceBounds),
        ):
            v = getattr(self, name)
            if not isinstance(v, cls):
                raise ConfigError(f"{c}.{name}: expected a {cls.__name__}, got {v!r}.")
        for name, size in (("x0", 10), ("ref", 5)):
            v = getattr(self, name)
            if v is None:
                continue
            numbers = isinstance(v, list | tuple | np.ndarray) and all(
                is_number(a) for a in np.ravel(np.asarray(v, dtype=object))
            )
            arr = np.asarray(v, dtype=float) if numbers else np.array([])
            if arr.shape != (size,) or not np.all(np.isfinite(arr)):
                n_got = f" ({np.size(v)} values)" if numbers else ""
                raise ConfigError(
                    f"{c}.{name}: expected {size} finite numbers or None (the paper's), got "
                    f"{short(v)}{n_got}."
                )
            object.__setattr__(self, name, tuple(float(a) for a in arr))
        if self.x0 is not None and not self.x0[3] > 0:
            raise ConfigError(f"{c}.x0: the rope length x0[3] must be > 0 m, got {self.x0[3]!r}.")
        if self.phi_d_mode not in _PHI_D_MODES:
            raise ConfigError(
                f"{c}.phi_d_mode: expected one of {list(_PHI_D_MODES)}, got {self.phi_d_mode!r}."
            )
        if self.mode not in MODES:
            raise ConfigError(f"{c}.mode: expected one of {list(MODES)}, got {self.mode!r}.")
        alpha = getattr(self.controller, "alpha", 1.0)
        if self.mode == "continuous" and alpha != 1.0:
            raise ConfigError(
                f"{c}.mode: 'continuous' is for integer-order laws only (the cross-check of "
                f"spec section 3), but controller.alpha = {alpha}; use mode='sampled' for a "
                "fractional order, or alpha = 1 for the continuous cross-check."
            )
        _check_disturbance(c, "wind", self.wind, "WindPulse")
        _check_disturbance(c, "faults", self.faults, "ActuatorFaults")
        if self.limits is not None and not dataclasses.is_dataclass(self.limits):
            raise ConfigError(
                f"{c}.limits: expected None or an ActuatorLimits, got {self.limits!r}."
            )
        if not isinstance(self.uncertainty, dict):
            raise ConfigError(
                f"{c}.uncertainty: expected a dict of relative changes such as "
                f"{{'mp': 1.0}}, got {self.uncertainty!r}."
            )
        valid = {f.name for f in fields(CraneParams)}
        for key, val in self.uncertainty.items():
            if key not in valid:
                raise ConfigError(
                    f"{c}.uncertainty: unknown parameter {key!r}; valid: {sorted(valid)}."
                )
            _real(f"{c}.uncertainty", key, val)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int | np.integer):
            raise ConfigError(f"{c}.seed: expected a non-negative integer, got {self.seed!r}.")
        if self.seed < 0:
            raise ConfigError(f"{c}.seed: expected a non-negative integer, got {self.seed!r}.")
        object.__setattr__(self, "seed", int(self.seed))
        ts = _real(c, "Ts", self.Ts)
        if not ts > 0:
            raise ConfigError(
                f"{c}.Ts: expected a controller period > 0 s, got {self.Ts!r} (default 1e-3)."
            )
        if not TS_RANGE[0] <= ts <= TS_RANGE[1]:
            raise ConfigError(
                f"{c}.Ts: expected {TS_RANGE[0]:g} s <= Ts <= {TS_RANGE[1]:g} s (a digital "
                f"controller's period; the paper's is 1e-3 s), got {self.Ts!r}."
            )
        object.__setattr__(self, "Ts", ts)
        if (
            isinstance(self.substeps, bool)
            or not isinstance(self.substeps, int | np.integer)
            or self.substeps < 1
        ):
            raise ConfigError(
                f"{c}.substeps: expected an integer >= 1 (RK4 steps per Ts), got {self.substeps!r}."
            )
        if self.substeps > MAX_SUBSTEPS:
            raise ConfigError(
                f"{c}.substeps: expected at most {MAX_SUBSTEPS} RK4 steps per Ts (RK4 is "
                f"converged long before; 1 is the default), got {self.substeps!r}."
            )
        object.__setattr__(self, "substeps", int(self.substeps))
        t_end = _real(c, "t_end", self.t_end)
        if not t_end > 0:
            raise ConfigError(f"{c}.t_end: expected a horizon > 0 s, got {self.t_end!r}.")
        object.__setattr__(self, "t_end", t_end)
        n = round(t_end / ts)
        if n < 1 or abs(n * ts - t_end) > 1e-9 * max(t_end, 1.0):
            raise ConfigError(
                f"{c}: t_end = {t_end!r} s is not a whole number of periods Ts = {ts!r} s "
                f"(t_end / Ts = {t_end / ts!r}); choose t_end as a multiple of Ts."
            )
        se = self.store_every
        if isinstance(se, bool) or not isinstance(se, int | np.integer) or not 1 <= se <= n:
            raise ConfigError(
                f"{c}.store_every: expected an integer 1 <= N <= t_end / Ts = {n} (keep every "
                f"N-th sample; 1 keeps all), got {se!r}."
            )
        object.__setattr__(self, "store_every", int(se))

    def __hash__(self) -> int:
        # the uncertainty dict makes the generated field hash fail; hash the plain form instead
        import json

        return hash(json.dumps(self.to_dict(), sort_keys=True, default=repr))

    def __repr__(self) -> str:
        # the fields that differ from a default Scenario (nested ones in brief): telecrane._repr
        from telecrane._repr import scenario_repr

        return scenario_repr(self)

    def _repr_html_(self) -> str:
        """A small HTML table of the fields for Jupyter (nested dataclasses in brief)."""
        from telecrane._repr import scenario_html

        return scenario_html(self)

    # ------------------------------------------------------------------ derived
    @property
    def n_steps(self) -> int:
        """Number of control samples, ``round(t_end / Ts) + 1`` (t_0 = 0 .. t_end)."""
        return round(self.t_end / self.Ts) + 1

    def resolved_x0(self) -> np.ndarray:
        """The initial state actually used (10,)."""
        if self.x0 is not None:
            return np.array(self.x0, dtype=float)
        from telecrane.crane.scenario import initial_state

        return np.asarray(initial_state(self.plant), dtype=float)

    def resolved_ref(self) -> np.ndarray:
        """The target actually used (5,)."""
        if self.ref is not None:
            return np.array(self.ref, dtype=float)
        from telecrane.crane.scenario import target

        return np.asarray(
            target(self.plant, self.phi_d_mode, spring_ref=self.model_options.spring_ref),
            dtype=float,
        )

    # ------------------------------------------------------------ dict round trip
    def to_dict(self) -> dict[str, Any]:
        """Every field as plain JSON/TOML-able types (dicts, lists, str, float, int, bool, None).

        Nested dataclasses become dicts (the controller's carries its registry ``name``),
        tuples become lists; ``None`` stays ``None`` (TOML writers drop such keys, and
        :meth:`from_dict` reads a missing key as its default, which is ``None`` for each of them).
        """
        out: dict[str, Any] = {}
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == "controller":
                out[f.name] = _controller_to_dict(v)
            else:
                out[f.name] = _plain(v)
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Scenario:
        """Build a Scenario from a dict like :meth:`to_dict`'s output (strictly).

        Unknown keys (at any level) raise :class:`ConfigError` naming the key and listing the
        valid ones; wrong types or ranges raise ``ConfigError`` naming the key. Missing keys
        take their defaults.
        """
        if not isinstance(d, dict):
            raise ConfigError(f"Scenario.from_dict: expected a dict, got {type(d).__name__}.")
        valid = [f.name for f in fields(cls)]
        _check_keys("scenario", d, valid)
        kw: dict[str, Any] = {}
        for key, val in d.items():
            if key == "controller":
                kw[key] = _controller_from_dict(val)
            elif key in ("plant", "nominal"):
                kw[key] = _dc_from_dict(CraneParams, val, key)
            elif key == "model_options":
                kw[key] = _dc_from_dict(ModelOptions, val, key)
            elif key == "sensor_noise":
                kw[key] = _dc_from_dict(SensorNoise, val, key)
            elif key == "bounds":
                kw[key] = _dc_from_dict(DivergenceBounds, val, key)
            elif key == "wind":
                kw[key] = None if val is None else _dc_from_dict(_wind_cls(), val, key)
            elif key == "faults":
                kw[key] = None if val is None else _dc_from_dict(_faults_cls(), val, key)
            elif key == "limits":
                kw[key] = None if val is None else _dc_from_dict(_limits_cls(), val, key)
            elif key == "uncertainty":
                if val is None:
                    val = {}
                if not isinstance(val, dict):
                    raise ConfigError(
                        f"scenario.uncertainty: expected a table of relative changes such as "
                        f"{{mp = 1.0}}, got {val!r}."
                    )
                kw[key] = dict(val)
            else:
                kw[key] = val
        nominal = kw.get("nominal", CraneParams())
        unc = kw.get("uncertainty", {})
        if unc:
            applied = _apply_uncertainty(unc, nominal)
            if "plant" not in kw:
                kw["plant"] = applied
            elif not _params_close(kw["plant"], applied):
                raise ConfigError(
                    "scenario: 'plant' and 'uncertainty' disagree (plant is not nominal with "
                    f"the relative changes {unc} applied); give only one of them, e.g. drop "
                    "'plant' to derive it from nominal and uncertainty."
                )
        elif "plant" not in kw:
            kw["plant"] = nominal
        try:
            return cls(**kw)
        except ConfigError:
            raise
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"scenario: {exc}") from exc

    def with_seed(self, seed: int) -> Scenario:
        """A copy with another sensor-noise seed."""
        return dataclasses.replace(self, seed=seed)


# ----------------------------------------------------------------------------- helpers
def _plain(v: Any) -> Any:
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return {f.name: _plain(getattr(v, f.name)) for f in fields(v)}
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, tuple | list):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return _plain(v.tolist())
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    return v


def _check_keys(where: str, d: dict, valid: list[str]) -> None:
    for key in d:
        if key not in valid:
            raise ConfigError(
                f"{where}: unknown key {key!r}; valid keys: {', '.join(valid)}. "
                "Check the spelling (keys are case-sensitive)."
            )


def _dc_from_dict(cls: type, d: Any, where: str) -> Any:
    if isinstance(d, cls):
        return d
    if not isinstance(d, dict):
        raise ConfigError(
            f"scenario.{where}: expected a table/dict of {cls.__name__} fields, got {d!r}."
        )
    valid = [f.name for f in fields(cls)]
    _check_keys(f"scenario.{where}", d, valid)
    defaults = _defaults_of(cls)
    if defaults is not None:
        check_fields(defaults, d, f"scenario.{where}")
    kw = {k: (tuple(_tuplify(v)) if isinstance(v, list) else v) for k, v in d.items()}
    try:
        return cls(**kw)
    except ConfigError as exc:
        raise ConfigError(f"scenario.{where}: {exc}") from exc
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"scenario.{where}: {exc}") from exc


_DEFAULTS: dict[type, Any] = {}


def _defaults_of(cls: type) -> Any:
    """The default instance of a parameter dataclass (None if it needs arguments)."""
    if cls not in _DEFAULTS:
        try:
            _DEFAULTS[cls] = cls()
        except (TypeError, ValueError):
            _DEFAULTS[cls] = None
    return _DEFAULTS[cls]


def _clip(message: str, limit: int = 500) -> str:
    """A message cut in its middle if long (it may embed a huge value); keeps the fix at its end."""
    if len(message) <= limit:
        return message
    return f"{message[: limit // 2]} ... {message[-limit // 2 + 50 :]}"


def _tuplify(v: list) -> list:
    return [tuple(_tuplify(x)) if isinstance(x, list) else x for x in v]


def _controller_to_dict(cfg: Any) -> dict[str, Any]:
    d: dict[str, Any] = {"name": cfg.name}
    for f in fields(cfg):
        if f.name == "name":
            continue
        d[f.name] = _plain(getattr(cfg, f.name))
    return d


def _controller_from_dict(d: Any) -> Any:
    from telecrane.controllers import make_config

    if dataclasses.is_dataclass(d) and hasattr(d, "name"):
        return d
    if isinstance(d, str):
        d = {"name": d}
    if not isinstance(d, dict) or "name" not in d:
        raise ConfigError(
            "scenario.controller: expected a table with a 'name' (e.g. {name = 'nfoc', "
            f"alpha = 0.9}}), got {d!r}."
        )
    rest = {k: (tuple(_tuplify(v)) if isinstance(v, list) else v) for k, v in d.items()}
    name = rest.pop("name")
    try:
        default_cfg = make_config(name)
    except ConfigError as exc:
        raise ConfigError(f"scenario.controller.name: {exc}") from exc
    valid = ["name", *(f.name for f in fields(default_cfg) if f.name != "name")]
    _check_keys(f"scenario.controller ({name})", d, valid)
    check_fields(default_cfg, rest, "scenario.controller")
    try:
        return make_config(name, **rest)
    except (TypeError, ValueError) as exc:
        raise ConfigError(_clip(f"scenario.controller: {exc}")) from None


def _wind_cls() -> type:
    from telecrane.disturbances import WindPulse

    return WindPulse


def _faults_cls() -> type:
    from telecrane.disturbances import ActuatorFaults

    return ActuatorFaults


def _limits_cls() -> type:
    from telecrane.controllers import ActuatorLimits

    return ActuatorLimits


def _check_disturbance(c: str, name: str, value: Any, cls_name: str) -> None:
    if value is None:
        return
    if type(value).__name__ != cls_name or not dataclasses.is_dataclass(value):
        raise ConfigError(
            f"{c}.{name}: expected None or a telecrane.disturbances.{cls_name}, got {value!r}."
        )


def _apply_uncertainty(unc: dict, nominal: CraneParams) -> CraneParams:
    try:
        from telecrane.disturbances import ParameterUncertainty
    except ImportError:  # pragma: no cover - the plant helper provides it
        ParameterUncertainty = None
    if ParameterUncertainty is not None:
        try:
            return ParameterUncertainty(dict(unc)).apply(nominal)
        except ConfigError as exc:
            raise ConfigError(f"scenario.uncertainty: {exc}") from exc
    valid = {f.name for f in fields(CraneParams)}
    changes = {}
    for k, v in unc.items():
        if k not in valid:
            raise ConfigError(
                f"scenario.uncertainty: unknown parameter {k!r}; valid: {sorted(valid)}."
            )
        changes[k] = getattr(nominal, k) * (1.0 + _real("scenario.uncertainty", k, v))
    return dataclasses.replace(nominal, **changes)


def _params_close(a: CraneParams, b: CraneParams) -> bool:
    for f in fields(CraneParams):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if not math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-15):
            return False
    return True


def paper_scenario(
    controller: str = "nfoc",
    alpha: float | None = None,
    disturbance: str = "none",
    uncertainty: dict[str, float] | None = None,
    **overrides: Any,
) -> Scenario:
    """The Section 4.1 scenario for one controller, order and disturbance case.

    Parameters
    ----------
    controller
        Registry name (``telecrane.controllers.CONTROLLERS``): "nfoc", "foc", "smc", "pid",
        "pid-stabilised".
    alpha
        Fractional order 0 < alpha <= 1 for controllers that have one (NFOC, FOC); None keeps
        the controller's default. For integer-order controllers only None or 1 is accepted.
    disturbance
        "none", "wind" (the pulse (62) on 20 <= t < 25 s) or "wind+faults" (plus the faults
        (8) with onsets 25, 30, 32 s).
    uncertainty
        Relative parameter changes of the true plant, e.g. ``{"mp": 1.0}`` (+100 %)
        (Section 4.3); the controller keeps the nominal model.
    **overrides
        Scenario fields (``Ts``, ``t_end``, ``substeps``, ``mode``, ``seed``, ``name``,
        ``sensor_noise``, ``limits``, ``x0``, ``ref``, ``phi_d_mode``, ``model_options``, ...)
        or controller config fields (e.g. ``history="exact"``, ``use_estimator=False``).
        Anything else is a ``ConfigError`` listing both sets of valid names.
    """
    from telecrane.controllers import make_config

    if disturbance not in DISTURBANCES:
        raise ConfigError(
            f"paper_scenario: disturbance expected one of {list(DISTURBANCES)}, got "
            f"{disturbance!r}."
        )
    if not isinstance(controller, str):
        raise ConfigError(
            f"paper_scenario: controller expected a name such as 'nfoc' or 'smc', got "
            f"{short(controller)}."
        )
    if alpha is not None and not is_number(alpha):
        raise ConfigError(
            f"paper_scenario: alpha expected a number with 0 < alpha <= 1 (e.g. 0.9), got "
            f"{short(alpha)} ({type(alpha).__name__}); pass a float, not a string or boolean."
        )
    if uncertainty is not None and not isinstance(uncertainty, dict):
        raise ConfigError(
            f"paper_scenario: uncertainty expected a dict of relative parameter changes such "
            f"as {{'mp': 1.0, 'bp': -0.2}}, got {short(uncertainty)} "
            f"({type(uncertainty).__name__})."
        )
    scn_fields = [f.name for f in fields(Scenario) if f.name not in ("controller",)]
    scn_kw = {k: v for k, v in overrides.items() if k in scn_fields}
    ctrl_kw = {k: v for k, v in overrides.items() if k not in scn_fields}
    default_cfg = make_config(controller)
    cfg_fields = [f.name for f in fields(default_cfg) if f.name != "name"]
    unknown = [k for k in ctrl_kw if k not in cfg_fields]
    if unknown:
        raise ConfigError(
            f"paper_scenario: unknown option(s) {unknown}; valid Scenario fields: "
            f"{', '.join(scn_fields)}; valid {controller!r} config fields: "
            f"{', '.join(cfg_fields)}."
        )
    if alpha is not None:
        if "alpha" in cfg_fields:
            ctrl_kw["alpha"] = alpha
        elif alpha != 1:
            raise ConfigError(
                f"paper_scenario: controller {controller!r} is integer-order and takes no "
                f"alpha; got alpha={alpha!r} (pass alpha=None or 1)."
            )
    check_fields(default_cfg, ctrl_kw, f"paper_scenario ({controller})")
    try:
        cfg = make_config(controller, **ctrl_kw)
    except ConfigError as exc:
        raise ConfigError(_clip(str(exc))) from None
    wind = faults = None
    if disturbance in ("wind", "wind+faults"):
        wind = _wind_cls()()
    if disturbance == "wind+faults":
        faults = _faults_cls()()
    wind = scn_kw.pop("wind", wind)
    faults = scn_kw.pop("faults", faults)
    nominal = scn_kw.pop("nominal", CraneParams())
    unc = dict(uncertainty or {})
    if "plant" in scn_kw:
        plant = scn_kw.pop("plant")
        if unc and not _params_close(plant, _apply_uncertainty(unc, nominal)):
            raise ConfigError(
                "paper_scenario: give either plant= or uncertainty=, not two that disagree."
            )
    else:
        plant = _apply_uncertainty(unc, nominal) if unc else nominal
    a = getattr(cfg, "alpha", None)
    default_name = controller + (f"-a{a:g}" if a is not None else "") + f"-{disturbance}"
    if unc:
        default_name += "-" + ",".join(f"{k}{v:+g}" for k, v in unc.items())
    name = scn_kw.pop("name", default_name)
    return Scenario(
        name=name,
        controller=cfg,
        plant=plant,
        nominal=nominal,
        wind=wind,
        faults=faults,
        uncertainty=unc,
        **scn_kw,
    )
