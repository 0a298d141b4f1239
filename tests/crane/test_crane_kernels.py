"""The Numba kernels agree with the NumPy reference (1e-12 relative) for every reading."""

from __future__ import annotations

import numpy as np
import pytest

from telecrane.crane import CraneModel, ModelOptions
from telecrane.crane import kernels as K
from telecrane.disturbances import ActuatorFaults, WindPulse, fault_force_nb

OPTIONS = [
    ModelOptions(),
    ModelOptions(b2_corrected=False),
    ModelOptions(spring_ref="nominal"),
    ModelOptions(luff_input="geometric", wind_map="geometric"),
]
RTOL = 1e-12


def _close(name, got, ref, scale=None):
    """|got - ref| <= RTOL * scale, scale = max |ref| per component (or given)."""
    got, ref = np.asarray(got), np.asarray(ref)
    scale = np.maximum(np.abs(ref), 1.0) if scale is None else scale
    err = np.max(np.abs(got - ref) / scale)
    assert err <= RTOL, f"{name}: largest relative difference {err:.3e} > {RTOL:g}"


@pytest.mark.parametrize("opts", OPTIONS, ids=lambda o: f"{o}")
def test_kernels_match_numpy_reference(opts, states):
    model = CraneModel(options=opts)
    p = model.packed
    assert p.shape == (K.N_PACKED,) and p.dtype == np.float64
    rng = np.random.default_rng(3)
    wind = WindPulse().amplitudes
    M = np.empty((5, 5))
    b, G, F = np.empty(5), np.empty(5), np.empty(5)
    Q = np.empty(5)
    dx = np.empty(10)
    Meq, Lnom, Jua = np.empty((3, 3)), np.empty(3), np.empty(3)
    weq = np.empty(3)
    for x in states[:60]:
        q, dq = x[:5], x[5:]
        u = rng.normal(size=3) * [300.0, 2e5, 1e4]
        fault = rng.normal(size=3) * [1.0, 10.0, 1.0]
        K.mass_matrix_nb(p, q, M)
        _close("M", M, model.mass_matrix(q), scale=np.max(np.abs(model.mass_matrix(q))))
        K.terms_nb(p, q, dq, b, G, F)
        b_r, G_r, F_r = model.terms(q, dq)
        for nm, got, ref in (("b", b, b_r), ("G", G, G_r), ("F", F, F_r)):
            _close(nm, got, ref)
        K.generalized_force_nb(p, q, dq, u, wind, fault, Q)
        Q_r = model.generalized_force(q, dq, u, wind=wind, fault=fault)
        _close("Q", Q, Q_r)
        K.rhs_nb(p, x, Q, dx)
        # the kernel solves M qdd = r by the Schur complement, the reference by LU
        _close("rhs", dx, np.concatenate([dq, model.accelerations(q, dq, Q_r)]))
        K.reduced_nb(p, q, dq, Meq, Lnom, Jua)
        red = model.reduced(q, dq)
        _close("Meq", Meq, red.Meq, scale=np.max(np.abs(red.Meq)))
        _close("L_nom", Lnom, red.L_nom)
        _close("Jua", Jua, red.Jua)
        K.weq_nb(p, q, wind, weq)
        _close("Weq", weq, model.weq(q, wind))


def test_rhs_compiled_equals_rhs(states):
    model = CraneModel()
    u = np.array([300.0, 2.2e5, 8e3])
    for x in states[:30]:
        _close("rhs_compiled", model.rhs_compiled(0.0, x, u), model.rhs(0.0, x, u))


@pytest.mark.parametrize("mode", ["literal", "efficiency80"])
@pytest.mark.parametrize("luff", ["printed", "geometric"])
def test_fault_kernel_matches_reference(mode, luff, states):
    model = CraneModel(options=ModelOptions(luff_input=luff))
    faults = ActuatorFaults(luff_fault_mode=mode).for_model(model)
    pf = faults.packed
    out = np.empty(3)
    u = np.array([300.0, 2.2e5, 8e3])
    for i, t in enumerate(np.linspace(0.0, 45.0, 91)):
        x = states[i]
        fault_force_nb(pf, t, x[:5], x[5:], u, out)
        ref = faults.force(t, x[:5], x[5:], u)
        np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-300)
    # absent faults are a packed vector too, and give exactly zero
    fault_force_nb(ActuatorFaults.none().packed, 31.0, x[:5], x[5:], u, out)
    assert np.all(out == 0.0)
