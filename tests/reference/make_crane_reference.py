"""Generate tests/reference/crane_open_loop.csv: an open-loop trajectory of the NumPy model.

The crane starts at x(0) of Section 4.1 and is driven by constant inputs 5 % above the holding
inputs (so every coordinate moves), damping on, no disturbance, for 3 s. The integration is
scipy's DOP853 with rtol = atol = 1e-12 on ``CraneModel.rhs`` (the NumPy reference path, dense
solve), an integrator and a code path independent of the RK4 + Numba kernels it checks.

Run from the repository root: ``python tests/reference/make_crane_reference.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from telecrane.crane import STATE_NAMES, CraneModel
from telecrane.crane import operating_point as sc

T_END = 3.0
T_OUT = np.linspace(0.0, T_END, 61)
INPUT_FACTOR = 1.05


def reference_problem() -> tuple[CraneModel, np.ndarray, np.ndarray]:
    model = CraneModel()
    x0 = sc.initial_state(model.params)
    u = INPUT_FACTOR * sc.holding_inputs(model, x0)
    return model, x0, u


def main() -> None:
    model, x0, u = reference_problem()
    sol = solve_ivp(
        lambda t, x: model.rhs(t, x, u),
        (0.0, T_END),
        x0,
        method="DOP853",
        t_eval=T_OUT,
        rtol=1e-12,
        atol=1e-12,
    )
    assert sol.success, sol.message
    out = Path(__file__).with_name("crane_open_loop.csv")
    header = "t," + ",".join(STATE_NAMES)
    np.savetxt(out, np.column_stack([sol.t, sol.y.T]), delimiter=",", header=header,
               comments="", fmt="%.17g")  # fmt: skip
    print(f"wrote {out} ({len(sol.t)} rows, {sol.nfev} rhs evaluations)")


if __name__ == "__main__":
    main()
