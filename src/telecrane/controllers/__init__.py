"""Controllers of the telescopic crane (Tuan & Duong 2022, Sections 3-4; ``docs/controllers.md``).

=================  ===================================================================
name               controller
=================  ===================================================================
``nfoc``           :class:`NFOC`: neural fractional-order robust adaptive control (43)-(48)
``nfoc-robust``    :class:`NFOCRobust`: ours, the same law with an estimator that works
``foc``            :class:`FOC`: robust FOC core (24) with the exact lumped term (oracle)
``smc``            :class:`SMC`: extended sliding-mode control (60)-(61), working sign
``pid``            :class:`PID`: PID (59) as printed (linearly unstable)
``pid-stabilised`` :class:`StabilisedPID`: ours, LQR-tuned PD + small integral of ea
=================  ===================================================================

Every controller derives from the abstract :class:`Controller`:
``compile(model, ref, x0, Ts, n_steps) -> CompiledController`` (the numba kernel: the one
source of the law), ``init(model, ref, x0, Ts, n_steps) -> state`` and
``step(state, k, t, x) -> (state, u, info)`` (NumPy engine, pure: the kernel on a copy),
``continuous_form(model, ref, x0) -> ContinuousForm`` (integer order; the same kernel pieces).
``info`` has the layout :data:`INFO_FIELDS`. A user adds a controller with
:func:`register_controller` (``docs/controllers.md``). Switching functions are in
:mod:`telecrane.controllers.switching` (the chattering measures in :mod:`telecrane.signals`);
actuator limits in :mod:`telecrane.controllers.limits`.
"""

from __future__ import annotations

from telecrane.controllers.base import (
    INFO_FIELDS,
    CompiledController,
    ContinuousForm,
    Controller,
    config_to_dict,
)
from telecrane.controllers.foc import FOC, FOCConfig
from telecrane.controllers.limits import ActuatorLimits, LimitedController, with_limits
from telecrane.controllers.nfoc import NFOC, NFOCConfig, rbf
from telecrane.controllers.nfoc_robust import NFOCRobust, NFOCRobustConfig
from telecrane.controllers.pid import (
    PID,
    PIDConfig,
    StabilisedPID,
    StabilisedPIDConfig,
    reduced_linearization,
)
from telecrane.controllers.registry import (
    CONTROLLERS,
    config_from_dict,
    controller_from_config,
    controller_names,
    make_config,
    make_controller,
    register_controller,
    unregister_controller,
)
from telecrane.controllers.smc import SMC, SMCConfig
from telecrane.controllers.switching import (
    SWITCHING,
    chattering_index,
    highpass_power,
    switch,
    total_variation_rate,
)

__all__ = [
    "CONTROLLERS",
    "FOC",
    "INFO_FIELDS",
    "NFOC",
    "PID",
    "SMC",
    "SWITCHING",
    "ActuatorLimits",
    "CompiledController",
    "ContinuousForm",
    "Controller",
    "FOCConfig",
    "LimitedController",
    "NFOCConfig",
    "NFOCRobust",
    "NFOCRobustConfig",
    "PIDConfig",
    "SMCConfig",
    "StabilisedPID",
    "StabilisedPIDConfig",
    "chattering_index",
    "config_from_dict",
    "config_to_dict",
    "controller_from_config",
    "controller_names",
    "highpass_power",
    "make_config",
    "make_controller",
    "rbf",
    "reduced_linearization",
    "register_controller",
    "switch",
    "total_variation_rate",
    "unregister_controller",
    "with_limits",
]
