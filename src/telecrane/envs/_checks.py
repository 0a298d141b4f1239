"""Checks of the environment's arguments, and the scenario an environment is built from.

Every bad value is one :class:`~telecrane.errors.ConfigError` line naming the argument of
:class:`telecrane.envs.TelescopicCraneEnv`, the expected values and what came.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from telecrane.crane.params import CraneParams, ModelOptions
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.envs.constants import DISTURBANCES, RANDOMIZABLE
from telecrane.errors import ConfigError
from telecrane.scenario import MAX_SUBSTEPS, TS_RANGE, Scenario, paper_scenario
from telecrane.validation import is_number, short

__all__ = ["check_randomize", "choice", "env_scenario", "positive_real", "user_x0"]

#: The scenario arguments' values when neither they nor a scenario are given.
DEFAULTS = {"control_period": 0.01, "substeps": 10, "t_end": 45.0, "disturbance": "none"}


def user_x0(value: object) -> np.ndarray:
    """``reset(options={"x0": ...})`` checked as user input: 10 finite numbers, else one line.

    (The model's own state check assumes a state computed by a simulation, so its message
    would blame an earlier divergence.)
    """
    flat = np.ravel(np.asarray(value, dtype=object)) if not isinstance(value, str) else None
    if flat is None or flat.size != 10 or not all(is_number(v) for v in flat):
        raise ConfigError(
            "TelescopicCraneEnv.reset: options['x0'] must be 10 numbers, the physical start "
            f"state (phi, psi, q, s, theta and their rates; SI units, rad), got {short(value)}."
        )
    x0 = flat.astype(float)
    if not np.all(np.isfinite(x0)):
        bad = [int(i) for i in np.flatnonzero(~np.isfinite(x0))]
        raise ConfigError(
            f"TelescopicCraneEnv.reset: options['x0'] must be finite; entries {bad} are NaN or "
            "inf. Give a physical start state (e.g. the default initial state with changes)."
        )
    return x0


def positive_real(name: str, v: object, hint: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
        raise ConfigError(
            f"TelescopicCraneEnv.{name}: expected a finite number > 0, got {v!r}; {hint}"
        )
    return float(v)


def choice(name: str, v: object, valid: tuple) -> object:
    if v not in valid:
        raise ConfigError(f"TelescopicCraneEnv.{name}: expected one of {list(valid)}, got {v!r}.")
    return v


def check_randomize(randomize: object, base: CraneParams) -> dict[str, tuple[float, float]]:
    """Normalise ``randomize`` to {name: (lo, hi)} relative ranges, validated."""
    if randomize is None:
        return {}
    if not isinstance(randomize, Mapping):
        raise ConfigError(
            "TelescopicCraneEnv.randomize: expected None or a mapping parameter name -> "
            f"relative range (r or (lo, hi)), got {type(randomize).__name__}; e.g. "
            '{"mp": 0.5, "bp": (-0.2, 0.2)}.'
        )
    out: dict[str, tuple[float, float]] = {}
    for name in sorted(randomize):
        spec = randomize[name]
        if name not in RANDOMIZABLE:
            raise ConfigError(
                f"TelescopicCraneEnv.randomize: unknown parameter {name!r}; valid names: "
                f"{', '.join(RANDOMIZABLE)}."
            )
        try:
            if isinstance(spec, int | float) and not isinstance(spec, bool):
                lo, hi = -float(spec), float(spec)
                if spec < 0:
                    raise ValueError
            else:
                lo, hi = (float(v) for v in spec)
        except (TypeError, ValueError):
            raise ConfigError(
                f"TelescopicCraneEnv.randomize[{name!r}]: expected a relative half-width r >= 0 "
                f"(changes uniform on [-r, r]) or a pair (lo, hi), got {spec!r}."
            ) from None
        if not (math.isfinite(lo) and math.isfinite(hi) and -1.0 < lo <= hi):
            raise ConfigError(
                f"TelescopicCraneEnv.randomize[{name!r}]: expected finite -1 < lo <= hi, got "
                f"({lo}, {hi}); the changes are relative (+0.5 = +50 %, -1 would zero it)."
            )
        for c in (lo, hi):
            try:
                replace(base, **{name: getattr(base, name) * (1.0 + c)})
            except ConfigError as exc:
                raise ConfigError(
                    f"TelescopicCraneEnv.randomize[{name!r}] = ({lo}, {hi}) reaches an invalid "
                    f"value: {exc}"
                ) from None
        out[name] = (lo, hi)
    return out


def disturbance_of(scn: Scenario) -> str:
    """The ``disturbance`` name of a scenario's wind and faults (``"faults"`` for faults alone)."""
    return {
        (False, False): "none",
        (True, False): "wind",
        (True, True): "wind+faults",
        (False, True): "faults",
    }[(scn.wind is not None, scn.faults is not None)]


def _period(v: object) -> float:
    cp = positive_real("control_period", v, "give the time between actions in seconds.")
    if not TS_RANGE[0] <= cp <= TS_RANGE[1]:
        raise ConfigError(
            f"TelescopicCraneEnv.control_period: expected {TS_RANGE[0]:g} s <= control_period "
            f"<= {TS_RANGE[1]:g} s (the range of a scenario's Ts), got {cp!r}."
        )
    return cp


def _substeps(v: object) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
        raise ConfigError(f"TelescopicCraneEnv.substeps: expected an integer >= 1, got {v!r}.")
    if v > MAX_SUBSTEPS:
        raise ConfigError(
            f"TelescopicCraneEnv.substeps: expected at most {MAX_SUBSTEPS} RK4 steps per "
            f"control period (10 gives the paper's 1 ms step), got {v!r}."
        )
    return int(v)


def _n_steps(t_end: float, cp: float) -> int:
    """Steps of an episode: ``t_end / control_period``, which must be a whole number."""
    n = round(t_end / cp)
    if n < 1 or abs(n * cp - t_end) > 1e-9 * t_end:
        raise ConfigError(
            f"TelescopicCraneEnv.t_end: expected a whole multiple of control_period = "
            f"{cp:g} s, got t_end = {t_end:g} s ({t_end / cp:g} periods); round t_end to "
            f"{max(n, 1) * cp:g} s."
        )
    return int(n)


def _check_supported(scn: Scenario) -> None:
    """Refuse the scenario features an environment does not model (one line each)."""
    where = "TelescopicCraneEnv.scenario"
    if scn.mode != "sampled":
        raise ConfigError(
            f"{where}: expected mode='sampled' (an agent acts at samples, its input held), got "
            f"mode={scn.mode!r}."
        )
    if scn.sensor_noise.active:
        raise ConfigError(
            f"{where}: sensor noise is not applied to observations; give a scenario without "
            "sensor_noise (add noise with a gymnasium ObservationWrapper)."
        )
    if scn.limits is not None:
        raise ConfigError(
            f"{where}: actuator limits are not applied to actions; give a scenario with "
            "limits=None (the action space already bounds the inputs)."
        )


def env_scenario(
    scenario: Scenario | None,
    params: CraneParams | None,
    options: ModelOptions | None,
    control_period: float | None,
    substeps: int | None,
    t_end: float | None,
    disturbance: str | None,
) -> tuple[Scenario, int]:
    """The scenario an environment runs and its number of steps, arguments checked.

    ``scenario`` None: ``paper_scenario(disturbance, Ts=control_period, substeps, t_end)`` with
    :data:`DEFAULTS` for the arguments not given, ``params`` as plant and nominal model and
    ``options`` as model readings. Else the arguments given replace the scenario's fields
    (``params`` both ``plant`` and ``nominal``; ``disturbance`` its wind and faults). The
    scenario's controller is not used: the agent is the controller.
    """
    if scenario is not None and not isinstance(scenario, Scenario):
        raise ConfigError(
            "TelescopicCraneEnv.scenario: expected a telecrane.scenario.Scenario or None "
            f"(paper_scenario(...) builds one), got {type(scenario).__name__}."
        )
    for name, v, cls in (("params", params, CraneParams), ("options", options, ModelOptions)):
        if v is not None and not isinstance(v, cls):
            raise ConfigError(
                f"TelescopicCraneEnv.{name}: expected a {cls.__name__} or None, got "
                f"{type(v).__name__}."
            )
    if scenario is not None:  # the scenario's values where an argument is not given
        fallback = {"control_period": scenario.Ts, "substeps": scenario.substeps}
        fallback["t_end"] = scenario.t_end
    else:
        fallback = DEFAULTS
    cp = _period(fallback["control_period"] if control_period is None else control_period)
    m = _substeps(fallback["substeps"] if substeps is None else substeps)
    horizon = positive_real(
        "t_end",
        fallback["t_end"] if t_end is None else t_end,
        "give the episode length in seconds.",
    )
    n = _n_steps(horizon, cp)
    dist = None if disturbance is None else choice("disturbance", disturbance, DISTURBANCES)
    if scenario is None:
        p = CraneParams() if params is None else params
        scn = paper_scenario(
            disturbance=dist or DEFAULTS["disturbance"],
            Ts=cp,
            substeps=m,
            t_end=horizon,
            nominal=p,
            plant=p,
            model_options=ModelOptions() if options is None else options,
        )
    else:
        changes: dict[str, object] = {"Ts": cp, "substeps": m, "t_end": horizon, "store_every": 1}
        if params is not None:
            changes.update(nominal=params, plant=params, uncertainty={})
        if options is not None:
            changes["model_options"] = options
        if dist is not None:
            changes["wind"] = WindPulse() if dist in ("wind", "wind+faults") else None
            changes["faults"] = ActuatorFaults() if dist == "wind+faults" else None
        scn = replace(scenario, **changes)
    _check_supported(scn)
    return scn, n
