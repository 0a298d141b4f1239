"""The generated C laws against telecrane's compiled Python path (recorded states, 1e-12).

Every controller and alpha in {1, 0.95, 0.9} for nfoc/foc, on a 2.5 s run with the wind pulse
and the three faults moved early (so every disturbance path is exercised), and the full 45 s
paper run (wind + faults) for nfoc and foc at alpha = 0.9 (slow). The C step is fed the states
the Python run recorded and must return its inputs to 1e-12 relative at every sample; samples
whose sliding variable is within round-off of zero may differ by the switching term and are
counted (the counts are printed; so far they are all 0).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from telecrane.controllers import ActuatorLimits
from telecrane.disturbances import ActuatorFaults
from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate

from .c_helpers import build_controller, compare_u, replay, require_cc, short_scenario

#: The three faults early, with the luffing fault read as an 80 % loss of the cylinder force.
EFF80 = ActuatorFaults(
    t_on=(1.0, 0.8, 1.2), t_off=(math.inf, 1.6, math.inf), luff_fault_mode="efficiency80"
)

CASES = [
    ("nfoc", 0.9),
    ("nfoc", 0.95),
    ("nfoc", 1.0),
    ("nfoc-robust", 0.9),
    ("nfoc-robust", 0.95),
    ("nfoc-robust", 1.0),
    ("foc", 0.9),
    ("foc", 0.95),
    ("foc", 1.0),
    ("smc", None),
    ("pid", None),
    ("pid-stabilised", None),
]


def _check_replay(scn, tmp_path, label: str, rtol: float = 1e-12) -> None:
    require_cc()
    res = simulate(scn)
    cc = build_controller(scn, tmp_path)
    U, info = replay(cc, res)
    worst, n_sw = compare_u(U, res.u, res.e, rtol=rtol)
    np.testing.assert_allclose(info[:, :3], res.e, rtol=1e-12, atol=1e-15)
    # Lhat is tiny or zero in most runs (the RBF nodes sit far from the drum error early on):
    # compare it on its own scale, and exactly where telecrane's is exactly zero
    scale = float(np.max(np.abs(res.Lhat)))
    dL = float(np.max(np.abs(info[:, 3:] - res.Lhat)))
    assert dL <= 1e-10 * scale if scale > 0 else dL == 0.0, f"Lhat differs by {dL:.3e}"
    print(
        f"{label}: {len(res.t)} samples, max rel {worst:.2e}, switching samples {n_sw}, "
        f"max |Lhat| {scale:.2e}"
    )


@pytest.mark.parametrize(("controller", "alpha"), CASES, ids=lambda v: str(v))
def test_c_step_matches_python_short(tmp_path, controller, alpha):
    scn = short_scenario(controller, alpha)
    _check_replay(scn, tmp_path, f"{controller} alpha={alpha} (2.5 s)")


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["nfoc", "nfoc-robust", "foc"])
def test_c_step_matches_python_paper_run(tmp_path, controller):
    scn = paper_scenario(controller, alpha=0.9, disturbance="wind+faults")
    assert scn.t_end == 45.0
    # The start weights e_k of the fractional operators: telecrane tabulates them with numpy's
    # power, which on a CPU with AVX-512 (numpy's SVML kernels) differs from libm's pow, the C
    # rule's, in the last bit at ~5 % of k. nfoc-robust's observer carries such a difference
    # over 45,000 samples to 4.4e-12; with numpy's AVX-512 kernels off, C and Python are
    # bit-identical (test_c_step_is_bit_identical_with_libm_pow, docs/export.md)
    rtol = 1e-11 if controller == "nfoc-robust" and _avx512_dispatch() else 1e-12
    _check_replay(scn, tmp_path, f"{controller} alpha=0.9 (45 s paper run)", rtol=rtol)


def _avx512_dispatch() -> list[str]:
    """numpy's AVX-512 dispatch targets this CPU runs (SVML power, exp, ...); [] if none."""
    from numpy._core import _multiarray_umath as um

    return [
        f
        for f in um.__cpu_dispatch__
        if (f == "X86_V4" or f.startswith("AVX512")) and um.__cpu_features__.get(f)
    ]


_REPLAY_SCRIPT = """
import json, sys, warnings
from pathlib import Path
import numpy as np
warnings.simplefilter("error")
from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate
from tests.export.c_helpers import build_controller, replay, u_errors
scn = paper_scenario("nfoc-robust", alpha=0.9, disturbance="wind+faults")
res = simulate(scn)
U, info = replay(build_controller(scn, Path(sys.argv[1])), res)
print(json.dumps({
    "max_rel": float(np.max(u_errors(U, res.u))),
    "samples_differing": int(np.sum(np.any(U != res.u, axis=1))),
    "lhat_differing": int(np.sum(np.any(info[:, 3:] != res.Lhat, axis=1))),
}))
"""


@pytest.mark.slow
def test_c_step_is_bit_identical_with_libm_pow(tmp_path):
    """nfoc-robust, 45 s: with numpy's AVX-512 kernels off, telecrane's start weights come from
    libm's pow like the C rule's, and the C step returns telecrane's u bit for bit."""
    require_cc()
    features = _avx512_dispatch()
    if not features:
        pytest.skip("numpy dispatches no AVX-512 kernels here: the paper-run test is this test")
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": " ".join(features)}
    env["PYTHONPATH"] = os.pathsep.join([str(root), env.get("PYTHONPATH", "")])
    proc = subprocess.run(
        [sys.executable, "-c", _REPLAY_SCRIPT, str(tmp_path)],
        capture_output=True, text=True, env=env, cwd=root, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    print(f"nfoc-robust 45 s, numpy without {features}: {out}")
    assert out["max_rel"] <= 1e-12, out
    assert out["samples_differing"] == 0 and out["lhat_differing"] == 0, out


@pytest.mark.parametrize(
    ("controller", "overrides"),
    [
        ("nfoc", {"alpha": 0.3}),  # outer order 2(1 - alpha) > 1: the split operator
        ("nfoc", {"alpha": 0.9, "history": "exact"}),
        ("nfoc", {"alpha": 0.9, "switching": "tanh", "boundary": 0.02}),
        ("nfoc", {"alpha": 0.9, "switching": "sat"}),
        ("nfoc", {"alpha": 0.95, "use_model": False}),
        # wide RBF nodes and fast adaptation: Lhat reaches a few N m within the second
        ("nfoc", {"alpha": 0.9, "widths": (30.0,) * 5, "beta": (2e3,) * 5}),
        ("nfoc", {"alpha": 0.9, "outer": "caputo"}),
        ("nfoc-robust", {"alpha": 0.9, "derivative_from": "positions"}),
        ("nfoc-robust", {"alpha": 1.0, "use_estimator": False}),
        ("nfoc-robust", {"alpha": 0.95, "leakage": 0.5, "rate_nodes": True, "rbf_grid": (2, 4)}),
        ("nfoc-robust", {"alpha": 1.0, "theta_max": (0.01, 0.01, 0.01)}),  # projection active
        ("smc", {"switching": "sigmoid", "sign": "+"}),
        ("foc", {"alpha": 0.9, "faults": EFF80}),
    ],
    ids=lambda v: str(v) if isinstance(v, str) else ",".join(f"{k}" for k in v),
)
def test_c_step_options(tmp_path, controller, overrides):
    kw = dict(overrides)
    alpha = kw.pop("alpha", None)
    scn = short_scenario(controller, alpha, t_end=1.0, **kw)
    _check_replay(scn, tmp_path, f"{controller} {overrides}")


def test_c_step_with_actuator_limits(tmp_path):
    lim = ActuatorLimits(u_max=(4e4, 6e5, 2e4), du_max=(2e5, 1e6, 1e5), u_init=(-1e4, 3e5, 0.0))
    scn = short_scenario("nfoc", 0.9, t_end=1.0, limits=lim)
    res = simulate(scn)
    assert np.any(np.abs(res.u) >= np.array([4e4, 6e5, 2e4]) * (1 - 1e-12))  # limits active
    _check_replay(scn, tmp_path, "nfoc limited")
