"""The lumped mismatch ``H`` an estimator has to learn, computed from the truth of a run.

The controllers are given the *nominal* reduced dynamics (9)-(13). The true crane, with
parameter errors, wind (62) and actuator faults (8), obeys

    Meq_true qa_ddot + L_true = Jua_true Ua + Weq + f_fault,

which, written with the nominal model, is

    Meq qa_ddot + L_nom + H = Jua Ua,   H := Jua Ua - Meq qa_ddot - L_nom           (*)

(nominal Meq, L_nom, Jua). ``H`` is the exact lumped term of eq. (44): zero when the nominal
model is the truth and there is no disturbance; ``L_true - L_nom - Weq - f_fault`` when the
inertia and the input map are exact (the payload mass does not enter Meq, docs/model.md section
3). A law ``Ua = Jua^-1 [L_nom + Lhat - Meq w]`` gives ``qa_ddot = -w + Meq^-1 (Lhat - H)``, so
``Lhat`` should equal ``H``. This module evaluates (*) along a recorded run from the true
plant's acceleration at every sample, so a result's ``Lhat`` can be compared with what it
estimates."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import ArrayLike

from telecrane.crane.kernels import reduced_nb
from telecrane.crane.model import CraneModel
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.simulation.plant import plant_f_nb

if TYPE_CHECKING:
    from telecrane.results import SimulationResult
    from telecrane.scenario import Scenario

__all__ = ["MISMATCH_NAMES", "MISMATCH_UNITS", "lumped_mismatch", "mismatch_along"]

#: Names and units of the columns of :func:`lumped_mismatch` (the channels of ``Lhat``).
MISMATCH_NAMES: tuple[str, ...] = ("H_phi", "H_psi", "H_q")
MISMATCH_UNITS: tuple[str, ...] = ("N m", "N m", "N")


@numba.njit(cache=True)
def _mismatch_nb(p_true, p_nom, pw, pf, t, x, u, out) -> None:
    dx = np.empty(10)
    wind = np.empty(3)
    fault = np.empty(3)
    Q = np.empty(5)
    Meq = np.empty((3, 3))
    Lnom = np.empty(3)
    Jua = np.empty(3)
    for k in range(t.shape[0]):
        xk = x[k]
        plant_f_nb(p_true, pw, pf, t[k], xk, u[k], wind, fault, Q, dx)
        reduced_nb(p_nom, xk[:5], xk[5:], Meq, Lnom, Jua)
        for i in range(3):
            acc = Meq[i, 0] * dx[5] + Meq[i, 1] * dx[6] + Meq[i, 2] * dx[7]
            out[k, i] = Jua[i] * u[k, i] - acc - Lnom[i]


def mismatch_along(scn: Scenario, t: ArrayLike, x: ArrayLike, u: ArrayLike) -> np.ndarray:
    """``H`` of (*) at given samples of a run of the scenario ``scn``.

    Parameters
    ----------
    scn : telecrane.scenario.Scenario
        Gives the true plant (``scn.plant``), the nominal model (``scn.nominal``), the wind
        and the faults.
    t : array_like, shape (n,)
        Sample times [s].
    x : array_like, shape (n, 10)
        True states at those times.
    u : array_like, shape (n, 3)
        Inputs applied (held) from those times [N m, N, N].

    Returns
    -------
    ndarray, shape (n, 3)
        ``H = [H_phi, H_psi, H_q]`` in N m, N m, N (:data:`MISMATCH_UNITS`).
    """
    t = np.ascontiguousarray(t, dtype=float)
    x = np.ascontiguousarray(x, dtype=float)
    u = np.ascontiguousarray(u, dtype=float)
    n = t.shape[0]
    if x.shape != (n, 10) or u.shape != (n, 3):
        raise ValueError(
            f"mismatch_along: expected t (n,), x (n, 10), u (n, 3); got t {t.shape}, "
            f"x {x.shape}, u {u.shape}."
        )
    plant = CraneModel(params=scn.plant, options=scn.model_options)
    nominal = CraneModel(params=scn.nominal, options=scn.model_options)
    wind = scn.wind if scn.wind is not None else WindPulse.none()
    faults = (scn.faults if scn.faults is not None else ActuatorFaults.none()).for_model(plant)
    out = np.empty((n, 3))
    _mismatch_nb(plant.packed, nominal.packed, wind.packed, faults.packed, t, x, u, out)
    return out


def lumped_mismatch(result: SimulationResult) -> np.ndarray:
    """``H`` of (*) along a :class:`telecrane.results.SimulationResult` (n, 3) [N m, N m, N].

    Compare it with ``result.Lhat``: a working estimator has ``Lhat ~ H`` after its
    transient. In the sampled mode ``u[k]`` is held on ``[t_k, t_k + Ts)``, so (*) is exact at
    every sample; a diverged run is evaluated on the samples it kept.
    """
    from telecrane.scenario import Scenario

    scn = Scenario.from_dict(result.scenario)
    return mismatch_along(scn, result.t, result.x, result.u)
