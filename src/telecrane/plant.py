"""The disturbed plant as compiled kernels: crane dynamics with wind and faults applied.

This is the plant half of every closed loop: :mod:`telecrane.simulate` (the fused sampled-data
loop) and :mod:`telecrane.envs` (the Gymnasium environment) both advance the crane with
:func:`rk4_step_nb` and test it with :func:`check_bounds_nb`. The kernels take the packed
arrays of :class:`telecrane.crane.CraneModel` (``p``), :class:`telecrane.disturbances.WindPulse`
(``pw``) and :class:`telecrane.disturbances.ActuatorFaults` (``pf``); an absent disturbance is a
packed array of zero amplitude, so no kernel branches on it.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from telecrane.crane.kernels import generalized_force_nb, rhs_nb
from telecrane.disturbances import fault_force_nb, wind_force_nb

#: Reason codes of :func:`check_bounds_nb` (0: inside the bounds). 6 and 7 are left to the
#: simulator's own reasons (non-finite input, model rejection).
OK, NONFINITE, ROPE, THETA, PSI_LOW, PSI_HIGH, EXTENSION = 0, 1, 2, 3, 4, 5, 8

#: Rows of the (8, 10) work array of :func:`rk4_step_nb`.
WORK_SHAPE = (8, 10)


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
    and on the held input). ``work`` is a (8, 10) scratch array (:func:`work_array`).
    """
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    xs = work[4]
    wind = work[5, :3]
    fault = work[6, :3]
    Q = work[7, :5]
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
def check_bounds_nb(x, bounds):
    """Reason code of a state against ``bounds = [theta_max, psi_min, psi_max, s_min, q_min,
    q_max]``.

    0 (OK) inside; 1 a non-finite entry; 2 rope length s <= s_min; 3 |theta| > theta_max;
    4 psi < psi_min; 5 psi > psi_max; 8 extension q outside [q_min, q_max]. The layout is that
    of :attr:`telecrane.scenario.DivergenceBounds.packed`.
    """
    for i in range(10):
        if not math.isfinite(x[i]):
            return NONFINITE
    if not x[3] > bounds[3]:
        return ROPE
    if abs(x[4]) > bounds[0]:
        return THETA
    if x[1] < bounds[1]:
        return PSI_LOW
    if x[1] > bounds[2]:
        return PSI_HIGH
    if x[2] < bounds[4] or x[2] > bounds[5]:
        return EXTENSION
    return OK
