"""python-control both ways: the crane and its integer-order controllers as ``nlsys`` blocks.

The plant is :meth:`telecrane.crane.CraneModel.to_nlsys` (inputs ``Mh, Fl, Fe``, outputs the
ten states); a controller with a continuous form is
:meth:`telecrane.controllers.Controller.to_nlsys` (inputs the ten states, outputs
``Mh, Fl, Fe``). :func:`closed_loop` joins the two blocks of a scenario by signal name with
``control.interconnect`` and returns the initial state of the loop, so::

    sys, X0 = closed_loop(scn)
    resp = control.input_output_response(sys, T, 0, X0)

runs the loop with SciPy's adaptive integrators; it is checked against
:func:`telecrane.simulation.simulate` in ``mode="continuous"`` (tests/test_pycontrol.py).

What python-control cannot do here (see ``docs/control.md``): the paper's sampled-data loop
(a digital controller every Ts with a zero-order hold) with a fractional order alpha < 1. A
fractional law keeps the whole history of its signals (the memory of the Caputo and
Riemann-Liouville operators), which is not a finite set of ODE states for ``nlsys``; and a
sampled loop needs a discrete-time block beside a continuous plant, which
``input_output_response`` does not mix. Use :func:`telecrane.simulation.simulate` for those.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from telecrane.crane import INPUT_NAMES, STATE_NAMES, CraneModel
from telecrane.crane.model import _import_control
from telecrane.errors import ConfigError

__all__ = ["closed_loop", "rope_event"]


def closed_loop(scn: Any, name: str = "closed_loop") -> tuple[Any, np.ndarray]:
    """The undisturbed closed loop of a scenario as a ``control.InterconnectedSystem``.

    Parameters
    ----------
    scn : Scenario
        A scenario whose controller has a continuous form (alpha = 1 NFOC, SMC, PIDs). The
        plant is ``scn.plant``, the controller's model ``scn.nominal``.
    name : str
        Name of the interconnected system.

    Returns
    -------
    sys : control.InterconnectedSystem
        No inputs; outputs the ten plant states then ``Mh, Fl, Fe``. Its states are the
        plant's ten, then the controller's internal states.
    X0 : numpy.ndarray
        The initial state of ``sys``: ``scn.resolved_x0()`` then the controller's ``z0``.

    Raises
    ------
    ConfigError
        For wind, faults or sensor noise in the scenario (the blocks model the undisturbed
        plant; :func:`telecrane.simulation.simulate` runs disturbed loops), and for a controller
        without a continuous form (alpha < 1).
    """
    from telecrane.simulation import build_controller

    control = _import_control()
    extras = [
        n for n in ("wind", "faults") if getattr(scn, n) is not None and _active(getattr(scn, n))
    ]
    if np.any(np.asarray(scn.sensor_noise.std) > 0):
        extras.append("sensor_noise")
    if extras:
        raise ConfigError(
            f"closed_loop: the python-control blocks model the undisturbed plant, but the "
            f"scenario sets {', '.join(extras)}; remove them (dataclasses.replace(scn, "
            "wind=None, faults=None)) or run the disturbed loop with telecrane.simulation."
        )
    plant = CraneModel(params=scn.plant, options=scn.model_options)
    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    x0, ref = scn.resolved_x0(), scn.resolved_ref()
    ctrl = build_controller(scn.controller, plant, None, None, scn.limits)
    csys = ctrl.to_nlsys(nominal, ref, x0, name="controller")
    psys = plant.to_nlsys(name="plant")
    sys = control.interconnect(
        [psys, csys],
        inputs=[],
        outputs=[*STATE_NAMES, *INPUT_NAMES],
        name=name,
    )
    return sys, np.concatenate([x0, csys.z0])


def _active(d: Any) -> bool:
    none = getattr(type(d), "none", None)
    return not (callable(none) and d == none())


def rope_event(s_min: float = 1e-3):
    """A terminal ``solve_ivp`` event: the rope length ``s`` (state 3) falls to ``s_min`` [m].

    Pass it as ``solve_ivp_kwargs={"events": rope_event()}`` to
    ``control.input_output_response`` to stop a loop cleanly before the model's domain ends
    (the response then covers the times up to the event).
    """
    if not s_min > 0:
        raise ConfigError(f"rope_event: expected s_min > 0 m, got {s_min!r}.")

    def event(t: float, X: np.ndarray) -> float:
        return float(X[3]) - s_min

    event.terminal = True  # type: ignore[attr-defined]
    event.direction = -1.0  # type: ignore[attr-defined]
    return event
