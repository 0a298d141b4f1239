"""Closed loop: the C law (ctypes) drives telecrane's plant; and the float32 build's deviation.

The C step replaces the compiled Python step inside the same sampled-data loop (ZOH, RK4 of
the disturbed true plant, ``telecrane.simulation.plant.rk4_step_nb``); the trajectory must
equal the one of ``simulate`` to 1e-6 (relative to max(|x|, 1) per state). The
single-precision build (``-DTC_FLOAT``) is measured against the double results and the numbers
are printed.
"""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.simulation import prepare, simulate
from telecrane.simulation.plant import rk4_step_nb, work_array

from .c_helpers import build_controller, replay, require_cc, short_scenario, u_errors


def closed_loop(cc, scn) -> tuple[np.ndarray, np.ndarray]:
    """Run the C law around telecrane's disturbed plant; return (x (n, 10), u (n, 3))."""
    st = prepare(scn)
    p, pw, pf = st.plant.packed, st.wind.packed, st.faults.packed
    n, Ts, m = st.n, float(scn.Ts), int(scn.substeps)
    h = Ts / m
    X = np.empty((n, 10))
    U = np.empty((n, 3))
    x = st.x0.copy()
    work = work_array()
    for k in range(n):
        t = k * Ts
        X[k] = x
        rc = cc.step(t, x)
        assert rc == 0, f"C step returned {rc} at sample {k}"
        U[k] = cc.u
        if k == n - 1:
            break
        u = cc.u.copy()
        for j in range(m):
            rk4_step_nb(p, pw, pf, t + j * h, x, u, h, work)
    return X, U


def _traj_err(X: np.ndarray, X_ref: np.ndarray) -> float:
    return float(np.max(np.abs(X - X_ref) / np.maximum(np.abs(X_ref), 1.0)))


@pytest.mark.parametrize(
    ("controller", "alpha"),
    [("nfoc", 0.9), ("nfoc-robust", 0.9), ("foc", 0.95), ("smc", None), ("pid-stabilised", None)],
)
def test_c_law_closed_loop_matches_telecrane(tmp_path, controller, alpha):
    require_cc()
    scn = short_scenario(controller, alpha)
    res = simulate(scn)
    X, _ = closed_loop(build_controller(scn, tmp_path), scn)
    err = _traj_err(X, res.x)
    print(f"{controller} alpha={alpha}: closed-loop trajectory max rel difference {err:.2e}")
    assert err <= 1e-6, f"trajectories differ by {err:.3e} (relative) > 1e-6"


def test_float32_build_deviation(tmp_path):
    """Measure (and bound loosely) the single-precision build's deviation from double.

    Two measures of u: per sample relative to max(|u|, 0.1 % of the channel's peak), and the
    largest |du| relative to the channel's peak. Most of it is the fractional derivative of
    float32-rounded positions (phi ~ 15 rad carries ~1e-6 rad of rounding, differenced on a
    1 ms grid); at alpha = 1 (measured rates) the deviation is ~100x smaller.
    """
    require_cc()
    scn = short_scenario("nfoc", 0.9)
    res = simulate(scn)
    cf = build_controller(scn, tmp_path, defines=("TC_FLOAT",))
    U, _ = replay(cf, res)
    du = float(np.max(u_errors(U, res.u)))
    peak = np.max(np.abs(U - res.u), axis=0) / np.max(np.abs(res.u), axis=0)
    X, _ = closed_loop(build_controller(scn, tmp_path / "cl", defines=("TC_FLOAT",)), scn)
    dx = _traj_err(X, res.x)
    print(
        f"float32 nfoc alpha=0.9 (2.5 s): u per-sample max rel {du:.2e}, |du| / channel peak "
        f"{np.array2string(peak, precision=2)}, closed-loop x max rel {dx:.2e}"
    )
    assert du > 1e-9  # it is a float32 build, not double
    assert np.all(peak < 1e-3)
    assert dx < 1e-3
