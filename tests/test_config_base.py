"""The one ``[base]`` grammar (telecrane.config.base): each form, each error, the shipped specs."""

from __future__ import annotations

import hashlib
import json
import tomllib
from importlib import resources

import pytest

from telecrane.config import load_scenario
from telecrane.config.base import BASE_KEYS, INLINE, PAPER, BaseSpec, apply_set, parse_base
from telecrane.errors import ConfigError
from telecrane.scenario import Scenario, paper_scenario

SWEEP_KEYS = ("scenario", "disturbance", "set", "config")


def _digest(d: dict) -> str:
    text = json.dumps(d, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


# ----------------------------------------------------------------------------- the forms
def test_paper_form_is_paper_scenario_with_the_uses_default_disturbance():
    assert parse_base(None).build() == paper_scenario()
    base = parse_base({}, default_disturbance="wind+faults")
    assert base.form == PAPER and base.disturbance == "wind+faults"
    assert base.build() == paper_scenario(disturbance="wind+faults")
    table = {
        "controller": "nfoc",
        "alpha": 0.95,
        "disturbance": "wind",
        "uncertainty": {"mp": 0.5},
    }
    base = parse_base(table)
    expected = paper_scenario("nfoc", 0.95, "wind", {"mp": 0.5})
    assert base.build() == expected
    assert base.start() == expected.to_dict()
    # a use's controller and alpha (a sweep's [controllers] entry) win over the table's
    assert base.preset("foc", 0.9) == {**base.preset(), "controller": "foc", "alpha": 0.9}
    assert parse_base({"controller": "nfoc"}).start("smc")["controller"]["name"] == "smc"


def test_inline_form_is_the_literal_table_copied():
    cfg = paper_scenario("smc").to_dict()
    base = parse_base({"scenario": "inline", "config": cfg, "set": {"t_end": 3.0}})
    assert base.form == INLINE and base.disturbance is None
    start = base.start()
    start["t_end"] = -1.0
    assert base.start() == cfg  # every call is a fresh copy
    scn = base.build()
    assert isinstance(scn, Scenario) and scn.t_end == 3.0 and scn.controller.name == "smc"


def test_file_form_reads_a_shipped_name_or_a_path_relative_to_the_spec(tmp_path):
    base = parse_base({"scenario": "paper_smc"})
    assert base.form == "file" and base.scenario == "paper_smc"
    assert base.build().to_dict() == load_scenario("paper_smc").to_dict()
    (tmp_path / "mine.toml").write_text('t_end = 7.0\n[preset]\ncontroller = "pid"\n')
    base = parse_base({"scenario": "mine.toml", "set": {"Ts": 0.002}}, root=tmp_path)
    assert base.scenario == str(tmp_path / "mine.toml")
    scn = base.build()
    assert (scn.t_end, scn.Ts, scn.controller.name) == (7.0, 0.002, "pid")


def test_set_takes_every_spelling_of_a_path_strictly():
    table = {
        "controller": "smc",
        "set": {"t_end": 5, "controller": {"lam": [1.0, 2.0, 3.0]}, "controller.K[1]": 7},
    }
    base = parse_base(table)
    assert base.set == (("t_end", 5), ("controller.lam", [1.0, 2.0, 3.0]), ("controller.K[1]", 7))
    scn = base.build()
    assert scn.t_end == 5.0 and isinstance(scn.to_dict()["t_end"], float)
    assert scn.controller.lam == (1.0, 2.0, 3.0) and scn.controller.K[1] == 7.0
    d = apply_set(base.start(), [("controller.rho.0.1", 0.25)], "x")
    assert d["controller"]["rho"][0][1] == 0.25


def test_a_use_may_restrict_the_keys():
    with pytest.raises(ConfigError, match=r"\[base\]: unknown key\(s\) \['controller'\]"):
        parse_base({"controller": "smc"}, keys=SWEEP_KEYS)
    assert set(SWEEP_KEYS) < set(BASE_KEYS)


# ----------------------------------------------------------------------------- the errors
@pytest.mark.parametrize(
    ("table", "needles"),
    [
        (3, ["[base]: expected a table", "Write a [base] table"]),
        ({"colour": "red"}, ["unknown key(s) ['colour']", "scenario", "set"]),
        ({"scenario": 1}, ["base.scenario", "'paper'", "'inline'", "integer 1"]),
        ({"scenario": "moon"}, ["base.scenario", "'paper'", "'inline'", "moon", "paper_smc"]),
        ({"scenario": "inline"}, ["base.config", "[base.config] table"]),
        ({"scenario": "inline", "config": 3}, ["base.config", "[base.config] table"]),
        ({"config": {}}, ["base.config: only used with scenario = 'inline'"]),
        (
            {"scenario": "paper_smc", "disturbance": "wind"},
            ["base.disturbance", "only used with base.scenario = 'paper'", "excludes"],
        ),
        (
            {"scenario": "inline", "config": {}, "alpha": 0.9},
            ["base.alpha", "only used with base.scenario = 'paper'", "[base.config] holds"],
        ),
        ({"controller": "lqr"}, ["'base.controller'", "nfoc", "'lqr'"]),
        ({"alpha": "1"}, ["'base.alpha'", "0 < alpha <= 1", "'1'"]),
        ({"alpha": 1.5}, ["'base.alpha'", "1.5"]),
        ({"disturbance": "rain"}, ["'base.disturbance'", "wind+faults", "'rain'"]),
        ({"uncertainty": 3}, ["'base.uncertainty'", "table"]),
        ({"uncertainty": {"mass": 0.1}}, ["'mass'", "base.uncertainty", "mp"]),
        ({"uncertainty": {"mp": -2.0}}, ["'base.uncertainty.mp'", "> -1"]),
        ({"set": 3}, ["base.set", "a table of dotted paths"]),
        ({"set": {"a..b": 1.0}}, ["base.set", "'a..b'", "dotted names"]),
    ],
)
def test_bad_tables_are_one_clear_error(table, needles):
    with pytest.raises(ConfigError) as info:
        parse_base(table)
    msg = str(info.value)
    for n in needles:
        assert n in msg, f"{n!r} missing from: {msg}"


@pytest.mark.parametrize(
    ("table", "needles"),
    [
        ({"set": {"tend": 1.0}}, ["base.set", "unknown key 'tend'", "t_end"]),
        ({"set": {"Ts": "0.1"}}, ["base.set", "'Ts'", "float", "string"]),
        ({"set": {"controller.lam.7": 1.0}}, ["base.set", "'controller.lam.7'", "lam.2"]),
        ({"set": {"controller.lam[1]": "a"}}, ["base.set", "controller.lam[1]", "string"]),
        ({"set": {"t_end": -1.0}}, ["[base]", "t_end"]),
        ({"controller": "smc", "alpha": 0.9}, ["[base]", "integer-order"]),
    ],
)
def test_bad_values_are_named_when_the_scenario_is_built(table, needles):
    base = parse_base(table)
    with pytest.raises(ConfigError) as info:
        base.build()
    msg = str(info.value)
    for n in needles:
        assert n in msg, f"{n!r} missing from: {msg}"


def test_where_names_the_table_in_messages():
    with pytest.raises(ConfigError, match=r"^\[tuning\.base\]: unknown key"):
        parse_base({"x": 1}, where="tuning.base")
    base = parse_base({"set": {"tend": 1.0}}, where="b")
    with pytest.raises(ConfigError, match=r"^b\.set: unknown key 'tend'"):
        base.resolve()


# ----------------------------------------------------------------------- the shipped specs
# sha256 (first 32 hex digits) of the canonical JSON of each base scenario dict as the
# baseline (commit 42b8f2e) built it: sweeps and comparisons via telecrane.sweep.base_configs
# (one dict per controller), tuning specs via load_tuning_spec(name).problem.base.to_dict().
# Regenerate only for an intended change of the scenarios, with the baseline on PYTHONPATH.
GOLDEN = {
    "sweeps/paper_robustness/nfoc-0.95": "831714e0f72b5faf7200497c22f41df2",
    "sweeps/paper_robustness/smc": "8430cc0fcad6c3d63027ee86ec577cff",
    "sweeps/stiffness/nfoc-0.95": "831714e0f72b5faf7200497c22f41df2",
    "sweeps/stiffness/smc": "8430cc0fcad6c3d63027ee86ec577cff",
    "compare/paper_uncertainty/nfoc-1": "25b6057e0213d64f28495ccf1b93bc87",
    "compare/paper_uncertainty/nfoc-1-noest": "77b1a3db817950fd7988a7a6cb17d1e7",
    "compare/paper_uncertainty/smc": "555e0aeb0b82f6e89d732c9b557e257f",
    "compare/paper_uncertainty/pid-stabilised": "b9d2a053f1d8c9265345c7680e49fb5b",
    "compare/paper_uncertainty/nfoc-robust-1": "d0bde714d2bf3a564cbc31c4dc7fffc2",
    "compare/paper_uncertainty/nfoc-robust-1-noest": "25941e0d4c54eb3a225a49722c29dc4d",
    "compare/paper_uncertainty/nfoc-robust-0.95": "b5862f98f8879ac11923879605660f81",
    "compare/paper_uncertainty/nfoc-robust-0.9": "a33543faa64971ace5aa9fa53be2316e",
    "tuning/nfoc_robust_a095": "ec83e0f7260a6aeb240a57a3a2502034",
    "tuning/nfoc_robust_a1": "adc0d8e1e16de129c9f3603345b04a05",
    "tuning/pid_stabilised_lqr": "7e6a3b5c9bf05fd93ce8d9a8540996b5",
    "tuning/pid_stabilised_robust": "c123aeb64972d71c015c3c002e7bb2b1",
    "tuning/smc_lam_K": "5933c3845e5deb4d5e689d9d6cebd91c",
    "tuning/smc_robust": "18ae56c1208f0a22427ed8af59541e23",
}


def _shipped(folder: str) -> list[str]:
    root = resources.files("telecrane.scenarios").joinpath(folder)
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".toml"))


def test_the_golden_table_covers_every_shipped_spec():
    names = {k.rsplit("/", 1)[0] if not k.startswith("tuning/") else k for k in GOLDEN}
    for folder in ("sweeps", "compare", "tuning"):
        for name in _shipped(folder):
            assert f"{folder}/{name}" in names, f"{folder}/{name} has no golden digest"


@pytest.mark.parametrize("name", _shipped("sweeps"))
def test_shipped_sweeps_resolve_to_the_baseline_scenarios(name):
    from telecrane.sweep import base_configs, load_spec

    spec = load_spec(name)
    configs = base_configs(spec)
    for e in spec.controllers:
        key = f"sweeps/{name}/{e.label}"
        assert _digest(configs[e.label]) == GOLDEN[key], key
        strict = spec.base.resolve(e.controller, e.alpha, e.set)
        assert _digest(strict) == GOLDEN[key], key


@pytest.mark.parametrize("name", _shipped("compare"))
def test_shipped_comparisons_resolve_to_the_baseline_scenarios(name):
    from telecrane.compare.spec import load_compare_spec
    from telecrane.sweep import base_configs

    sweep = load_compare_spec(name).sweep
    configs = base_configs(sweep)
    for e in sweep.controllers:
        key = f"compare/{name}/{e.label}"
        assert _digest(configs[e.label]) == GOLDEN[key], key
        assert _digest(sweep.base.resolve(e.controller, e.alpha, e.set)) == GOLDEN[key], key


@pytest.mark.parametrize("name", _shipped("tuning"))
def test_shipped_tuning_bases_resolve_to_the_baseline_scenarios(name):
    path = resources.files("telecrane.scenarios").joinpath("tuning", f"{name}.toml")
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    base = parse_base(doc["base"], default_disturbance="none")
    assert isinstance(base, BaseSpec)
    assert _digest(base.build().to_dict()) == GOLDEN[f"tuning/{name}"]


# ----------------------------------------------------------------- the uses: sweep, compare
_SWEEP = """
[sweep]
draws = 2
[base]
scenario = "mine.toml"
set = { t_end = 2.0 }
[controllers.a]
{entry}
[params."plant.mp"]
dist = "uniform"
low = -0.1
high = 0.1
scale = "relative"
"""


def test_a_sweep_reads_a_scenario_file_base_as_an_inline_one(tmp_path):
    from telecrane.sweep import base_configs, load_spec

    (tmp_path / "mine.toml").write_text('[preset]\ncontroller = "smc"\n')
    spec_file = tmp_path / "sw.toml"
    spec_file.write_text(_SWEEP.replace("{entry}", 'set = { "controller.K.0" = 3.0 }'))
    spec = load_spec(spec_file)
    expected = load_scenario(tmp_path / "mine.toml").to_dict()
    assert spec.scenario == INLINE and spec.base_config == expected
    expected["t_end"] = 2.0
    expected["controller"]["K"][0] = 3.0
    assert base_configs(spec)["a"] == expected
    spec_file.write_text(_SWEEP.replace("{entry}", 'controller = "smc"'))
    with pytest.raises(ConfigError, match=r"controllers\.a: 'controller' and 'alpha' are only"):
        load_spec(spec_file)


def test_a_sweep_keeps_its_base_keys_and_default_disturbance():
    from telecrane.sweep import parse_spec

    doc = {
        "sweep": {"draws": 1},
        "controllers": {"s": {"controller": "smc"}},
        "params": {"plant.mp": {"dist": "uniform", "low": 1.0, "high": 2.0}},
    }
    spec = parse_spec(doc)
    assert (spec.scenario, spec.disturbance) == (PAPER, "wind+faults")
    assert spec.base == BaseSpec(PAPER, disturbance="wind+faults")
    for key, value in (("controller", "smc"), ("alpha", 0.9), ("uncertainty", {"mp": 0.1})):
        with pytest.raises(ConfigError, match=rf"\[base\]: unknown key\(s\) \['{key}'\]"):
            parse_spec({**doc, "base": {key: value}})


def test_a_comparison_takes_the_paper_form_only():
    from telecrane.compare.spec import parse_compare_spec

    doc = {
        "compare": {"seed": 12345, "draws": 2, "deviations": False},
        "base": {"scenario": "paper_smc"},
        "controllers": {"smc": {"controller": "smc"}},
        "params": {"plant.mp": {"dist": "uniform", "low": -0.1, "high": 0.1, "scale": "relative"}},
    }
    with pytest.raises(ConfigError, match=r"base\.scenario must be 'paper', got 'paper_smc'"):
        parse_compare_spec(doc)
    doc["base"] = {"disturbance": "wind", "set": {"t_end": 2.0}}
    spec = parse_compare_spec(doc)
    assert spec.sweep.base.disturbance == "wind" and spec.sweep.base_set == (("t_end", 2.0),)


# ------------------------------------------------------- the shared helpers (validation)
def test_the_shared_validation_helpers():
    import numpy as np

    from telecrane.validation import check_keys, expected, plain, real

    check_keys({"a": 1}, ("a", "b"), "t")
    with pytest.raises(ConfigError, match=r"^t: unknown key\(s\) \['c', 'd'\]; valid keys are"):
        check_keys({"a": 1, "c": 2, "d": 3}, ("b", "a"), "t")
    with pytest.raises(ConfigError, match=r"^t: unknown key 'c'; valid keys: b, a\. Check"):
        check_keys({"c": 2, "d": 3}, ("b", "a"), "t", each=True)
    assert real(np.float32(0.5), "x") == 0.5 and isinstance(real(2, "x"), float)
    for bad, needle in (("0.5", "string"), (True, "boolean"), (None, "none")):
        with pytest.raises(ConfigError, match=rf"^x: expected a number, got .* \({needle}\)"):
            real(bad, "x")
    with pytest.raises(ConfigError, match="expected a finite number"):
        real(float("nan"), "x")
    assert plain({"a": (np.int64(1), np.array([1.5, 2.0])), 3: np.bool_(True)}) == {
        "a": [1, [1.5, 2.0]],
        "3": True,
    }
    assert str(expected("w", "a table", [1], "Fix it.")) == "w: expected a table, got [1]. Fix it."
