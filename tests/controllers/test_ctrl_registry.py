"""Registry, configuration validation and bad input."""

from __future__ import annotations

import dataclasses
import inspect
import json
import math
from typing import ClassVar, NamedTuple

import numba
import numpy as np
import pytest

from telecrane.controllers import (
    CONTROLLERS,
    FOC,
    NFOC,
    PID,
    SMC,
    ActuatorLimits,
    CompiledController,
    Controller,
    NFOCConfig,
    NFOCRobust,
    SMCConfig,
    StabilisedPID,
    config_from_dict,
    controller_from_config,
    controller_names,
    make_config,
    make_controller,
    register_controller,
    unregister_controller,
)
from telecrane.crane.kernels import reduced_nb
from telecrane.errors import ConfigError


def test_registry_names_and_types():
    assert CONTROLLERS == ("nfoc", "nfoc-robust", "foc", "smc", "pid", "pid-stabilised")
    kinds = [NFOC, NFOCRobust, FOC, SMC, PID, StabilisedPID]
    for name, cls in zip(CONTROLLERS, kinds):
        c = make_controller(name)
        assert type(c) is cls and c.name == name and c.config.name == name


def test_table2_defaults():
    c = make_controller("nfoc").config
    assert c.alpha == 0.9 and c.lam == (0.9, 0.35, 0.6) and c.eta == (0.012, 0.015, 0.014)
    assert c.rho == ((1.0, 0.0), (0.0, 1.1), (0.0, 0.0)) and c.W0 == ((0.0,) * 3,) * 5
    s = make_controller("smc").config
    assert s.K == (250.0, 210.0, 220.0) and s.rho == ((1.1, 0.0), (0.0, 0.9), (0.3, 0.0))
    p = make_controller("pid").config
    assert p.Ki == ((0.8, 0.0), (0.0, 0.9), (0.0, 0.0))


def test_unknown_controller_lists_valid_names():
    with pytest.raises(ConfigError) as exc:
        make_controller("lqr")
    for name in CONTROLLERS:
        assert name in str(exc.value)


@pytest.mark.parametrize("alpha", [0.0, -0.1, 1.0001, 2, math.nan, math.inf, "x"])
@pytest.mark.parametrize("name", ["nfoc", "foc"])
def test_alpha_outside_unit_interval(name, alpha):
    with pytest.raises(ConfigError, match=r"0 < alpha <= 1"):
        make_controller(name, alpha=alpha)


@pytest.mark.parametrize(
    ("name", "kw", "match"),
    [
        ("nfoc", {"lam": (1.0, 2.0)}, "lam: expected 3 values"),
        ("nfoc", {"lam": (1.0, -2.0, 1.0)}, "positive"),
        ("nfoc", {"rho": np.ones((2, 3))}, "rho: expected a 3x2 matrix"),
        ("nfoc", {"beta": (1.0,) * 4}, "beta: expected 5 values"),
        ("nfoc", {"W0": np.zeros((6, 3))}, "W0: expected a 5x3 matrix"),
        ("nfoc", {"eta": np.ones((3, 3))}, "off-diagonal"),
        ("nfoc", {"outer": "grunwald"}, "outer"),
        ("nfoc", {"history": "slow"}, "history"),
        ("nfoc", {"tol": 1.0}, "tol"),
        ("nfoc", {"use_model": "yes"}, "True or False"),
        ("nfoc", {"switching": "sign", "boundary": 0.1}, "no boundary"),
        ("nfoc", {"switching": "sat", "boundary": -1.0}, "positive width"),
        ("smc", {"K": 250.0}, "K: expected 3 values"),
        ("smc", {"sign": "plus"}, "sign"),
        ("smc", {"alpha": 0.9}, "unknown option"),
        ("pid", {"Ki": np.zeros((2, 3))}, "Ki: expected a 3x2"),
        ("pid", {"Kp": (1.0, np.nan, 1.0)}, "finite"),
        ("pid-stabilised", {"r": (0.0, 1.0, 1.0)}, "positive"),
    ],
)
def test_bad_gains_are_clear_errors(name, kw, match):
    with pytest.raises(ConfigError, match=match):
        make_controller(name, **kw)


def test_diagonal_matrix_gains_are_accepted():
    c = NFOCConfig(lam=np.diag([0.9, 0.35, 0.6]), beta=np.diag([2.2, 2.9, 3.1, 2.4, 3.05]))
    assert c == NFOCConfig()


def test_config_round_trip_through_json():
    for name in CONTROLLERS:
        cfg = make_config(name)
        d = json.loads(json.dumps(cfg.to_dict()))
        assert d["name"] == name
        assert config_from_dict(d) == cfg
    cfg = make_config("smc", switching="tanh", boundary=0.2)
    assert config_from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    with pytest.raises(ConfigError, match="'name'"):
        config_from_dict({"alpha": 0.9})
    with pytest.raises(ConfigError, match="expected one of"):
        controller_from_config(object())
    with pytest.raises(ConfigError, match="expected a SMCConfig"):
        SMC(NFOCConfig())
    assert isinstance(controller_from_config(SMCConfig()), SMC)


def test_run_arguments_are_validated(model, ref, x0):
    c = make_controller("nfoc")
    with pytest.raises(ConfigError, match="ref: expected 5"):
        c.init(model, ref[:4], x0, 1e-3, 10)
    with pytest.raises(ConfigError, match="x0: expected 10"):
        c.init(model, ref, x0[:5], 1e-3, 10)
    with pytest.raises(ConfigError, match="Ts: expected"):
        c.init(model, ref, x0, 0.0, 10)
    with pytest.raises(ConfigError, match="n_steps: expected"):
        c.compile(model, ref, x0, 1e-3, 0)
    with pytest.raises(ConfigError, match=r"expected a telecrane\.crane\.CraneModel"):
        c.init("model", ref, x0, 1e-3, 10)
    with pytest.raises(ConfigError, match="WindPulse"):
        make_controller("foc").with_truth(model, wind=(1.0, 2.0, 3.0))
    st = c.init(model, ref, x0, 1e-3, 10)
    with pytest.raises(ConfigError, match="shape"):
        c.step(st, 0, 0.0, x0[:9])


def test_controllers_and_states_pickle(model, ref, x0):
    """Sweeps ship configs and controllers to worker processes: they must pickle."""
    import pickle

    for name in CONTROLLERS:
        c = make_controller(name)
        c2 = pickle.loads(pickle.dumps(c))
        assert type(c2) is type(c) and c2.config == c.config
    st = make_controller("nfoc").init(model, ref, x0, 1e-3, 20)
    st2 = pickle.loads(pickle.dumps(st))
    assert st2.state.k == st.state.k and np.array_equal(st2.state.W, st.state.W)


@pytest.mark.parametrize("n_steps", [1, 2])
def test_very_short_runs(model, ref, x0, n_steps):
    """n_steps = 1 or 2 with the fast history (its kernel needs more than one step of range)."""
    for name in CONTROLLERS:
        c = make_controller(name)
        st = c.init(model, ref, x0, 1e-3, n_steps)
        cc = c.compile(model, ref, x0, 1e-3, n_steps)
        u2, i2 = np.zeros(3), np.zeros(6)
        for k in range(n_steps + 1):
            st, u, _ = c.step(st, k, k * 1e-3, x0)
            cc.step_fn(cc.params, cc.state, k, k * 1e-3, x0, u2, i2)
            assert np.all(np.isfinite(u)) and np.allclose(u, u2, rtol=1e-12)


@pytest.mark.parametrize("name", ["nfoc", "smc", "pid"])
def test_non_finite_state_is_refused_by_step(name, model, ref, x0):
    from telecrane.errors import ModelError

    ctrl = make_controller(name)
    st = ctrl.init(model, ref, x0, 1e-3, 10)
    x = np.array(x0, dtype=float)
    x[6] = np.nan
    with pytest.raises(ModelError, match="non-finite entries at indices \\[6\\]"):
        ctrl.step(st, 0, 0.0, x)


@pytest.mark.parametrize(
    ("name", "kw"),
    [
        ("nfoc", {"alpha": "0.9"}),
        ("nfoc", {"alpha": True}),
        ("nfoc", {"lam": ["1", "1", "1"]}),
        ("nfoc-robust", {"eta": (0.1, True, 0.1)}),
        ("smc", {"rho": [["1", 0], [0, 1], [0, 0]]}),
        ("nfoc", {"tol": "1e-9"}),
    ],
)
def test_strings_and_booleans_are_not_numbers(name, kw):
    with pytest.raises(ConfigError, match="expected"):
        make_controller(name, **kw)


def test_a_long_value_is_cut_in_the_message():
    with pytest.raises(ConfigError) as exc:
        make_controller("nfoc", lam=list(range(100_000)))
    assert len(str(exc.value)) < 400


# ---------------------------------------------------------------------------------------------
# a user-defined controller, added with register_controller (docs/controllers.md)
# ---------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class ToyConfig:
    """A proportional correction around the nominal holding input (a toy, not a good law)."""

    name: ClassVar[str] = "toy"
    kp: float = 0.0


class ToyParams(NamedTuple):
    p: np.ndarray
    qd: np.ndarray
    kp: float


class ToyState(NamedTuple):
    k: np.ndarray
    Meq: np.ndarray
    Lnom: np.ndarray
    Jua: np.ndarray


@numba.njit(cache=True)
def toy_step_nb(params, state, k, t, x, u_out, info_out):
    reduced_nb(params.p, x[:5], x[5:], state.Meq, state.Lnom, state.Jua)
    for i in range(3):
        e = x[i] - params.qd[i]
        u_out[i] = state.Lnom[i] / state.Jua[i] - params.kp * e
        info_out[i] = e
        info_out[3 + i] = 0.0
    state.k[0] = k + 1


class Toy(Controller):
    config_class = ToyConfig
    name = "toy"

    def compile(self, model, ref, x0, Ts, n_steps):
        params = ToyParams(model.packed, np.array(ref, dtype=float), float(self.config.kp))
        state = ToyState(np.zeros(1, np.int64), np.zeros((3, 3)), np.zeros(3), np.zeros(3))
        return CompiledController(toy_step_nb, params, state)


@pytest.fixture
def toy():
    register_controller("toy", Toy, ToyConfig)
    yield
    unregister_controller("toy")


def test_a_registered_controller_simulates_through_paper_scenario(toy, model):
    """Registered without editing the registry: paper_scenario, both engines and the config
    route know it. The toy holds the nominal crane at rest (kp = 0) and, with kp > 0, both
    engines run the one kernel (same inputs to round-off of the plant integration)."""
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    assert "toy" in controller_names() and "toy" not in CONTROLLERS
    assert type(controller_from_config(config_from_dict({"name": "toy", "kp": 2.0}))) is Toy
    res = simulate(paper_scenario("toy", t_end=0.5))
    assert res.ok and np.max(np.abs(res.x - res.x[0])) < 1e-12
    hold = model.holding_inputs(res.x[0])
    np.testing.assert_allclose(res.u, np.tile(hold, (res.u.shape[0], 1)), rtol=1e-12)
    scn = paper_scenario("toy", t_end=0.5, kp=5e4)
    a, b = simulate(scn, engine="compiled"), simulate(scn, engine="numpy")
    assert np.max(np.abs(a.x - a.x[0])) > 1e-4  # the correction moves the crane
    np.testing.assert_allclose(b.u, a.u, rtol=1e-9, atol=1e-6)


def test_registration_checks_the_contract(toy):
    class NoCompile(Controller):
        config_class = ToyConfig
        name = "toy2"

    @dataclasses.dataclass(frozen=True)
    class Toy2Config:
        name: ClassVar[str] = "toy2"

    with pytest.raises(ConfigError, match="taken"):
        register_controller("toy", Toy, ToyConfig)
    with pytest.raises(ConfigError, match=r"does not implement \['compile'\]"):
        register_controller("toy2", NoCompile, Toy2Config)
    with pytest.raises(ConfigError, match="derive from"):
        register_controller("toy2", object, Toy2Config)
    with pytest.raises(ConfigError, match="attribute 'name' is 'toy3'"):
        register_controller("toy3", Toy, Toy2Config)
    with pytest.raises(ConfigError, match="added with register_controller"):
        unregister_controller("nfoc")
    with pytest.raises(TypeError, match="abstract"):
        NoCompile()


def test_every_builtin_controller_derives_from_the_abstract_base():
    assert inspect.isabstract(Controller)
    for name in CONTROLLERS:
        assert isinstance(make_controller(name), Controller), name
    assert isinstance(ActuatorLimits(u_max=1e7).wrap(make_controller("smc")), Controller)
