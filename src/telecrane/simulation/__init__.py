"""Closed-loop simulation: the one place plant, controller and disturbances meet.

Schemes (``docs/simulation.md``, "The closed loop")
---------------------------------------------------
``mode="sampled"`` (default): a digital controller. At every sample ``t_k = k Ts`` the
controller reads the measured state ``y_k = x(t_k) + n_k`` (sensor noise, if any) and computes
``u_k``; ``u_k`` is held (zero-order hold) on ``[t_k, t_k + Ts)`` while the plant is integrated
by the classical RK4 method with ``substeps`` steps of ``h = Ts / substeps``. The controller's
internal states (weights, integrals, fractional histories) advance once per sample. The fault
force depends on ``u`` and on the state, so it is evaluated at every RK4 stage with the held
``u``; the wind pulse likewise at the stage times. The plant converges to the exact ZOH
trajectory with order 4 in ``h``; the sampled loop differs from the continuous one by O(Ts).

``mode="continuous"`` (integer-order controllers only, for cross-checks): the control law is
evaluated at every RK4 stage and the controller's own states ``z`` are integrated with the
plant as one ODE ``d[x, z]/dt = [f(t, x, u(t, x, z)), dz(t, x, z)]`` (the controller's
``continuous_form``). NumPy only. The sliding variables and ``Lhat`` are not recorded in this
mode (NaN): the continuous form exposes only ``u`` and ``dz``.

Wind, faults and parameter changes act on the plant (``Scenario.plant``) only; the controller
is given the nominal model (``Scenario.nominal``).

Modules
-------
``driver``
    :func:`simulate` and :func:`run_case`.
``prepared``
    :func:`prepare` (a scenario resolved into models, controller, state, target, noise:
    :class:`Prepared`) and :func:`build_controller`.
``compiled``
    ``engine="compiled"`` (default for the sampled mode): ONE ``@numba.njit`` loop that calls
    the controller's compiled step ``cc.step_fn`` and the disturbed plant's RK4 step.
``numpy_engine``
    ``engine="numpy"``: a plain Python loop over ``controller.step`` and the model's NumPy
    methods, the readable reference (a test shows both engines agree to 1e-9); and the
    continuous mode.
``loop_cache``
    The generated per-controller loops numba can cache (``$TELECRANE_CACHE_DIR``, else
    ``~/.cache/telecrane/loops``), keyed by a fingerprint of the package's sources.
``plant``
    The disturbed plant's compiled kernels (RK4 step, right-hand side), shared with
    :mod:`telecrane.envs`.
``divergence``
    :class:`Divergence`, the bound checks and the one table of their messages.

Divergence
----------
A run stops with ``status="diverged"`` at the first sample whose true state is non-finite, has
a rope length ``s <= bounds.s_min``, a swing ``|theta| > bounds.theta_max``, a luff angle
outside ``[bounds.psi_min, bounds.psi_max]``, an extension outside ``[bounds.q_min,
bounds.q_max]``, or whose input ``u`` is non-finite; the result keeps every sample before it and
its message names the time, the state and its value (:class:`Divergence` lists the reasons).

Determinism: the same scenario gives bit-identical results (the only random input, sensor
noise, is drawn from ``numpy.random.default_rng(Scenario.seed)``).
"""

from __future__ import annotations

from telecrane.simulation.divergence import Divergence
from telecrane.simulation.driver import ENGINES, run_case, simulate
from telecrane.simulation.prepared import ClosedLoopController, Prepared, build_controller, prepare

__all__ = [
    "ENGINES",
    "ClosedLoopController",
    "Divergence",
    "Prepared",
    "build_controller",
    "prepare",
    "run_case",
    "simulate",
]
