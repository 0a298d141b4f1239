"""Scenario files: loading, strict validation and the dump/load round trip."""

from __future__ import annotations

import math
import tomllib

import pytest

from telecrane.config import (
    dump_scenario,
    dumps_toml,
    load_scenario,
    merge_overrides,
    scenario_from_mapping,
    shipped_scenarios,
)
from telecrane.errors import ConfigError
from telecrane.scenario import Scenario, paper_scenario


def _write(tmp_path, text: str, name: str = "s.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def test_shipped_scenarios_load_and_paper_is_section_41():
    names = shipped_scenarios()
    assert "paper" in names
    for n in names:
        assert isinstance(load_scenario(n), Scenario)
    scn = load_scenario("paper")
    expected = paper_scenario(controller="nfoc", alpha=0.9, disturbance="wind+faults")
    assert scn.to_dict() == expected.to_dict()


def test_sensitivity_file_applies_uncertainty_to_the_plant_only():
    scn = load_scenario("paper_sensitivity")
    assert scn.plant.mp == pytest.approx(2.0 * scn.nominal.mp, rel=1e-12)
    assert scn.plant.bp == pytest.approx(0.8 * scn.nominal.bp, rel=1e-12)
    assert scn.nominal.mp == 300.0


@pytest.mark.parametrize(
    "scn",
    [
        paper_scenario(controller="nfoc", alpha=0.9, disturbance="wind+faults"),
        paper_scenario(controller="smc", disturbance="none"),
        paper_scenario(controller="pid-stabilised", disturbance="wind", Ts=2e-3, t_end=10.0),
        paper_scenario(controller="nfoc", alpha=0.95, uncertainty={"mp": -0.5, "be": 0.05}),
    ],
    ids=["nfoc-wf", "smc-none", "pids-wind", "nfoc-uncertain"],
)
def test_dump_load_round_trip_is_exact(tmp_path, scn):
    p = dump_scenario(scn, tmp_path / "scn.toml", description="round trip")
    back = load_scenario(p)
    assert back.to_dict() == scn.to_dict()
    assert back == scn


def test_preset_file_with_overrides(tmp_path):
    p = _write(
        tmp_path,
        """
description = "short run"
t_end = 5.0
Ts = 2e-3
[preset]
controller = "nfoc"
alpha = 0.95
disturbance = "wind"
[controller]
use_estimator = false
[wind]
qw = 500
""",
    )
    scn = load_scenario(p)
    assert scn.t_end == 5.0 and scn.Ts == 2e-3
    assert scn.controller.alpha == 0.95 and scn.controller.use_estimator is False
    assert scn.wind is not None and scn.wind.qw == 500.0 and isinstance(scn.wind.qw, float)
    assert scn.faults is None


def test_override_tables_that_agree_with_the_preset_are_accepted(tmp_path):
    p = _write(
        tmp_path,
        "[preset]\ncontroller = 'smc'\ndisturbance = 'wind+faults'\n"
        "[controller]\nname = 'smc'\n[faults]\nluff_loss = 0.5\n",
    )
    scn = load_scenario(p)
    assert scn.name == "smc-wind+faults" and scn.faults.luff_loss == 0.5


def test_unset_removes_the_wind(tmp_path):
    p = _write(tmp_path, 'unset = ["wind"]\n[preset]\ndisturbance = "wind"\n')
    assert load_scenario(p).wind is None


@pytest.mark.parametrize(
    ("text", "must_contain"),
    [
        ("Tss = 1e-3\n", ["'Tss'", "valid keys", "Ts"]),
        ("[preset]\ncontroler = 'nfoc'\n", ["controler", "valid keys", "controller"]),
        ("[preset]\ncontroller = 'lqr'\n", ["preset.controller", "nfoc", "smc", "'lqr'"]),
        ("[preset]\nalpha = 1.5\n", ["preset.alpha", "0 < alpha <= 1", "1.5"]),
        ("[preset]\nalpha = true\n", ["preset.alpha"]),
        ("[preset]\ndisturbance = 'gust'\n", ["preset.disturbance", "wind+faults", "'gust'"]),
        ("[preset]\nuncertainty = { mass = 1.0 }\n", ["mass", "valid parameters", "mp"]),
        ("[preset]\nuncertainty = { mp = -2.0 }\n", ["preset.uncertainty.mp", "> -1"]),
        ("[preset]\nuncertainty = 3\n", ["preset.uncertainty", "table"]),
        ("[preset]\n[controller]\nlamda = [1, 2, 3]\n", ["'controller.lamda'", "lam"]),
        ("Ts = 'fast'\n[preset]\n", ["'Ts'", "float", "string"]),
        ("[preset]\n[controller]\nlam = 0.5\n", ["'controller.lam'", "array", "float"]),
        ("[preset]\n[controller]\nlam = ['a', 'b', 'c']\n", ["'controller.lam'", "array"]),
        ("plant = 3\n[preset]\n", ["'plant'", "table", "integer"]),
        ("Ts = -1e-3\n[preset]\n", ["Ts", "> 0"]),
        ("[preset]\n[plant]\nmp = -300.0\n", ["mp"]),
        ("[preset]\n[controller]\nlam = [1.0, 2.0]\n", ["lam"]),
        ("format = 2\n", ["'format'", "1"]),
        ("description = 3\n", ["'description'", "string"]),
        ("unset = 'wind'\n", ["'unset'", "list"]),
        ("unset = ['Ts.x']\n", ["'Ts'", "not a table"]),
        ("[preset]\nTs = \n", ["not valid TOML"]),
        ("mode = 'analog'\n", ["mode", "sampled", "continuous"]),
        ("bogus = 1\n", ["bogus", "valid keys"]),
        # override tables that contradict the preset they override
        (
            "[preset]\ncontroller = 'nfoc'\n[controller]\nname = 'smc'\n",
            ["[controller].name = 'smc'", "'nfoc'", 'set preset.controller = "smc"', "drop"],
        ),
        (
            "[controller]\nname = 'pid'\n[preset]\n",
            ["preset.controller (default) = 'nfoc'", 'set preset.controller = "pid"'],
        ),
        (
            "[preset]\ndisturbance = 'none'\n[wind]\nqw = 500\n",
            ["[wind]", "'none'", "-none'", 'set preset.disturbance = "wind"'],
        ),
        ("[preset]\n[wind]\nqw = 500\n", ["preset.disturbance (default) = 'none'"]),
        (
            "[preset]\ndisturbance = 'wind'\n[faults]\nluff_loss = 0.5\n",
            ["[faults]", "'wind'", 'set preset.disturbance = "wind+faults"'],
        ),
    ],
)
def test_bad_files_are_clear_errors(tmp_path, text, must_contain):
    p = _write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_scenario(p)
    msg = str(info.value)
    assert str(p) in msg, msg
    for part in must_contain:
        assert part in msg, f"{part!r} not in: {msg}"


def test_missing_file_and_unknown_name(tmp_path):
    with pytest.raises(ConfigError, match=r"does not exist.*paper"):
        load_scenario(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match=r"unknown scenario 'papr'.*paper"):
        load_scenario("papr")


def test_scenario_from_mapping_rejects_non_tables():
    with pytest.raises(ConfigError, match="preset"):
        scenario_from_mapping({"preset": 3}, source="x")


def test_merge_overrides_is_strict():
    base = paper_scenario().to_dict()
    d = merge_overrides(base, {"controller.use_model": False, "Ts": 2e-3})
    assert d["controller"]["use_model"] is False and d["Ts"] == 2e-3
    assert base["controller"]["use_model"] is True  # the input is not modified
    with pytest.raises(ConfigError, match=r"controller\.use_modle"):
        merge_overrides(base, {"controller.use_modle": False})
    with pytest.raises(ConfigError, match="'t_end' must be of type float"):
        merge_overrides(base, {"t_end": "long"})


def test_dumps_toml_round_trips_special_values():
    doc = {
        "a": 1,
        "b": -0.1,
        "c": math.inf,
        "d": 'quote " backslash \\ tab \t newline \n',
        "e": [[1.0, 2.5e-300], [3.0, -math.inf]],
        "f": True,
        "key with space": 0.30000000000000004,
        "t": {"x": [1, 2], "u": {"deep": "yes"}},
        "list_of_tables": [{"p": 1}, {"p": 2}],
    }
    back = tomllib.loads(dumps_toml(doc))
    assert back == doc
    nan_back = tomllib.loads(dumps_toml({"n": math.nan}))
    assert math.isnan(nan_back["n"])


def test_dumps_toml_refuses_none():
    with pytest.raises(ConfigError, match="unset"):
        dumps_toml({"x": None})


def test_the_command_in_the_shipped_paper_file_resolves_from_any_folder(tmp_path, monkeypatch):
    import re
    from importlib import resources

    text = resources.files("telecrane.scenarios").joinpath("paper.toml").read_text()
    m = re.search(r"telecrane simulate (\S+) --out", text)
    assert m, "paper.toml should show how to run it"
    monkeypatch.chdir(tmp_path)  # outside the package folder, no paper.toml here
    assert load_scenario(m.group(1)) == load_scenario("paper")
