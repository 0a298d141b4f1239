"""A Gymnasium environment for the telescopic boom crane (Liebherr LTF 1060) of Tuan & Duong 2022.

The environment is a thin adapter built from a :class:`telecrane.scenario.Scenario`: the physics
is :class:`telecrane.crane.CraneModel` stepped by the simulator's disturbed-plant kernel
(:func:`telecrane.simulation.plant.advance_checked_nb`, RK4 with a zero-order hold, the scheme
of the sampled-data mode), the disturbances are the scenario's (wind pulse (62), actuator
faults (8), relative parameter changes), the initial state and target are the scenario's
(Section 4.1 by default), the termination reasons are
:class:`telecrane.simulation.Divergence`, and the drawing is
:func:`telecrane.crane.drawing.draw_crane`. This module only maps actions to inputs and
computes observations and rewards; :mod:`telecrane.envs.constants` holds its scales.

``gymnasium`` is an optional dependency (``pip install "telecrane[gym]"``); matplotlib is only
imported when a frame is rendered.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import fields, replace
from typing import Any, ClassVar

import numpy as np

from telecrane.crane import kernels as _k
from telecrane.crane.model import CraneModel
from telecrane.crane.params import CraneParams, ModelOptions
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.envs._checks import (
    check_randomize,
    choice,
    disturbance_of,
    env_scenario,
    user_x0,
)
from telecrane.envs.constants import (
    ABSOLUTE_HIGH,
    ABSOLUTE_LOW,
    ACTION_MODES,
    DISTURBANCES,
    EFFORT_WEIGHT,
    ENV_ID,
    ERROR_SCALE,
    OBS_CLIP,
    OBS_NAMES,
    OBS_SCALE,
    OBS_UNITS,
    OBSERVATIONS,
    PSI_MAX,  # noqa: F401 (the former module constant)
    PSI_MIN,  # noqa: F401 (the former module constant)
    Q_MAX,  # noqa: F401 (the former module constant)
    Q_MIN,  # noqa: F401 (the former module constant)
    RANDOMIZABLE,
    RATE_SCALE,
    RENDER_MODES,
    RESIDUAL_SCALE,
    S_MIN,  # noqa: F401 (the former module constant)
    TERMINATION_COST_RATE,
    THETA_MAX,  # noqa: F401 (the former module constant)
    EpisodeLimits,
)
from telecrane.errors import ConfigError
from telecrane.scenario import Scenario
from telecrane.simulation.divergence import Divergence, check_bounds_nb, episode_reason
from telecrane.simulation.plant import advance_checked_nb, work_array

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
    "EpisodeLimits",
    "TelescopicCraneEnv",
]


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
    (``x0 = [0, pi/6, 1 - q_bar, 5 + s_bar, 0, 0...]``), or the scenario's ``x0``.
    ``reset(options={"x0": x})`` starts from a given physical state (10,) instead. Randomised
    parameters are drawn at every reset from ``self.np_random`` (seeded by ``reset(seed=...)``).

    ## Episode End
    ``terminated`` when, after any RK4 substep, the state is non-finite, the rope length is
    ``s <= 0.1 m``, ``|theta| > 60 deg``, ``psi`` leaves ``[0, 85 deg]`` (the
    :class:`EpisodeLimits`) or ``q`` leaves the scenario's ``[q_min, q_max]``;
    ``info["status"]`` says which (a :class:`~telecrane.simulation.Divergence` reason).
    ``truncated`` at ``t = t_end`` (``n_steps = t_end / control_period`` steps). Calling
    ``step`` after the end raises ``RuntimeError``.

    ## Info
    ``t`` [s], ``x`` (10,) the physical state, ``u`` (3,) the input held over the step
    [N m, N, N] (at reset: the input a zero action would apply), ``status``
    ("ok", "time limit" or "diverged: ..."); at reset also ``ref`` (qd, (5,)) and
    ``plant_params`` (dict of the plant's CraneParams).

    ## Arguments
    scenario
        The :class:`telecrane.scenario.Scenario` the environment runs (keyword only): true
        plant and nominal model, model readings, control period ``Ts``, RK4 ``substeps``,
        horizon ``t_end``, wind and faults, initial state and target (None: the paper's), and
        divergence bounds. Its controller is not used (the agent is the controller); sensor
        noise, actuator limits and the continuous mode are refused. None (default):
        ``paper_scenario(disturbance=..., Ts=0.01, substeps=10, t_end=45)``. The arguments
        below that are given replace the scenario's fields.
    params
        Nominal parameters (:class:`CraneParams`, Table 1 by default): the plant before
        randomisation and the model behind ``u_hold`` (with a scenario: its ``plant`` and
        ``nominal``).
    options
        Readings of the paper (:class:`ModelOptions`).
    control_period
        Time between actions [s] (1e-6 <= control_period <= 1; default 0.01): the scenario's
        ``Ts``.
    substeps
        RK4 steps per control period (integer >= 1; default 10).
    t_end
        Episode length [s], a whole multiple of ``control_period`` (default 45, the paper's).
    disturbance
        "none" (default), "wind" (pulse (62) on 20 <= t < 25 s) or "wind+faults" (plus the
        faults (8) from 25, 30 and 32 s), applied to the plant only.
    randomize
        None or ``{name: r | (lo, hi)}``: relative changes of CraneParams fields of the plant
        drawn uniformly at each reset (``r`` means ``(-r, r)``; +1.0 = +100 %), e.g.
        ``{"mp": (-0.5, 1.0), "bp": 0.2}`` spans the paper's Section 4.3 cases.
    action_mode
        "residual" or "absolute" (see Action Space).
    render_mode
        None or "rgb_array" (a matplotlib drawing of the crane, :meth:`render`).
    observation
        "raw" (SI units, unbounded; default) or "normalized" (scaled and clipped; see
        Observation Space).
    episode_limits
        The termination limits (:class:`EpisodeLimits`, keyword only; default: rope 0.1 m,
        swing 60 deg, luff in [0, 85 deg]) that tighten the scenario's divergence bounds.

    ## Version History
    * v0: first version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        params: CraneParams | None = None,
        options: ModelOptions | None = None,
        control_period: float | None = None,
        substeps: int | None = None,
        t_end: float | None = None,
        disturbance: str | None = None,
        randomize: Mapping[str, float | tuple[float, float]] | None = None,
        action_mode: str = "residual",
        render_mode: str | None = None,
        observation: str = "raw",
        *,
        scenario: Scenario | None = None,
        episode_limits: EpisodeLimits | None = None,
    ) -> None:
        scn, n = env_scenario(
            scenario, params, options, control_period, substeps, t_end, disturbance
        )
        self.scenario = scn
        """The scenario the environment runs (its controller is not used)."""
        self.control_period = scn.Ts
        self.substeps = scn.substeps
        self.t_end = scn.t_end
        self.n_steps = n
        self.disturbance = disturbance_of(scn)
        self.action_mode = choice("action_mode", action_mode, ACTION_MODES)
        self.render_mode = choice("render_mode", render_mode, RENDER_MODES)
        self.observation = choice("observation", observation, OBSERVATIONS)
        self.params = scn.nominal
        self.model_options = scn.model_options
        self.randomize = check_randomize(randomize, scn.plant)
        if episode_limits is None:
            episode_limits = EpisodeLimits()
        if not isinstance(episode_limits, EpisodeLimits):
            raise ConfigError(
                "TelescopicCraneEnv.episode_limits: expected an EpisodeLimits or None, got "
                f"{type(episode_limits).__name__}."
            )
        self.episode_limits = episode_limits
        self.bounds = episode_limits.bounds(scn.bounds)
        """The termination bounds: the scenario's, tightened by ``episode_limits``."""
        self.metadata = {
            "render_modes": ["rgb_array"],
            "render_fps": max(1, round(1.0 / self.control_period)),
        }

        self.nominal = CraneModel(scn.nominal, scn.model_options)
        self._p_nom = self.nominal.packed
        self._wind = scn.wind if scn.wind is not None else WindPulse.none()
        self._faults_base = scn.faults
        self._bounds = self.bounds.packed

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

    def _draw_plant(self) -> CraneParams:
        """The plant of a new episode: the scenario's, randomised from ``self.np_random``."""
        base = self.scenario.plant
        if not self.randomize:
            return base
        new = {}
        for name, (lo, hi) in self.randomize.items():  # sorted keys: reproducible draws
            c = float(self.np_random.uniform(lo, hi))
            new[name] = getattr(base, name) * (1.0 + c)
        try:
            return replace(base, **new)
        except ConfigError as exc:
            raise ConfigError(
                f"TelescopicCraneEnv.reset: the randomised parameters are invalid ({exc}); "
                "narrow the ranges of `randomize`."
            ) from None

    def _start_state(self, episode: Scenario, options: dict[str, Any]) -> np.ndarray:
        """The episode's x0: ``options["x0"]``, else the scenario's; inside the bounds."""
        assert self.plant is not None
        if "x0" not in options and episode.x0 is None:
            return episode.resolved_x0()  # the plant's equilibrium: inside by construction
        given = "options['x0']" if "x0" in options else "the scenario's x0"
        x0 = user_x0(options["x0"]) if "x0" in options else episode.resolved_x0()
        x0 = self.plant._check_x(x0).copy()
        code = int(check_bounds_nb(x0, self._bounds))
        if code != Divergence.OK:
            raise ConfigError(
                f"TelescopicCraneEnv.reset: {given} is outside the episode bounds: "
                f"{episode_reason(code, x0, self.bounds)}."
            )
        return x0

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
        plant_params = self._draw_plant()
        episode = self.scenario
        if plant_params is not episode.plant:
            episode = replace(episode, plant=plant_params)
        self.plant = CraneModel(plant_params, self.model_options)
        self._p = self.plant.packed
        self._pw = self._wind.packed
        faults = self._faults_base if self._faults_base is not None else ActuatorFaults.none()
        self._pf = faults.for_model(self.plant).packed
        self.ref = episode.resolved_ref()
        x0 = self._start_state(episode, options)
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
            code, done = advance_checked_nb(
                self._p, self._pw, self._pf, t0, x, u, h, self.substeps, self._bounds, self._work
            )
        except ZeroDivisionError:  # s reached 0 inside one substep
            x[:] = np.nan
            code, done = Divergence.NONFINITE_STATE, self.substeps
        code = Divergence(int(code))
        self._x = x
        self._k += 1
        t = self._k * self.control_period if done == self.substeps else t0 + done * h
        terminated = code != Divergence.OK
        truncated = not terminated and self._k >= self.n_steps
        self._done = terminated or truncated
        e = (x[:5] - self.ref) / ERROR_SCALE
        tracking = float(e @ e)
        if not math.isfinite(tracking):
            tracking = 0.0
        reward = -self.control_period * (tracking + EFFORT_WEIGHT * float(a @ a))
        if terminated:
            reward -= TERMINATION_COST_RATE * max(self.t_end - t, 0.0)
            status = "diverged: " + episode_reason(code, x, self.bounds)
        else:
            status = "time limit" if truncated else "ok"
        obs = self._obs()
        if not np.all(np.isfinite(obs)):
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
        info = {"t": t, "x": x.copy(), "u": u, "status": status}
        return obs, float(reward), terminated, truncated, info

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
        wind_on = self.scenario.wind is not None and self._wind.t_on <= t < self._wind.t_off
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
