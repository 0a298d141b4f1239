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
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from telecrane.crane.params import CraneParams, ModelOptions
from telecrane.disturbances import DISTURBANCES, ActuatorFaults, WindPulse
from telecrane.errors import ConfigError
from telecrane.scenario_dict import (
    apply_uncertainty,
    clip,
    controller_to_dict,
    params_close,
    scenario_kwargs,
)
from telecrane.scenario_fields import DivergenceBounds, SensorNoise
from telecrane.validation import check_fields, is_number, plain, real, short

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.controllers import ActuatorLimits

__all__ = [
    "DISTURBANCES",
    "MODES",
    "ControllerConfig",
    "DivergenceBounds",
    "Scenario",
    "SensorNoise",
    "paper_scenario",
]

#: Simulation schemes (docs/simulation.md).
MODES = ("sampled", "continuous")
_PHI_D_MODES = ("consistent", "paper")
#: Accepted controller periods Ts [s]: below 1 us the run is all overhead, above 1 s no crane
#: controller samples.
TS_RANGE = (1e-6, 1.0)
#: Most RK4 substeps per period accepted (RK4 at h = Ts / substeps converges long before).
MAX_SUBSTEPS = 10_000


class ControllerConfig(Protocol):
    """A controller configuration: a frozen dataclass of :mod:`telecrane.controllers` whose
    ``name`` is its registry name (``make_config(name)`` builds one)."""

    name: str


def _default_controller() -> ControllerConfig:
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
    controller: ControllerConfig = field(default_factory=_default_controller)
    """Controller configuration (a config dataclass of :mod:`telecrane.controllers` with a
    ``name``); NFOC with Table 2's values by default."""
    plant: CraneParams = field(default_factory=CraneParams)
    """The true plant's parameters (after any uncertainty)."""
    nominal: CraneParams = field(default_factory=CraneParams)
    """The controller's model parameters (Table 1)."""
    model_options: ModelOptions = field(default_factory=ModelOptions)
    """Model readings (docs/model.md, section 5), shared by plant and nominal model."""
    x0: tuple[float, ...] | None = None
    """Initial state (10,) [SI]; None = the paper's, ``crane.operating_point.initial_state(plant)``
    (the true plant starts at its static equilibrium)."""
    ref: tuple[float, ...] | None = None
    """Target (5,); None = the paper's, ``crane.operating_point.target(plant, phi_d_mode)``."""
    phi_d_mode: str = "consistent"
    """Drum target reading (docs/model.md#item-5): 'consistent' or 'paper' (2 a / Rh)."""
    wind: WindPulse | None = None
    """Wind pulse (62) (:class:`telecrane.disturbances.WindPulse`) or None."""
    faults: ActuatorFaults | None = None
    """Actuator faults (8) (:class:`telecrane.disturbances.ActuatorFaults`) or None."""
    uncertainty: dict[str, float] = field(default_factory=dict)
    """Recorded relative parameter changes that made ``plant`` from ``nominal``."""
    limits: ActuatorLimits | None = None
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
        _check_parts(self)
        _check_vectors(self)
        _check_modes(self)
        _check_disturbances(self)
        _check_time_grid(self)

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
        from telecrane.crane.operating_point import initial_state

        return np.asarray(initial_state(self.plant), dtype=float)

    def resolved_ref(self) -> np.ndarray:
        """The target actually used (5,)."""
        if self.ref is not None:
            return np.array(self.ref, dtype=float)
        from telecrane.crane.operating_point import target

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
            out[f.name] = controller_to_dict(v) if f.name == "controller" else plain(v)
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
        kw = scenario_kwargs(d, [f.name for f in fields(cls)])
        try:
            return cls(**kw)
        except ConfigError:
            raise
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"scenario: {exc}") from exc

    def with_seed(self, seed: int) -> Scenario:
        """A copy with another sensor-noise seed."""
        return dataclasses.replace(self, seed=seed)


# ------------------------------------------------------------------------ validation
_C = "Scenario"


def _set(scn: Scenario, name: str, value: Any) -> None:
    object.__setattr__(scn, name, value)


def _check_parts(scn: Scenario) -> None:
    """The name, the controller configuration and the parameter dataclasses."""
    if not isinstance(scn.name, str) or not scn.name:
        raise ConfigError(f"{_C}.name: expected a non-empty string, got {scn.name!r}.")
    if not (dataclasses.is_dataclass(scn.controller) and hasattr(scn.controller, "name")):
        raise ConfigError(
            f"{_C}.controller: expected a controller config dataclass of "
            f"telecrane.controllers (e.g. make_controller('nfoc').config), got "
            f"{scn.controller!r}."
        )
    for name, cls in (
        ("plant", CraneParams),
        ("nominal", CraneParams),
        ("model_options", ModelOptions),
        ("sensor_noise", SensorNoise),
        ("bounds", DivergenceBounds),
    ):
        v = getattr(scn, name)
        if not isinstance(v, cls):
            raise ConfigError(f"{_C}.{name}: expected a {cls.__name__}, got {v!r}.")


def _check_vectors(scn: Scenario) -> None:
    """``x0`` (10 numbers) and ``ref`` (5 numbers), or None (the paper's)."""
    for name, size in (("x0", 10), ("ref", 5)):
        v = getattr(scn, name)
        if v is None:
            continue
        numbers = isinstance(v, list | tuple | np.ndarray) and all(
            is_number(a) for a in np.ravel(np.asarray(v, dtype=object))
        )
        arr = np.asarray(v, dtype=float) if numbers else np.array([])
        if arr.shape != (size,) or not np.all(np.isfinite(arr)):
            n_got = f" ({np.size(v)} values)" if numbers else ""
            raise ConfigError(
                f"{_C}.{name}: expected {size} finite numbers or None (the paper's), got "
                f"{short(v)}{n_got}."
            )
        _set(scn, name, tuple(float(a) for a in arr))
    if scn.x0 is not None and not scn.x0[3] > 0:
        raise ConfigError(f"{_C}.x0: the rope length x0[3] must be > 0 m, got {scn.x0[3]!r}.")


def _check_modes(scn: Scenario) -> None:
    """``phi_d_mode`` and ``mode`` (continuous for integer-order laws only)."""
    if scn.phi_d_mode not in _PHI_D_MODES:
        raise ConfigError(
            f"{_C}.phi_d_mode: expected one of {list(_PHI_D_MODES)}, got {scn.phi_d_mode!r}."
        )
    if scn.mode not in MODES:
        raise ConfigError(f"{_C}.mode: expected one of {list(MODES)}, got {scn.mode!r}.")
    alpha = getattr(scn.controller, "alpha", 1.0)
    if scn.mode == "continuous" and alpha != 1.0:
        raise ConfigError(
            f"{_C}.mode: 'continuous' is for integer-order laws only (the cross-check of "
            f"docs/simulation.md), but controller.alpha = {alpha}; use mode='sampled' for a "
            "fractional order, or alpha = 1 for the continuous cross-check."
        )


def _check_disturbances(scn: Scenario) -> None:
    """Wind, faults, limits (each None or its dataclass) and the recorded uncertainty."""
    from telecrane.controllers import ActuatorLimits

    for name, cls in (("wind", WindPulse), ("faults", ActuatorFaults)):
        value = getattr(scn, name)
        if value is not None and not isinstance(value, cls):
            raise ConfigError(
                f"{_C}.{name}: expected None or a telecrane.disturbances.{cls.__name__}, got "
                f"{value!r}."
            )
    if scn.limits is not None and not isinstance(scn.limits, ActuatorLimits):
        raise ConfigError(f"{_C}.limits: expected None or an ActuatorLimits, got {scn.limits!r}.")
    if not isinstance(scn.uncertainty, dict):
        raise ConfigError(
            f"{_C}.uncertainty: expected a dict of relative changes such as "
            f"{{'mp': 1.0}}, got {scn.uncertainty!r}."
        )
    valid = {f.name for f in fields(CraneParams)}
    for key, val in scn.uncertainty.items():
        if key not in valid:
            raise ConfigError(
                f"{_C}.uncertainty: unknown parameter {key!r}; valid: {sorted(valid)}."
            )
        real(val, f"{_C}.uncertainty.{key}")


def _check_time_grid(scn: Scenario) -> None:
    """The seed, ``Ts``, ``substeps``, ``t_end`` (a multiple of Ts) and ``store_every``."""
    if isinstance(scn.seed, bool) or not isinstance(scn.seed, int | np.integer) or scn.seed < 0:
        raise ConfigError(f"{_C}.seed: expected a non-negative integer, got {scn.seed!r}.")
    _set(scn, "seed", int(scn.seed))
    ts = real(scn.Ts, f"{_C}.Ts")
    if not ts > 0:
        raise ConfigError(
            f"{_C}.Ts: expected a controller period > 0 s, got {scn.Ts!r} (default 1e-3)."
        )
    if not TS_RANGE[0] <= ts <= TS_RANGE[1]:
        raise ConfigError(
            f"{_C}.Ts: expected {TS_RANGE[0]:g} s <= Ts <= {TS_RANGE[1]:g} s (a digital "
            f"controller's period; the paper's is 1e-3 s), got {scn.Ts!r}."
        )
    _set(scn, "Ts", ts)
    sub = scn.substeps
    if isinstance(sub, bool) or not isinstance(sub, int | np.integer) or sub < 1:
        raise ConfigError(
            f"{_C}.substeps: expected an integer >= 1 (RK4 steps per Ts), got {sub!r}."
        )
    if sub > MAX_SUBSTEPS:
        raise ConfigError(
            f"{_C}.substeps: expected at most {MAX_SUBSTEPS} RK4 steps per Ts (RK4 is "
            f"converged long before; 1 is the default), got {sub!r}."
        )
    _set(scn, "substeps", int(sub))
    t_end = real(scn.t_end, f"{_C}.t_end")
    if not t_end > 0:
        raise ConfigError(f"{_C}.t_end: expected a horizon > 0 s, got {scn.t_end!r}.")
    _set(scn, "t_end", t_end)
    n = round(t_end / ts)
    if n < 1 or abs(n * ts - t_end) > 1e-9 * max(t_end, 1.0):
        raise ConfigError(
            f"{_C}: t_end = {t_end!r} s is not a whole number of periods Ts = {ts!r} s "
            f"(t_end / Ts = {t_end / ts!r}); choose t_end as a multiple of Ts."
        )
    se = scn.store_every
    if isinstance(se, bool) or not isinstance(se, int | np.integer) or not 1 <= se <= n:
        raise ConfigError(
            f"{_C}.store_every: expected an integer 1 <= N <= t_end / Ts = {n} (keep every "
            f"N-th sample; 1 keeps all), got {se!r}."
        )
    _set(scn, "store_every", int(se))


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
    _check_paper_args(controller, alpha, disturbance, uncertainty)
    scn_fields = [f.name for f in fields(Scenario) if f.name not in ("controller",)]
    scn_kw = {k: v for k, v in overrides.items() if k in scn_fields}
    ctrl_kw = {k: v for k, v in overrides.items() if k not in scn_fields}
    cfg = _paper_controller(controller, alpha, ctrl_kw, scn_fields)
    wind = faults = None
    if disturbance in ("wind", "wind+faults"):
        wind = WindPulse()
    if disturbance == "wind+faults":
        faults = ActuatorFaults()
    wind = scn_kw.pop("wind", wind)
    faults = scn_kw.pop("faults", faults)
    nominal = scn_kw.pop("nominal", CraneParams())
    unc = dict(uncertainty or {})
    if "plant" in scn_kw:
        plant = scn_kw.pop("plant")
        if unc and not params_close(plant, apply_uncertainty(unc, nominal)):
            raise ConfigError(
                "paper_scenario: give either plant= or uncertainty=, not two that disagree."
            )
    else:
        plant = apply_uncertainty(unc, nominal) if unc else nominal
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


def _check_paper_args(controller: Any, alpha: Any, disturbance: Any, uncertainty: Any) -> None:
    """The types of ``paper_scenario``'s preset arguments (one line each when wrong)."""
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


def _paper_controller(
    controller: str, alpha: float | None, ctrl_kw: dict[str, Any], scn_fields: list[str]
) -> ControllerConfig:
    """The configuration of ``controller`` at ``alpha`` with the config fields ``ctrl_kw``."""
    from telecrane.controllers import make_config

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
        return make_config(controller, **ctrl_kw)
    except ConfigError as exc:
        raise ConfigError(clip(str(exc))) from None
