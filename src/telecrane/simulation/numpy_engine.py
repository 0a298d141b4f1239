"""The NumPy engines: the readable reference of the sampled loop, and the continuous mode.

Both do the arithmetic of the compiled loop in the same order (the RK4 of :func:`rk4_np` is that
of :func:`telecrane.simulation.plant.rk4_step_nb`), with the model's NumPy methods; a test shows
the sampled engines agree to 1e-9. See :mod:`telecrane.simulation` for the schemes.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from telecrane.crane.model import CraneModel
from telecrane.disturbances import ActuatorFaults, WindPulse
from telecrane.errors import ModelError
from telecrane.simulation.buffers import EngineRun, allocate
from telecrane.simulation.divergence import Divergence, check_bounds
from telecrane.simulation.prepared import Prepared

__all__ = ["f_np", "rk4_np", "run_continuous", "run_sampled_numpy"]


def f_np(
    model: CraneModel,
    wind: WindPulse,
    faults: ActuatorFaults,
    t: float,
    x: np.ndarray,
    u: np.ndarray,
) -> np.ndarray:
    """dx/dt (10,) of the disturbed plant under the input ``u`` (NumPy reference path)."""
    q, dq = x[:5], x[5:]
    Q = model.generalized_force(q, dq, u, wind=wind.forces(t), fault=faults.force(t, q, dq, u))
    out = np.empty(10)
    out[:5] = dq
    out[5:] = model.accelerations(q, dq, Q)
    return out


def rk4_np(
    f: Callable[[float, np.ndarray], np.ndarray], t: float, x: np.ndarray, h: float
) -> np.ndarray:
    """One classical RK4 step (the same operation order as the compiled kernel)."""
    hh = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + hh, x + hh * k1)
    k3 = f(t + hh, x + hh * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def run_sampled_numpy(st: Prepared) -> EngineRun:
    """The sampled-data loop (ZOH, RK4 substeps) over ``controller.step``, in NumPy."""
    scn = st.scn
    Ts, m = scn.Ts, scn.substeps
    h = Ts / m
    b = scn.bounds
    se = scn.store_every
    out = allocate(st.n, se)
    state = st.ctrl.init(st.nominal, st.ref, st.x0, Ts, st.n)
    x = st.x0.copy()
    code, k_fail, extra = Divergence.OK, st.n, ""
    t_loop = time.perf_counter()
    for k in range(st.n):
        t = k * Ts
        code = check_bounds(x, b)
        if code:
            k_fail = k
            break
        y = x + st.noise[k] if st.use_noise else x
        state, u, info = st.ctrl.step(state, k, t, y)
        u = np.asarray(u, dtype=float)
        if not np.all(np.isfinite(u)):
            code, k_fail = Divergence.NONFINITE_U, k
            break
        if k % se == 0:
            r = k // se
            out.t[r], out.x[r], out.u[r], out.info[r] = t, x, u, info
        if k == st.n - 1:
            break

        def f(tt: float, xx: np.ndarray, u: np.ndarray = u) -> np.ndarray:
            return f_np(st.plant, st.wind, st.faults, tt, xx, u)

        try:
            for j in range(m):
                x = rk4_np(f, t + j * h, x, h)
        except ModelError as exc:
            code, k_fail, extra = Divergence.MODEL_REJECTED, k + 1, str(exc)
            break
    wall = time.perf_counter() - t_loop
    return EngineRun(out, Divergence(code), k_fail, x, extra, wall)


def run_continuous(st: Prepared) -> EngineRun:
    """The continuous mode: the law at every RK4 stage, ``[x, z]`` integrated as one ODE.

    Integer-order controllers only (their ``continuous_form``); the sliding variables and
    ``Lhat`` are not recorded (NaN).
    """
    scn = st.scn
    form = st.ctrl.continuous_form(st.nominal, st.ref, st.x0)
    Ts, m = scn.Ts, scn.substeps
    h = Ts / m
    b = scn.bounds
    nz = int(np.asarray(form.z0).size)
    se = scn.store_every
    out = allocate(st.n, se)
    X = np.concatenate([st.x0, np.asarray(form.z0, dtype=float).ravel()])
    code, k_fail, extra = Divergence.OK, st.n, ""
    noise = st.noise
    t_loop = time.perf_counter()

    for k in range(st.n):
        t = k * Ts
        x = X[:10]
        code = check_bounds(x, b)
        if code:
            k_fail = k
            break
        dn = noise[k] if st.use_noise else 0.0
        u = np.asarray(form.u_fn(t, x + dn, X[10:]), dtype=float)
        if not np.all(np.isfinite(u)):
            code, k_fail = Divergence.NONFINITE_U, k
            break
        if k % se == 0:
            r = k // se
            out.t[r], out.x[r], out.u[r] = t, x, u
        if k == st.n - 1:
            break

        def F(tt: float, XX: np.ndarray, dn: np.ndarray | float = dn) -> np.ndarray:
            xx, zz = XX[:10], XX[10:]
            y = xx + dn
            uu = np.asarray(form.u_fn(tt, y, zz), dtype=float)
            dX = np.empty(10 + nz)
            dX[:10] = f_np(st.plant, st.wind, st.faults, tt, xx, uu)
            if nz:
                dX[10:] = form.dz_fn(tt, y, zz)
            return dX

        try:
            for j in range(m):
                X = rk4_np(F, t + j * h, X, h)
        except ModelError as exc:
            code, k_fail, extra = Divergence.MODEL_REJECTED, k + 1, str(exc)
            break
    wall = time.perf_counter() - t_loop
    return EngineRun(out, Divergence(code), k_fail, X[:10].copy(), extra, wall)
