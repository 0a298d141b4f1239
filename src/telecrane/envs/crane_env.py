"""A Gymnasium environment for the telescopic boom crane (Liebherr LTF 1060) of Tuan & Duong 2022.

The environment is a thin adapter: the physics is :class:`telecrane.crane.CraneModel` and its
compiled kernels (:mod:`telecrane.crane.kernels`), the disturbances are those of
:mod:`telecrane.disturbances` (wind pulse (62), actuator faults (8), relative parameter
changes), the scenario (initial state, target) is :mod:`telecrane.crane.scenario` (Section 4.1),
and the drawing is :func:`telecrane.crane.drawing.draw_crane`. This module only maps actions to
inputs, integrates the plant over one control period (RK4 with a zero-order hold, the scheme
the project's simulator uses in its sampled-data mode) and computes observations and rewards.

``gymnasium`` is an optional dependency (``pip install "telecrane[gym]"``); matplotlib is only
imported when a frame is rendered.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields, replace
from typing import Any, ClassVar

import numba
import numpy as np

from telecrane.crane import kernels as _k
from telecrane.crane.model import STATE_NAMES, CraneModel
from telecrane.crane.params import CraneParams, ModelOptions
from telecrane.crane.scenario import initial_state, target
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.errors import ConfigError
from telecrane.plant import (
    EXTENSION,
    NONFINITE,
    OK,
    PSI_LOW,
    ROPE,
    check_bounds_nb,
    rk4_step_nb,
    work_array,
)
from telecrane.plant import THETA as THETA_CODE

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "telecrane.envs needs Gymnasium, an optional dependency; install it with "
        '`pip install "telecrane[gym]"` (or `pip install gymnasium`).'
    ) from exc

__all__ = [
    "ABSOLUTE_HIGH",
    "ABSOLUTE_LOW",
    "ACTION_MODES",
    "DISTURBANCES",
    "EFFORT_WEIGHT",
    "ENV_ID",
    "ERROR_SCALE",
    "OBSERVATIONS",
    "OBS_CLIP",
    "OBS_NAMES",
    "OBS_SCALE",
    "OBS_UNITS",
    "RANDOMIZABLE",
    "RATE_SCALE",
    "RENDER_MODES",
    "RESIDUAL_SCALE",
    "TERMINATION_COST_RATE",
    "TelescopicCraneEnv",
]

ENV_ID = "telecrane/TelescopicCrane-v0"
"""The id under which :mod:`telecrane.envs` registers :class:`TelescopicCraneEnv`."""

DISTURBANCES = ("none", "wind", "wind+faults")
"""Valid values of ``disturbance`` (those of ``telecrane.scenario.paper_scenario``)."""
ACTION_MODES = ("residual", "absolute")
"""Valid values of ``action_mode``."""
RENDER_MODES = (None, "rgb_array")
"""Valid values of ``render_mode``."""

RESIDUAL_SCALE = np.array([2.0e4, 5.0e4, 1.0e3])
"""Input per unit action in ``action_mode='residual'``: [Mh N m, Fl N, Fe N]."""
ABSOLUTE_LOW = np.array([-5.0e4, 0.0, -1.0e4])
"""Input at action -1 in ``action_mode='absolute'``: [Mh N m, Fl N, Fe N]."""
ABSOLUTE_HIGH = np.array([5.0e4, 6.0e6, 5.0e4])
"""Input at action +1 in ``action_mode='absolute'``: [Mh N m, Fl N, Fe N]."""

ERROR_SCALE = np.array([10.0, 0.5, 1.0, 2.0, 0.1])
"""Error scales of the tracking cost [phi rad, psi rad, q m, s m, theta rad]."""
EFFORT_WEIGHT = 0.01
"""Weight of the control-effort term sum(a_i^2) of the reward [1/s]."""
TERMINATION_COST_RATE = 100.0
"""Cost per second of episode time lost by a divergence [1/s] (added once on termination)."""

S_MIN = 0.1
"""Rope length s [m] at or below which an episode terminates."""
THETA_MAX = math.radians(60.0)
"""|theta| [rad] beyond which an episode terminates."""
PSI_MIN = 0.0
"""Luff angle psi [rad] below which an episode terminates."""
PSI_MAX = math.radians(85.0)
"""Luff angle psi [rad] above which an episode terminates."""
Q_MIN, Q_MAX = -9.0, 50.0
"""Extension bounds [m]: the boom tip at the pivot (L = 0) and a runaway (as the simulator's
``DivergenceBounds``)."""

OBS_NAMES = (
    "e_phi", "e_psi", "e_q", "e_s", "e_theta",
    "phi_dot", "psi_dot", "q_dot", "s_dot", "theta_dot", "time_fraction",
)  # fmt: skip
"""Names of the 11 observation entries."""
OBS_UNITS = ("rad", "rad", "m", "m", "rad", "rad/s", "rad/s", "m/s", "m/s", "rad/s", "-")
"""Units of the 11 observation entries."""
OBSERVATIONS = ("raw", "normalized")
"""Valid values of ``observation``."""
RATE_SCALE = np.array([5.0, 0.1, 0.2, 0.5, 0.05])
"""Rate scales of the normalised observation [phi_dot rad/s, psi_dot rad/s, q_dot m/s, s_dot m/s,
theta_dot rad/s]: about the largest rates of the NFOC and SMC paper runs (5.4, 0.09, 0.17, 0.58,
0.04 with wind and faults)."""
OBS_SCALE = np.concatenate([ERROR_SCALE, RATE_SCALE, [1.0]])
"""Divisors of the 11 observation entries with ``observation="normalized"``: the reward's
``ERROR_SCALE`` for the errors, ``RATE_SCALE`` for the rates, 1 for the time fraction."""
OBS_CLIP = 10.0
"""Normalised observations are clipped to [-OBS_CLIP, OBS_CLIP] (the space's bounds)."""

RANDOMIZABLE = tuple(
    f.name for f in fields(CraneParams) if f.name not in ("phi0", "psi0", "q0", "s0")
)
"""CraneParams fields that ``randomize`` accepts (those of ``ParameterUncertainty``)."""


# --------------------------------------------------------------------------- compiled path
@numba.njit(cache=True)
def _advance_nb(p, pw, pf, t0, x, u, h, substeps, bounds, work):
    """Integrate x in place over ``substeps`` RK4 steps of size h with the input u held.

    ``work`` is the (8, 10) scratch array of :func:`telecrane.plant.rk4_step_nb`. Returns
    (code, substeps done): the integration stops after the first substep whose end state
    violates the bounds (code != 0, a :mod:`telecrane.plant` reason code).
    """
    for j in range(substeps):
        rk4_step_nb(p, pw, pf, t0 + j * h, x, u, h, work)
        code = check_bounds_nb(x, bounds)
        if code != 0:
            return code, j + 1
    return 0, substeps


# --------------------------------------------------------------------------- validation
def _user_x0(value: Any) -> np.ndarray:
    """``reset(options={"x0": ...})`` checked as user input: 10 finite numbers, else one line.

    (The model's own state check assumes a state computed by a simulation, so its message
    would blame an earlier divergence.)
    """
    from telecrane.validation import is_number, short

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


def _positive_real(name: str, v: Any, hint: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
        raise ConfigError(
            f"TelescopicCraneEnv.{name}: expected a finite number > 0, got {v!r}; {hint}"
        )
    return float(v)


def _choice(name: str, v: Any, valid: tuple) -> Any:
    if v not in valid:
        raise ConfigError(f"TelescopicCraneEnv.{name}: expected one of {list(valid)}, got {v!r}.")
    return v


def _check_randomize(randomize: Any, base: CraneParams) -> dict[str, tuple[float, float]]:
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


# --------------------------------------------------------------------------- the environment
class TelescopicCraneEnv(gym.Env):
    r"""Bring the telescopic boom crane from the start to the target configuration of Section 4.1.

    ## Description
    The 5-DOF crane of Tuan & Duong 2022 (:class:`telecrane.crane.CraneModel`, eqs. 1-5 with
    the corrections of the project's specification): a hoisting drum, a luffing boom and a
    telescopic boom section are actuated; the rope length and the payload swing are not.
    The task of the paper: luff the boom from 30 to 60 deg, extend it from 0.70 to 1.5 m and
    hoist the payload from a 5.03 m to a 3 m rope, with the swing kept near zero, optionally
    under the wind pulse (62) on 20 <= t < 25 s and the actuator faults (8) from 25, 30 and
    32 s (``disturbance``), and with randomly perturbed plant parameters (``randomize``).

    ## State (physical, ``info["x"]``)
    ==========  ===============================  =====  ==========================================
    entry       meaning                          unit   sign convention / range
    ==========  ===============================  =====  ==========================================
    phi         hoisting-drum angle              rad    > 0 winds the rope in; 0 at the start
    psi         boom luff above the horizontal   rad    30 deg at the start; kept in [0, 85 deg]
    q           boom extension                   m      > 0 extends; 0.699 m at the start
    s           rope length, tip to payload      m      5.026 m at the start; kept > 0.1 m
    theta       payload swing from the vertical  rad    > 0 outward (away from the pivot);
                                                        kept in [-60, 60 deg]
    \*_dot      the five rates                   /s     same signs
    ==========  ===============================  =====  ==========================================

    ## Observation Space
    ``Box(11,)`` float32: ``[e (5), dq (5), tau]`` with the tracking errors
    ``e = q - qd = [e_phi rad, e_psi rad, e_q m, e_s m, e_theta rad]``, the rates
    ``dq = [phi_dot rad/s, psi_dot rad/s, q_dot m/s, s_dot m/s, theta_dot rad/s]`` and the
    time fraction ``tau = k / n_steps`` in [0, 1]. The target is
    ``qd = [18.26 rad, 60 deg, 1.5 m, 3 m, 0]`` (``target(plant, "consistent")``: the rope is at
    its rest stretch at qd), so the first observation is about
    ``[-18.26, -0.524, -0.801, 2.026, 0, 0, 0, 0, 0, 0, 0]``. The errors and rates are not
    normalised; their space bounds are +-float32 max (unbounded; the termination bounds
    confine ``e_psi`` to ``[-60 deg, 25 deg]`` and ``e_theta`` to ``[-60 deg, 60 deg]`` up to
    the last observation of a terminated episode, whose non-finite entries, if any, read 0).
    With ``observation="normalized"`` each entry is divided by its scale ``OBS_SCALE`` (errors
    by the reward's ``ERROR_SCALE = [10 rad, 0.5 rad, 1 m, 2 m, 0.1 rad]``, rates by
    ``RATE_SCALE = [5 rad/s, 0.1 rad/s, 0.2 m/s, 0.5 m/s, 0.05 rad/s]``) and clipped to
    ``[-10, 10]``, the bounds of the space (the first observation is then about
    ``[-1.83, -1.05, -0.80, 1.01, 0, ...]``); the reward is the same in both forms.

    ## Action Space
    ``Box(-1, 1, (3,))`` float32, actions outside are clipped to [-1, 1]. With
    ``action_mode="residual"`` (default) the held input over one control period is
    ``u = u_hold(x) + RESIDUAL_SCALE * a`` with ``RESIDUAL_SCALE = [2e4 N m, 5e4 N, 1e3 N]``
    and ``u_hold(x) = L_nom(q, 0) / Jua(q)`` the static holding input of the *nominal* model at
    the current configuration (gravity, springs and rope pre-tension of eqs. 12-13; no damping
    or Coriolis terms), so that ``a = 0`` holds a crane at rest where it is. With
    ``action_mode="absolute"``, ``u = ABSOLUTE_LOW + (a + 1) / 2 (ABSOLUTE_HIGH - ABSOLUTE_LOW)``
    with the ranges Mh in [-5e4, 5e4] N m, Fl in [0, 6e6] N, Fe in [-1e4, 5e4] N (they cover
    the holding inputs at the start, 294 N m / 2.2e5 N / 8.1e3 N, and at the target,
    ~330 N m / 5.4e6 N / 3.7e4 N).

    ## Dynamics
    Per ``step`` the input is held (zero-order hold) while the true plant, with the wind and
    faults of ``disturbance``, is integrated by ``substeps`` classical RK4 steps of size
    ``control_period / substeps`` (compiled kernels; by default 10 steps of 1 ms, the paper's
    integration step). The faults see the held input; ``t_k = k * control_period``.

    ## Rewards
    ``r = -control_period * (sum_i (e_i / ERROR_SCALE_i)^2 + EFFORT_WEIGHT * sum_j a_j^2)``
    evaluated after the step, ``ERROR_SCALE = [10 rad, 0.5 rad, 1 m, 2 m, 0.1 rad]``,
    ``EFFORT_WEIGHT = 0.01`` (a, the clipped action). The return approximates minus the
    integral of the cost over time, independent of ``control_period``; holding still at the
    start costs about 6.1 per second. A terminating step adds
    ``-TERMINATION_COST_RATE * (t_end - t)`` with ``TERMINATION_COST_RATE = 100`` per second,
    so ending the episode early by diverging does not pay (the tracking term of that step is
    dropped if the state is non-finite).

    ## Starting State
    ``initial_state(plant)`` of Section 4.1: at rest in the plant's own static equilibrium
    (``x0 = [0, pi/6, 1 - q_bar, 5 + s_bar, 0, 0...]``). ``reset(options={"x0": x})`` starts
    from a given physical state (10,) instead. Randomised parameters are drawn at every reset
    from ``self.np_random`` (seeded by ``reset(seed=...)``).

    ## Episode End
    ``terminated`` when, after any RK4 substep, the state is non-finite, the rope length is
    ``s <= 0.1 m``, ``|theta| > 60 deg`` or ``psi`` leaves ``[0, 85 deg]``;
    ``info["status"]`` says which. ``truncated`` at ``t = t_end`` (``n_steps = t_end /
    control_period`` steps). Calling ``step`` after the end raises ``RuntimeError``.

    ## Info
    ``t`` [s], ``x`` (10,) the physical state, ``u`` (3,) the input held over the step
    [N m, N, N] (at reset: the input a zero action would apply), ``status``
    ("ok", "time limit" or "diverged: ..."); at reset also ``ref`` (qd, (5,)) and
    ``plant_params`` (dict of the plant's CraneParams).

    ## Arguments
    params
        Nominal parameters (:class:`CraneParams`, Table 1 by default): the plant before
        randomisation and the model behind ``u_hold``.
    options
        Readings of the paper (:class:`ModelOptions`).
    control_period
        Time between actions [s] (> 0; default 0.01).
    substeps
        RK4 steps per control period (integer >= 1; default 10).
    t_end
        Episode length [s], a whole multiple of ``control_period`` (default 45, the paper's).
    disturbance
        "none", "wind" (pulse (62) on 20 <= t < 25 s) or "wind+faults" (plus the faults (8)
        from 25, 30 and 32 s), applied to the plant only.
    randomize
        None or ``{name: r | (lo, hi)}``: relative changes of CraneParams fields drawn
        uniformly at each reset (``r`` means ``(-r, r)``; +1.0 = +100 %), e.g.
        ``{"mp": (-0.5, 1.0), "bp": 0.2}`` spans the paper's Section 4.3 cases.
    action_mode
        "residual" or "absolute" (see Action Space).
    render_mode
        None or "rgb_array" (a matplotlib drawing of the crane, :meth:`render`).
    observation
        "raw" (SI units, unbounded; default) or "normalized" (scaled and clipped; see
        Observation Space).

    ## Version History
    * v0: first version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        params: CraneParams | None = None,
        options: ModelOptions | None = None,
        control_period: float = 0.01,
        substeps: int = 10,
        t_end: float = 45.0,
        disturbance: str = "none",
        randomize: Mapping[str, Any] | None = None,
        action_mode: str = "residual",
        render_mode: str | None = None,
        observation: str = "raw",
    ) -> None:
        params = CraneParams() if params is None else params
        options = ModelOptions() if options is None else options
        if not isinstance(params, CraneParams):
            raise ConfigError(
                f"TelescopicCraneEnv.params: expected a CraneParams or None, got "
                f"{type(params).__name__}."
            )
        if not isinstance(options, ModelOptions):
            raise ConfigError(
                f"TelescopicCraneEnv.options: expected a ModelOptions or None, got "
                f"{type(options).__name__}."
            )
        self.control_period = _positive_real(
            "control_period", control_period, "give the time between actions in seconds."
        )
        if isinstance(substeps, bool) or not isinstance(substeps, int | np.integer) or substeps < 1:
            raise ConfigError(
                f"TelescopicCraneEnv.substeps: expected an integer >= 1, got {substeps!r}."
            )
        self.substeps = int(substeps)
        self.t_end = _positive_real("t_end", t_end, "give the episode length in seconds.")
        n = round(self.t_end / self.control_period)
        if n < 1 or abs(n * self.control_period - self.t_end) > 1e-9 * self.t_end:
            raise ConfigError(
                f"TelescopicCraneEnv.t_end: expected a whole multiple of control_period = "
                f"{self.control_period:g} s, got t_end = {self.t_end:g} s "
                f"({self.t_end / self.control_period:g} periods); round t_end to "
                f"{max(n, 1) * self.control_period:g} s."
            )
        self.n_steps = int(n)
        self.disturbance = _choice("disturbance", disturbance, DISTURBANCES)
        self.action_mode = _choice("action_mode", action_mode, ACTION_MODES)
        self.render_mode = _choice("render_mode", render_mode, RENDER_MODES)
        self.observation = _choice("observation", observation, OBSERVATIONS)
        self.params = params
        self.model_options = options
        self.randomize = _check_randomize(randomize, params)
        self.metadata = {
            "render_modes": ["rgb_array"],
            "render_fps": max(1, round(1.0 / self.control_period)),
        }

        self.nominal = CraneModel(params, options)
        self._p_nom = self.nominal.packed
        self._wind = WindPulse() if disturbance in ("wind", "wind+faults") else WindPulse.none()
        self._faults_base = ActuatorFaults() if disturbance == "wind+faults" else None
        self._bounds = np.array([THETA_MAX, PSI_MIN, PSI_MAX, S_MIN, Q_MIN, Q_MAX])  # plant layout

        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float32)
        big = np.finfo(np.float32).max  # unbounded entries (the CartPole convention)
        low = np.full(11, -big, dtype=np.float32)
        high = np.full(11, big, dtype=np.float32)
        if self.observation == "normalized":
            low[:], high[:] = -OBS_CLIP, OBS_CLIP
        low[10], high[10] = 0.0, 1.0
        self.observation_space = spaces.Box(low, high, dtype=np.float32)

        # episode state (set by reset)
        self.plant: CraneModel | None = None
        self.ref: np.ndarray | None = None
        self._x: np.ndarray | None = None
        self._k = 0
        self._done = False
        self._work = work_array()
        self._red = (np.zeros((3, 3)), np.zeros(3), np.zeros(3))
        self._fig: Any = None

    # ------------------------------------------------------------------ inputs
    def hold_input(self, x: np.ndarray) -> np.ndarray:
        """u_hold(x) (3,) = L_nom(q, 0) / Jua(q) of the nominal model [N m, N, N]."""
        Meq, Lnom, Jua = self._red
        _k.reduced_nb(
            self._p_nom, np.ascontiguousarray(x[:5], dtype=np.float64), np.zeros(5), Meq, Lnom, Jua
        )
        return Lnom / Jua

    def action_to_input(self, x: np.ndarray, action: Any) -> np.ndarray:
        """The physical input u (3,) [N m, N, N] that ``action`` (clipped) applies at state x."""
        a = self._check_action(action)
        return self._input(x, a)

    def _input(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        if self.action_mode == "residual":
            return self.hold_input(x) + RESIDUAL_SCALE * a
        return ABSOLUTE_LOW + 0.5 * (a + 1.0) * (ABSOLUTE_HIGH - ABSOLUTE_LOW)

    @staticmethod
    def _check_action(action: Any) -> np.ndarray:
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ConfigError(
                f"TelescopicCraneEnv.step: expected an action of 3 numbers in [-1, 1], got "
                f"{action!r}."
            ) from None
        if a.shape != (3,):
            raise ConfigError(
                f"TelescopicCraneEnv.step: expected an action of shape (3,), got shape {a.shape}."
            )
        if not np.all(np.isfinite(a)):
            raise ConfigError(
                f"TelescopicCraneEnv.step: expected a finite action, got {a.tolist()}."
            )
        return np.clip(a, -1.0, 1.0)

    # ------------------------------------------------------------------ gym API
    @property
    def state(self) -> np.ndarray:
        """The physical state x (10,) (a copy); see the class docstring."""
        if self._x is None:
            raise RuntimeError("TelescopicCraneEnv: call reset() before reading the state.")
        return self._x.copy()

    @property
    def t(self) -> float:
        """Time of the current sample [s]."""
        return self._k * self.control_period

    def _obs(self) -> np.ndarray:
        assert self._x is not None and self.ref is not None
        o = np.empty(11)
        o[:5] = self._x[:5] - self.ref
        o[5:10] = self._x[5:]
        o[10] = self._k / self.n_steps
        if self.observation == "normalized":
            o = np.clip(o / OBS_SCALE, -OBS_CLIP, OBS_CLIP)  # NaN stays NaN (read as 0 in step)
        return o.astype(np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``options`` may hold ``"x0"``, a physical start state (10,)."""
        super().reset(seed=seed)
        options = {} if options is None else dict(options)
        unknown = sorted(set(options) - {"x0"})
        if unknown:
            raise ConfigError(
                f"TelescopicCraneEnv.reset: unknown option(s) {unknown}; valid: ['x0']."
            )
        plant_params = self.params
        if self.randomize:
            new = {}
            for name, (lo, hi) in self.randomize.items():  # sorted keys: reproducible draws
                c = float(self.np_random.uniform(lo, hi))
                new[name] = getattr(self.params, name) * (1.0 + c)
            try:
                plant_params = replace(self.params, **new)
            except ConfigError as exc:
                raise ConfigError(
                    f"TelescopicCraneEnv.reset: the randomised parameters are invalid ({exc}); "
                    "narrow the ranges of `randomize`."
                ) from None
        self.plant = CraneModel(plant_params, self.model_options)
        self._p = self.plant.packed
        self._pw = self._wind.packed
        faults = self._faults_base if self._faults_base is not None else ActuatorFaults.none()
        self._pf = faults.for_model(self.plant).packed
        self.ref = target(plant_params, "consistent", spring_ref=self.model_options.spring_ref)
        if "x0" in options:
            x0 = self.plant._check_x(_user_x0(options["x0"])).copy()
            code = int(check_bounds_nb(x0, self._bounds))
            if code != OK:
                raise ConfigError(
                    f"TelescopicCraneEnv.reset: options['x0'] is outside the episode bounds: "
                    f"{self._reason(code, x0)}."
                )
        else:
            x0 = initial_state(plant_params)
        self._x = x0
        self._k = 0
        self._done = False
        info = {
            "t": 0.0,
            "x": x0.copy(),
            "u": self._input(x0, np.zeros(3)),
            "status": "ok",
            "ref": self.ref.copy(),
            "plant_params": {f.name: getattr(plant_params, f.name) for f in fields(plant_params)},
        }
        return self._obs(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold the input of ``action`` for one control period; see the class docstring."""
        if self._x is None:
            raise RuntimeError("TelescopicCraneEnv.step: call reset() before step().")
        if self._done:
            raise RuntimeError(
                "TelescopicCraneEnv.step: the episode has ended (terminated or truncated); "
                "call reset() to start a new one."
            )
        a = self._check_action(action)
        u = self._input(self._x, a)
        h = self.control_period / self.substeps
        t0 = self._k * self.control_period
        x = self._x.copy()
        try:
            code, done = _advance_nb(
                self._p, self._pw, self._pf, t0, x, u, h, self.substeps, self._bounds, self._work
            )
        except ZeroDivisionError:  # s reached 0 inside one substep
            x[:] = np.nan
            code, done = NONFINITE, self.substeps
        code = int(code)
        self._x = x
        self._k += 1
        t = self._k * self.control_period if done == self.substeps else t0 + done * h
        terminated = code != OK
        truncated = not terminated and self._k >= self.n_steps
        self._done = terminated or truncated
        e = (x[:5] - self.ref) / ERROR_SCALE
        tracking = float(e @ e)
        if not math.isfinite(tracking):
            tracking = 0.0
        reward = -self.control_period * (tracking + EFFORT_WEIGHT * float(a @ a))
        if terminated:
            reward -= TERMINATION_COST_RATE * max(self.t_end - t, 0.0)
            status = "diverged: " + self._reason(code, x)
        else:
            status = "time limit" if truncated else "ok"
        obs = self._obs()
        if not np.all(np.isfinite(obs)):
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
        info = {"t": t, "x": x.copy(), "u": u, "status": status}
        return obs, float(reward), terminated, truncated, info

    @staticmethod
    def _reason(code: int, x: np.ndarray) -> str:
        if code == NONFINITE:
            bad = [STATE_NAMES[i] for i in range(10) if not math.isfinite(x[i])]
            return f"non-finite state ({', '.join(bad) or 'division by zero'})"
        if code == ROPE:
            return f"rope length s = {x[3]:.6g} m <= {S_MIN:g} m"
        if code == THETA_CODE:
            return f"swing |theta| = {abs(math.degrees(x[4])):.4g} deg > 60 deg"
        if code == PSI_LOW:
            return f"luff psi = {math.degrees(x[1]):.4g} deg < 0 deg"
        if code == EXTENSION:
            return f"boom extension q = {x[2]:.6g} m outside [{Q_MIN:g}, {Q_MAX:g}] m"
        return f"luff psi = {math.degrees(x[1]):.4g} deg > 85 deg"

    # ------------------------------------------------------------------ rendering
    def render(self) -> np.ndarray | None:
        """An (H, W, 3) uint8 frame of the crane (``render_mode="rgb_array"``), else None."""
        if self.render_mode is None:
            gym.logger.warn(
                "TelescopicCraneEnv.render: no render_mode was given; construct the env with "
                'render_mode="rgb_array" to get frames.'
            )
            return None
        if self._x is None:
            raise RuntimeError("TelescopicCraneEnv.render: call reset() before render().")
        try:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure
        except ImportError as exc:  # pragma: no cover - matplotlib is a dependency
            raise ImportError("rendering needs matplotlib: `pip install matplotlib`.") from exc
        from telecrane.crane.drawing import draw_crane

        if self._fig is None:
            fig = Figure(figsize=(6.4, 4.8), dpi=100)
            FigureCanvasAgg(fig)
            self._fig = (fig, fig.add_subplot(1, 1, 1))
        fig, ax = self._fig
        ax.clear()
        x = self._x if np.all(np.isfinite(self._x)) else np.nan_to_num(self._x)
        t = self.t
        wind_on = self.disturbance != "none" and self._wind.t_on <= t < self._wind.t_off
        draw_crane(self.plant.params, x[:5], ax=ax, annotate=False, wind=wind_on)
        ax.set_xlim(-4.5, 15.0)
        ax.set_ylim(-8.0, 13.0)
        ax.set_title(f"t = {t:6.2f} s   " + ax.get_title(), fontsize=9)
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        """Release the rendering figure."""
        self._fig = None

    def __getstate__(self) -> dict[str, Any]:
        d = self.__dict__.copy()
        d["_fig"] = None  # matplotlib figures are recreated on demand
        return d
