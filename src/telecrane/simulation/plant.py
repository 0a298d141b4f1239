"""The disturbed plant as compiled kernels: crane dynamics with wind and faults applied.

This is the plant half of every closed loop: the fused sampled-data loop of
:mod:`telecrane.simulation.compiled` and the Gymnasium environment of :mod:`telecrane.envs` both
advance the crane with :func:`rk4_step_nb` (the environment through :func:`advance_checked_nb`)
and test it with :func:`telecrane.simulation.divergence.check_bounds_nb`. The kernels take the
packed arrays of :class:`telecrane.crane.CraneModel` (``p``),
:class:`telecrane.disturbances.WindPulse` (``pw``) and
:class:`telecrane.disturbances.ActuatorFaults` (``pf``); an absent disturbance is a packed array
of zero amplitude, so no kernel branches on it.
"""

from __future__ import annotations

import numba
import numpy as np

from telecrane.crane.kernels import generalized_force_nb, rhs_nb
from telecrane.disturbances import fault_force_nb, wind_force_nb
from telecrane.simulation.divergence import Divergence, check_bounds_nb

__all__ = [
    "WORK_SHAPE",
    "advance_checked_nb",
    "plant_f_nb",
    "rk4_step_nb",
    "work_array",
]

#: Shape of the scratch array of :func:`rk4_step_nb`: rows ``_K1.._K4`` (the stages), ``_XS`` (the
#: stage state), ``_WIND`` (3 used), ``_FAULT`` (3 used) and ``_Q`` (5 used).
WORK_SHAPE = (8, 10)
_K1, _K2, _K3, _K4, _XS, _WIND, _FAULT, _Q = range(8)
_OK = int(Divergence.OK)


def work_array() -> np.ndarray:
    """A scratch array for :func:`rk4_step_nb` (allocate once per loop, not per step)."""
    return np.empty(WORK_SHAPE)


@numba.njit(cache=True)
def plant_f_nb(p, pw, pf, t, x, u, wind, fault, Q, out):
    """dx/dt (10,) of the disturbed plant under the held input ``u``, into ``out``.

    ``wind`` (3,), ``fault`` (3,) and ``Q`` (5,) are work arrays: the wind forces (62) at t,
    the fault force (8) at (t, x, u) and the total generalised force.
    """
    wind_force_nb(pw, t, wind)
    fault_force_nb(pf, t, x[:5], x[5:], u, fault)
    generalized_force_nb(p, x[:5], x[5:], u, wind, fault, Q)
    rhs_nb(p, x, Q, out)


@numba.njit(cache=True)
def rk4_step_nb(p, pw, pf, t, x, u, h, work):
    """One classical RK4 step of size ``h`` from (t, x) with ``u`` held; ``x`` updated in place.

    The disturbances are evaluated at every stage (the fault force depends on the stage state
    and on the held input). ``work`` is a :data:`WORK_SHAPE` scratch array (:func:`work_array`).
    """
    k1 = work[_K1]
    k2 = work[_K2]
    k3 = work[_K3]
    k4 = work[_K4]
    xs = work[_XS]
    wind = work[_WIND, :3]
    fault = work[_FAULT, :3]
    Q = work[_Q, :5]
    hh = 0.5 * h
    plant_f_nb(p, pw, pf, t, x, u, wind, fault, Q, k1)
    for i in range(10):
        xs[i] = x[i] + hh * k1[i]
    plant_f_nb(p, pw, pf, t + hh, xs, u, wind, fault, Q, k2)
    for i in range(10):
        xs[i] = x[i] + hh * k2[i]
    plant_f_nb(p, pw, pf, t + hh, xs, u, wind, fault, Q, k3)
    for i in range(10):
        xs[i] = x[i] + h * k3[i]
    plant_f_nb(p, pw, pf, t + h, xs, u, wind, fault, Q, k4)
    h6 = h / 6.0
    for i in range(10):
        x[i] = x[i] + h6 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@numba.njit(cache=True)
def advance_checked_nb(p, pw, pf, t0, x, u, h, substeps, bounds, work):
    """Integrate ``x`` in place over ``substeps`` RK4 steps of size ``h`` with ``u`` held.

    Checks the bounds after every substep (the Gymnasium environment's episode rule; the
    simulator checks at the samples only). Returns ``(code, substeps done)``: the integration
    stops after the first substep whose end state violates ``bounds`` (packed
    :class:`~telecrane.scenario.DivergenceBounds`), ``code`` its :class:`Divergence` value.
    """
    code = _OK  # an int64 local: the codes are returned unboxed, as plain integers
    for j in range(substeps):
        rk4_step_nb(p, pw, pf, t0 + j * h, x, u, h, work)
        code = check_bounds_nb(x, bounds)
        if code != _OK:
            return code, j + 1
    return code, substeps
