"""CraneParams / ModelOptions validation and the hand values of Table 1 and Section 4.1."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from telecrane.crane import CraneModel, CraneParams, ModelOptions
from telecrane.crane import operating_point as sc
from telecrane.crane.params import cylinder_arm, cylinder_length
from telecrane.errors import ConfigError, ModelError


def test_defaults_are_table_1():
    p = CraneParams()
    assert (p.mp, p.lt, p.lb, p.mt, p.mb, p.Jt, p.Jb) == (300, 7, 11, 1200, 2200, 13800, 24000)
    assert (p.kp, p.bp, p.kl, p.bl, p.ke, p.be) == (28000, 120, 240000, 450, 27000, 180)
    assert (p.Rh, p.Jh, p.a, p.d, p.n, p.k, p.eta, p.g) == (0.4, 17090, 4, 5.5, 9, 0.3, 0.97, 9.81)
    assert math.isclose(math.degrees(p.gamma), 45.0) and math.isclose(math.degrees(p.lam), 5.0)
    assert p.T0 == pytest.approx(300 * 9.81 / 4, rel=1e-15)


@pytest.mark.parametrize(
    ("name", "value", "fragment"),
    [
        ("mp", -1.0, "> 0"),
        ("lb", 0.0, "> 0"),
        ("kp", -5.0, "> 0"),
        ("bp", -0.1, ">= 0"),
        ("eta", 1.5, "(0, 1]"),
        ("psi0", 30.0, "radians"),
        ("lam", math.radians(50), "lam < gamma"),
        ("Jh", float("nan"), "finite"),
        ("mt", "1200", "real number"),
    ],
)
def test_bad_parameters_name_field_value_and_constraint(name, value, fragment):
    with pytest.raises(ConfigError) as err:
        CraneParams(**{name: value})
    msg = str(err.value)
    assert f"CraneParams.{name}" in msg and fragment in msg and repr(value) in msg, msg


def test_replace_revalidates_and_zero_damping_is_allowed():
    p = dataclasses.replace(CraneParams(), bp=0.0, bl=0.0, be=0.0)
    assert p.bp == 0.0
    with pytest.raises(ConfigError, match="mp"):
        dataclasses.replace(p, mp=0.0)


@pytest.mark.parametrize(
    ("kw", "fragment"),
    [
        ({"spring_ref": "rest"}, "spring_ref"),
        ({"luff_input": "exact"}, "luff_input"),
        ({"wind_map": None}, "wind_map"),
        ({"b2_corrected": 1}, "b2_corrected"),
    ],
)
def test_bad_options(kw, fragment):
    with pytest.raises(ConfigError, match=fragment):
        ModelOptions(**kw)


def test_static_deformations_and_initial_state_hand_values():
    p = CraneParams()
    q_bar, s_bar = sc.static_deformations(p)
    # hand values of the spec (1.4): s_bar = 300 * 9.81 / (4 * 28000)
    assert s_bar == pytest.approx(0.0262768, abs=5e-8)
    assert q_bar == pytest.approx(0.3005928, abs=5e-8)
    x0 = sc.initial_state(p)
    np.testing.assert_allclose(
        x0, [0, math.pi / 6, 0.6994072, 5.0262768, 0, 0, 0, 0, 0, 0], atol=5e-8
    )


def test_luff_cylinder_geometry_hand_values():
    p = CraneParams()
    assert cylinder_length(p, math.radians(30)) == pytest.approx(8.7972, abs=5e-5)
    assert cylinder_length(p, math.radians(60)) == pytest.approx(11.3332, abs=5e-5)
    assert cylinder_arm(p, math.radians(30)) == pytest.approx(5.2875, abs=5e-5)
    assert cylinder_arm(p, math.radians(60)) == pytest.approx(4.3013, abs=5e-5)
    # the arm is the derivative of the length (central difference, error O(h^2) ~ 1e-10)
    h = 1e-5
    for psi in (0.2, 0.5, 1.0, 1.3):
        fd = (cylinder_length(p, psi + h) - cylinder_length(p, psi - h)) / (2 * h)
        assert cylinder_arm(p, psi) == pytest.approx(fd, rel=1e-8)


def test_targets_consistent_and_paper():
    p = CraneParams()
    np.testing.assert_allclose(sc.target(p), [18.2612859, math.pi / 3, 1.5, 3.0, 0.0], atol=5e-8)
    assert sc.target(p, spring_ref="nominal")[0] == pytest.approx(18.75, abs=1e-12)
    assert sc.target(p, phi_d_mode="paper")[0] == pytest.approx(20.0, abs=1e-12)
    with pytest.raises(ConfigError, match="phi_d_mode"):
        sc.target(p, phi_d_mode="exact")
    # 'consistent' means: the rope is at its rest stretch at the target
    for ref in ("initial", "nominal"):
        model = CraneModel(options=ModelOptions(spring_ref=ref))
        assert model.rope_stretch(sc.target(p, spring_ref=ref)) == pytest.approx(0, abs=1e-12)


@pytest.mark.parametrize("luff", ["printed", "geometric"])
def test_holding_inputs_hand_values_and_static_equilibrium(luff):
    model = CraneModel(options=ModelOptions(luff_input=luff))
    x0 = sc.initial_state(model.params)
    u0 = sc.holding_inputs(model, x0)
    # spec 1.4: Ua0 = [294.3 N m, 220735.52 N, 8093.25 N]; geometric: Fl arm = Fl cos(psi0)
    fl = 220735.52 if luff == "printed" else 220735.52 * math.cos(math.pi / 6) / 5.287478
    np.testing.assert_allclose(u0, [294.3, fl, 8093.25], atol=5e-3)
    dx = model.rhs(0.0, x0, u0)
    assert np.max(np.abs(dx)) < 1e-9, f"largest |dx/dt| at rest: {np.max(np.abs(dx)):.3e}"
    dxc = model.rhs_compiled(0.0, x0, u0)
    assert np.max(np.abs(dxc)) < 1e-9, f"largest |dx/dt| (compiled): {np.max(np.abs(dxc)):.3e}"


def test_nominal_references_start_with_stretched_rope():
    model = CraneModel(options=ModelOptions(spring_ref="nominal"))
    x0 = sc.initial_state(model.params)
    q_bar, s_bar = sc.static_deformations(model.params)
    assert model.rope_stretch(x0[:5]) == pytest.approx(4 * s_bar - q_bar, abs=1e-12)
    assert model.rope_stretch(x0[:5]) == pytest.approx(-0.1955, abs=5e-5)
    u0 = sc.holding_inputs(model, x0)
    sdd = model.rhs(0.0, x0, u0)[8]
    # spec item 4: sddot(0) is about 73 m/s^2 with the nominal references
    assert sdd == pytest.approx(73.0, abs=0.5)


@pytest.mark.parametrize(
    ("what", "args", "fragment"),
    [
        ("mass_matrix", ([0, 0.5, 1, 0.0, 0],), "s > 0"),
        ("mass_matrix", ([0, 0.5, 1, -1.0, 0],), "s > 0"),
        ("mass_matrix", ([0, 0.5, 1, 5.0],), "shape (5,)"),
        ("rhs", (0.0, [0, 0.5, 1, 5, 0, 0, np.nan, 0, 0, 0], [0, 0, 0]), "finite"),
        ("rhs", (0.0, [0, 0.5, 1, 5, 0, 0, 0, 0, 0, 0], [0, 0]), "shape (3,)"),
        ("rhs_compiled", (0.0, [0, 0.5, 1, 5, 0, 0, 0, 0, 0, 0], [0, 0, 0, 0]), "shape (3,)"),
        ("rhs_compiled", (0.0, [0, 0.5, 1, 5, np.inf, 0, 0, 0, 0, 0], [0, 0, 0]), "finite"),
        ("reduced", ([0, 0.5, 1, 5, 0], [0, 0, 0, 0]), "shape (5,)"),
        ("terms", ([0, 0.5, 1, 5, 0], "abc"), "dq"),
        ("energy", ([0, 0.5, 1, 0, 0, 0, 0, 0, 0, 0],), "s > 0"),
    ],
)
def test_bad_states_and_inputs_raise_model_error(what, args, fragment):
    model = CraneModel()
    with pytest.raises(ModelError) as err:
        getattr(model, what)(*args)
    assert fragment in str(err.value), str(err.value)


def test_model_rejects_wrong_types():
    with pytest.raises(ConfigError, match="CraneParams"):
        CraneModel(params={"mp": 300})
    with pytest.raises(ConfigError, match="params"):
        CraneModel().rhs(0.0, sc.initial_state(CraneParams()), [0, 0, 0], {"mp": 1})


def test_model_pickles_hashes_and_packed_is_a_copy():
    import pickle

    model = CraneModel(options=ModelOptions(spring_ref="nominal"))
    p1 = model.packed
    p1[0] = -1.0  # mutating the returned array must not change the model
    assert model.packed[0] == model.params.mp
    clone = pickle.loads(pickle.dumps(model))
    assert clone == model and hash(clone) == hash(model)
    np.testing.assert_array_equal(clone.packed, model.packed)
    x = sc.initial_state(model.params)
    np.testing.assert_array_equal(clone.rhs(0.0, x, [1.0, 2.0, 3.0]), model.rhs(0.0, x, [1, 2, 3]))


def test_explicit_references_keep_a_perturbed_plant_on_the_nominal_rest():
    """A heavier payload on the nominal references sags: s accelerates downward at t = 0."""
    from telecrane.disturbances import PAPER_UNCERTAINTY_CASES

    nominal = CraneModel()
    heavy_params = PAPER_UNCERTAINTY_CASES[0].apply(nominal.params)
    own = CraneModel(params=heavy_params)
    kept = CraneModel(params=heavy_params, references=nominal.references)
    x0 = sc.initial_state(nominal.params)
    # on its own references the heavy plant has its own equilibrium (q_bar, s_bar change)
    x_own = sc.initial_state(heavy_params)
    assert np.max(np.abs(own.rhs(0.0, x_own, sc.holding_inputs(own, x_own)))) < 1e-9
    # on the nominal references, under the nominal holding inputs, the extra 300 kg pulls s out
    sdd = kept.rhs(0.0, x0, sc.holding_inputs(nominal, x0))[8]
    assert sdd > 1.0, sdd
    with pytest.raises(ConfigError, match="references"):
        CraneModel(references=nominal.references._replace(s0=-1.0))


def test_old_crane_scenario_module_is_a_deprecated_alias():
    """``telecrane.crane.scenario`` (the former name of operating_point) warns and re-exports
    the very same objects; the statics are the model's."""
    import importlib
    import sys

    from telecrane.crane import model as crane_model

    sys.modules.pop("telecrane.crane.scenario", None)
    with pytest.warns(DeprecationWarning, match="telecrane.crane.operating_point"):
        old = importlib.import_module("telecrane.crane.scenario")
    for name in old.__all__:
        assert getattr(old, name) is getattr(sc, name), name
    assert sc.spring_references is crane_model.spring_references
    assert sc.static_deformations is crane_model.static_deformations


def test_initial_state_is_the_initial_spring_references():
    p = CraneParams()
    x0 = sc.initial_state(p)
    r = sc.spring_references(p, "initial")
    assert np.array_equal(x0[:4], [r.phi0, r.psi0, r.q0, r.s0]) and not np.any(x0[4:])
    q_bar, s_bar = sc.static_deformations(p)
    assert x0[2] == p.q0 - q_bar and x0[3] == p.s0 + s_bar


def test_holding_inputs_is_a_model_method_with_a_public_state_check():
    model = CraneModel()
    x0 = sc.initial_state(model.params)
    assert np.array_equal(model.holding_inputs(x0), sc.holding_inputs(model, x0))
    with pytest.raises(ModelError, match=r"rope length s"):
        model.check_x(np.r_[x0[:3], -1.0, x0[4:]])
    with pytest.raises(ModelError):
        model.holding_inputs(np.zeros(9))
