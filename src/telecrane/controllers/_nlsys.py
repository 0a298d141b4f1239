"""A controller's continuous form as a python-control ``NonlinearIOSystem``.

Used by :meth:`telecrane.controllers.Controller.to_nlsys`. The system has the controller's
internal states ``z`` (``z[0]``, ``z[1]``, ...), the plant states as inputs (named like
:data:`telecrane.crane.STATE_NAMES`, so ``control.interconnect`` joins it to
:meth:`telecrane.crane.CraneModel.to_nlsys` by name) and the actuator commands
``Mh, Fl, Fe`` as outputs.

python-control evaluates the outputs of the blocks of an interconnection with all-zero
signals while it resolves the static connections (``_compute_static_io``), and the
integrator may try states outside the model's domain. At such a trial input (rope length
``s <= 0`` or a non-finite entry) the system does not raise: its outputs are zero and its
state derivative NaN. The outputs must stay finite, because python-control combines all
outputs in one matrix product (``connect_map @ y``, where ``0 * NaN = NaN`` would poison every
signal and the static resolution would never converge); the plant block
(:meth:`telecrane.crane.CraneModel.to_nlsys`) returns NaN at such a state, so the integrator
rejects the step that produced it instead of losing the whole response.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from telecrane.crane import INPUT_NAMES, STATE_NAMES
from telecrane.crane.model import _import_control


def valid_state(x: np.ndarray) -> bool:
    """True when ``x`` (10,) is finite with rope length ``x[3] = s > 0`` (the model's domain)."""
    return x.shape == (10,) and bool(np.all(np.isfinite(x))) and bool(x[3] > 0.0)


def controller_nlsys(
    ctrl: Any, model: Any, ref: Any, x0: Any, name: str = "controller", **kwargs: Any
) -> Any:
    """The integer-order law of ``ctrl`` as a ``control.NonlinearIOSystem``.

    Parameters
    ----------
    ctrl : Controller
        A controller with a continuous form (alpha = 1 NFOC/FOC, SMC, PID, stabilised PID,
        magnitude-limited variants of these).
    model : CraneModel
        The controller's (nominal) model.
    ref : array_like (5,)
        The target ``[phi_d, psi_d, q_d, s_d, 0]``.
    x0 : array_like (10,)
        The initial plant state (the law's initial conditions depend on it).
    name : str
        The system's name in an interconnection.
    **kwargs
        Passed to ``control.nlsys``.

    Returns
    -------
    control.NonlinearIOSystem
        States ``z`` (``form.z0.size``), inputs the 10 plant states, outputs ``Mh, Fl, Fe``.
        The initial internal state is ``sys.z0`` (an attribute added here).

    Raises
    ------
    ConfigError
        When the controller has no continuous form (a fractional order alpha < 1: the
        fractional memory is not a finite set of ODE states; use
        :func:`telecrane.simulation.simulate`).
    """
    control = _import_control()
    form = ctrl.continuous_form(model, ref, x0)
    z0 = np.asarray(form.z0, dtype=float).ravel()
    nz = z0.size

    def updfcn(t: float, z: np.ndarray, x: np.ndarray, params: Any) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if not valid_state(x):
            return np.full(nz, np.nan)
        return np.asarray(form.dz_fn(t, x, np.asarray(z, dtype=float)), dtype=float)

    def outfcn(t: float, z: np.ndarray, x: np.ndarray, params: Any) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if not valid_state(x):
            return np.zeros(3)  # finite: see the module docstring
        return np.asarray(form.u_fn(t, x, np.asarray(z, dtype=float)), dtype=float)

    sys = control.nlsys(
        updfcn,
        outfcn,
        states=[f"z[{i}]" for i in range(nz)],
        inputs=list(STATE_NAMES),
        outputs=list(INPUT_NAMES),
        name=name,
        **kwargs,
    )
    sys.z0 = z0
    return sys
