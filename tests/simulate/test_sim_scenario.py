"""Scenario: validation, the paper's cases, and the strict dict round trip (JSON and TOML)."""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib

import numpy as np
import pytest

from telecrane.crane.operating_point import initial_state, target
from telecrane.crane.params import CraneParams
from telecrane.errors import ConfigError
from telecrane.scenario import Scenario, SensorNoise, paper_scenario


def test_paper_scenario_cases():
    s = paper_scenario("nfoc", alpha=0.95, disturbance="wind+faults")
    assert s.controller.name == "nfoc" and s.controller.alpha == 0.95
    assert s.wind is not None and s.faults is not None
    assert s.Ts == 1e-3 and s.t_end == 45.0 and s.substeps == 1 and s.mode == "sampled"
    assert s.n_steps == 45001
    np.testing.assert_array_equal(s.resolved_x0(), initial_state(CraneParams()))
    np.testing.assert_array_equal(s.resolved_ref(), target(CraneParams()))
    assert s.resolved_ref()[0] == pytest.approx(18.2612859, abs=1e-7)
    none = paper_scenario("smc")
    assert none.wind is None and none.faults is None and none.controller.name == "smc"
    w = paper_scenario("pid", disturbance="wind")
    assert w.wind is not None and w.faults is None
    # controller options pass through, scenario fields too
    s2 = paper_scenario("nfoc", alpha=1.0, use_estimator=False, history="exact", t_end=2.0)
    assert s2.controller.use_estimator is False and s2.controller.history == "exact"
    assert s2.t_end == 2.0


def test_paper_scenario_uncertainty_acts_on_plant_only():
    s = paper_scenario("nfoc", alpha=0.95, uncertainty={"mp": 1.0, "bp": -0.2})
    assert s.plant.mp == 600.0 and s.plant.bp == pytest.approx(96.0)
    assert s.nominal.mp == 300.0
    assert s.uncertainty == {"mp": 1.0, "bp": -0.2}
    # the true plant starts at its own static equilibrium: a longer rope stretch
    assert s.resolved_x0()[3] > paper_scenario().resolved_x0()[3]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"controller": "lqr"}, "unknown controller 'lqr'.*nfoc"),
        ({"alpha": 1.5}, "alpha"),
        ({"alpha": 0.0}, "alpha"),
        ({"controller": "smc", "alpha": 0.9}, "integer-order"),
        ({"disturbance": "storm"}, "none.*wind.*wind\\+faults"),
        ({"Ts": 0.0}, "Ts"),
        ({"Ts": -1e-3}, "Ts"),
        ({"Ts": 7e-4}, "multiple of Ts"),
        ({"substeps": 0}, "substeps"),
        ({"mode": "exact"}, "sampled.*continuous"),
        ({"bogus": 1}, "unknown option.*bogus"),
        ({"uncertainty": {"mass": 1.0}}, "mass"),
        ({"x0": [0.0] * 9}, "x0"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_input_is_a_clear_error(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        paper_scenario(**kwargs)


def test_to_dict_is_plain_and_round_trips_through_json():
    s = paper_scenario(
        "nfoc",
        alpha=0.9,
        disturbance="wind+faults",
        uncertainty={"mp": -0.5},
        sensor_noise=SensorNoise(std_psi=1e-4),
        seed=7,
    )
    d = s.to_dict()
    assert {f.name for f in dataclasses.fields(Scenario)} == set(d)

    def plain(v):
        if isinstance(v, dict):
            return all(isinstance(k, str) and plain(x) for k, x in v.items())
        if isinstance(v, list):
            return all(plain(x) for x in v)
        return v is None or isinstance(v, bool | int | float | str)

    assert plain(d)
    assert d["controller"]["name"] == "nfoc" and d["controller"]["alpha"] == 0.9
    back = Scenario.from_dict(json.loads(json.dumps(d)))
    assert back == s
    assert back.to_dict() == d


def test_round_trip_through_toml_with_nones_dropped():
    tomli_w = pytest.importorskip("tomli_w")
    s = paper_scenario("smc", disturbance="wind+faults")

    def strip(v):
        return {k: strip(x) if isinstance(x, dict) else x for k, x in v.items() if x is not None}

    text = tomli_w.dumps(strip(s.to_dict()))
    back = Scenario.from_dict(tomllib.loads(text))
    assert back == s
    assert math.isinf(back.faults.t_off[0])


def test_from_dict_is_strict():
    d = paper_scenario().to_dict()
    with pytest.raises(ConfigError, match=r"unknown key 'Tss'.*valid keys:.*Ts"):
        Scenario.from_dict({**d, "Tss": 1e-3})
    with pytest.raises(ConfigError, match=r"scenario.plant: unknown key 'mass'.*mp"):
        Scenario.from_dict({**d, "plant": {**d["plant"], "mass": 1.0}})
    with pytest.raises(ConfigError, match=r"controller.*unknown key 'gain'.*alpha"):
        Scenario.from_dict({**d, "controller": {**d["controller"], "gain": 1.0}})
    with pytest.raises(ConfigError, match=r"wind: unknown key 'speed'"):
        Scenario.from_dict({**d, "wind": {"speed": 3.0}})
    with pytest.raises(ConfigError, match=r"scenario.plant.*mp"):
        Scenario.from_dict({**d, "plant": {**d["plant"], "mp": "heavy"}})
    with pytest.raises(ConfigError, match="Ts"):
        Scenario.from_dict({**d, "Ts": "1ms"})
    with pytest.raises(ConfigError, match="substeps"):
        Scenario.from_dict({**d, "substeps": 1.5})


def test_from_dict_partial_and_uncertainty_rules():
    s = Scenario.from_dict({"controller": {"name": "smc"}, "t_end": 3.0})
    assert s.controller.name == "smc" and s.t_end == 3.0 and s.wind is None
    # uncertainty without plant derives the plant; with a disagreeing plant it is an error
    s2 = Scenario.from_dict({"uncertainty": {"mp": 1.0}})
    assert s2.plant.mp == 600.0 and s2.nominal.mp == 300.0
    d = paper_scenario(uncertainty={"mp": 1.0}).to_dict()
    assert Scenario.from_dict(d).plant.mp == 600.0
    d["uncertainty"] = {"mp": 0.5}
    with pytest.raises(ConfigError, match="disagree"):
        Scenario.from_dict(d)
    # a sweep over plant.mp works directly
    d2 = paper_scenario().to_dict()
    d2["plant"]["mp"] = 450.0
    assert Scenario.from_dict(d2).plant.mp == 450.0


def test_with_seed_equality_and_hash():
    s = paper_scenario(uncertainty={"mp": 0.5})
    assert s.with_seed(3).seed == 3 and s.with_seed(3) != s
    assert s == paper_scenario(uncertainty={"mp": 0.5})
    assert hash(s) == hash(paper_scenario(uncertainty={"mp": 0.5}))
    assert len({s, s.with_seed(1), paper_scenario(uncertainty={"mp": 0.5})}) == 2
