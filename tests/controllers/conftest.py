"""Shared fixtures of the controller tests: the nominal model, the paper's x0/target, and
synthetic smooth state trajectories (no simulator needed)."""

from __future__ import annotations

import types

import numpy as np
import pytest

from telecrane.crane import CraneModel
from telecrane.crane.operating_point import initial_state, target

TS = 1e-3


@pytest.fixture(scope="session")
def model() -> CraneModel:
    return CraneModel()


@pytest.fixture(scope="session")
def x0(model) -> np.ndarray:
    return np.asarray(initial_state(model.params), dtype=float)


@pytest.fixture(scope="session")
def ref(model) -> np.ndarray:
    return np.asarray(target(model.params), dtype=float)


def smooth_trajectory(ref: np.ndarray, n: int, Ts: float = TS, scale: float = 1.0) -> np.ndarray:
    """States (n, 10) oscillating around the target with consistent rates.

    ``q_i(t) = qd_i + A_i sin(w_i t + p_i)``, ``dq_i = A_i w_i cos(w_i t + p_i)``: close enough
    to the target (|q - qd| <= 0.3 scale) that the RBF nodes of (48) are active.
    """
    t = np.arange(n) * Ts
    A = scale * np.array([0.3, 0.2, 0.25, 0.2, 0.1])
    w = np.array([0.7, 1.1, 0.9, 1.3, 1.7]) * 3.0
    p = np.array([0.1, 0.5, 0.9, 1.3, 1.7])
    ph = w[None, :] * t[:, None] + p[None, :]
    q = ref[None, :] + A * np.sin(ph)
    dq = A * w * np.cos(ph)
    return np.hstack([q, dq])


def run_numpy(ctrl, model, ref, x0, X, Ts: float = TS, state=None, k0: int = 0):
    """Run the NumPy path over the states X; return (state, U, INFO)."""
    n = X.shape[0]
    if state is None:
        state = ctrl.init(model, ref, x0, Ts, k0 + n)
    U = np.empty((n, 3))
    INFO = np.empty((n, 6))
    for i in range(n):
        k = k0 + i
        state, U[i], INFO[i] = ctrl.step(state, k, k * Ts, X[i])
    return state, U, INFO


def run_compiled(cc, X, Ts: float = TS, k0: int = 0):
    """Run a compiled controller over the states X; return (U, INFO).

    Calls ``cc.step_fn`` (the compiled kernel, state mutated in place) once per sample from
    Python. A compiled driver taking the dispatcher as an argument cannot be cached by numba,
    so it was compiled afresh for every controller type in every session (about 20 s of this
    package's tests); the simulator's own compiled loop is checked against the NumPy engine
    in ``tests/simulate/test_sim_engines.py``.
    """
    n = X.shape[0]
    U = np.empty((n, 3))
    INFO = np.empty((n, 6))
    X = np.ascontiguousarray(X)
    step = cc.step_fn
    for i in range(n):
        k = k0 + i
        step(cc.params, cc.state, k, k * Ts, X[i], U[i], INFO[i])
    return U, INFO


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b| per column, maximised over columns (0/0 -> 0)."""
    a = np.atleast_2d(a)
    b = np.atleast_2d(b)
    scale = np.max(np.abs(b), axis=0)
    diff = np.max(np.abs(a - b), axis=0)
    out = np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0), diff)
    return float(np.max(out))


@pytest.fixture(scope="session")
def h():
    """The helper functions of this file, as a namespace (test files import no conftest)."""
    return types.SimpleNamespace(
        TS=TS,
        smooth_trajectory=smooth_trajectory,
        run_numpy=run_numpy,
        run_compiled=run_compiled,
        rel_err=rel_err,
    )
