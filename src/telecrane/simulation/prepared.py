"""A scenario resolved into the objects a run needs: :func:`prepare` and :class:`Prepared`.

This is where the controllers are built (:func:`build_controller`): with the plant kernels of
:mod:`telecrane.simulation.plant` it makes :mod:`telecrane.simulation` the one place plant,
controller and disturbances meet.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

import numpy as np

from telecrane.crane.model import CraneModel
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.scenario import Scenario

__all__ = ["ClosedLoopController", "Prepared", "build_controller", "prepare"]


class ClosedLoopController(Protocol):
    """The controller contract of :mod:`telecrane.controllers.base` that the engines use.

    The state objects are controller-specific NamedTuples, hence ``Any``.
    """

    def init(self, model: CraneModel, ref: np.ndarray, x0: np.ndarray, Ts: float, n: int) -> Any:
        """The explicit state of a run (NumPy engine)."""

    def step(self, state: Any, k: int, t: float, x: np.ndarray) -> tuple[Any, Any, Any]:
        """``(state, u, info)`` of sample ``k`` at time ``t`` from the measured state ``x``."""

    def compile(self, model: CraneModel, ref: np.ndarray, x0: np.ndarray, Ts: float, n: int) -> Any:
        """A ``CompiledController`` (``step_fn``, ``params``, ``state``, ``copy()``)."""

    def continuous_form(self, model: CraneModel, ref: np.ndarray, x0: np.ndarray) -> Any:
        """A ``ContinuousForm`` (``z0``, ``u_fn``, ``dz_fn``); integer order only."""


class Prepared(NamedTuple):
    """Everything a run of a scenario needs, resolved once (:func:`prepare`)."""

    scn: Scenario
    """The scenario itself."""
    plant: CraneModel
    """The true plant (``scn.plant``, with the model options)."""
    nominal: CraneModel
    """The controller's model (``scn.nominal``)."""
    ctrl: ClosedLoopController
    """The controller (:func:`build_controller`), actuator limits applied."""
    x0: np.ndarray
    """(10,) initial state [SI, rad]."""
    ref: np.ndarray
    """(5,) target [rad, rad, m, m, rad]."""
    n: int
    """Number of control samples (``scn.n_steps``)."""
    wind: WindPulse
    """The wind pulse (``WindPulse.none()`` when absent)."""
    faults: ActuatorFaults
    """The actuator faults for the plant (``ActuatorFaults.none()`` when absent)."""
    noise: np.ndarray
    """(n, 10) sensor noise of every sample, or (1, 10) zeros when there is none."""
    use_noise: bool
    """Whether ``noise`` is added to the measured state."""


def build_controller(
    cfg: Any,
    plant: CraneModel | None = None,
    wind: WindPulse | None = None,
    faults: ActuatorFaults | None = None,
    limits: Any = None,
) -> ClosedLoopController:
    """The controller object (``init/step/compile/continuous_form``) that a config describes.

    Parameters
    ----------
    cfg
        A controller config dataclass of :mod:`telecrane.controllers` (``make_config(name)``).
    plant, wind, faults
        The truth, handed only to the oracle ``foc`` (``with_truth``); every other controller
        knows only the nominal model it is given in ``init``/``compile``.
    limits
        An ``ActuatorLimits`` wrapping the controller's output (``with_limits``), or None.
    """
    from telecrane.controllers import controller_from_config, with_limits

    ctrl = controller_from_config(cfg)
    if hasattr(ctrl, "with_truth"):
        ctrl = ctrl.with_truth(plant=plant, wind=wind, faults=faults)
    return with_limits(ctrl, limits)


def prepare(scn: Scenario) -> Prepared:
    """Resolve ``scn`` into its models, controller, initial state, target and noise.

    Raises :class:`telecrane.errors.ModelError` with a clear message for an invalid initial
    state. The noise is drawn here, from ``numpy.random.default_rng(scn.seed)``, so the same
    scenario always gives the same run.
    """
    plant = CraneModel(params=scn.plant, options=scn.model_options)
    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    x0 = scn.resolved_x0()
    ref = scn.resolved_ref()
    plant._check_x(x0)  # clear ModelError for a bad initial state
    n = scn.n_steps
    wind = scn.wind if scn.wind is not None else WindPulse.none()
    faults = (scn.faults if scn.faults is not None else ActuatorFaults.none()).for_model(plant)
    ctrl = build_controller(scn.controller, plant, wind, faults, scn.limits)
    std = scn.sensor_noise.std
    if np.any(std > 0):
        rng = np.random.default_rng(scn.seed)
        noise = rng.standard_normal((n, 10)) * std
        use_noise = True
    else:
        noise = np.zeros((1, 10))
        use_noise = False
    return Prepared(
        scn=scn,
        plant=plant,
        nominal=nominal,
        ctrl=ctrl,
        x0=x0,
        ref=ref,
        n=n,
        wind=wind,
        faults=faults,
        noise=noise,
        use_noise=use_noise,
    )
