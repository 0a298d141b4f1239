"""The sweep specification: parsing, validation errors, distributions and designs."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from scipy import stats

from telecrane.config.paths import assign as apply_path
from telecrane.config.paths import get as get_path
from telecrane.config.paths import leaf_paths
from telecrane.errors import ConfigError
from telecrane.sweep import Distribution, base_configs, build_tasks, load_spec, parse_spec

from .sweep_helpers import standin_doc, standin_spec


def _doc_with(path: str, value, doc=None):
    doc = copy.deepcopy(doc or standin_doc())
    node = doc
    keys = path.split("/")
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value
    return doc


# ----------------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("path", "value", "needles"),
    [
        ("sweep/draws", -3, ["sweep.draws", "positive integer", "-3"]),
        ("sweep/draws", 0, ["sweep.draws", "positive integer"]),
        ("sweep/draws", 2.5, ["sweep.draws", "positive integer"]),
        ("sweep/design", "halton", ["sweep.design", "halton", "random", "lhs", "sobol"]),
        ("sweep/seed", -1, ["sweep.seed", "non-negative"]),
        ("sweep/colour", "red", ["unknown key", "colour", "draws"]),
        ("params/plant.mp/dist", "gamma", ["unknown distribution", "gamma", "uniform", "normal"]),
        ("params/plant.mp/high", -0.9, ["low < high"]),
        ("params/plant.bp/low", 0.0, ["loguniform", "0 < low"]),
        ("params/wind.qw/std", 0.0, ["std > 0"]),
        ("params/wind.qw/width", 1.0, ["unknown key", "width"]),
        ("params/plant.mp/scale", "percent", ["scale", "relative", "absolute"]),
        ("params/t_end/values", [], ["non-empty"]),
        ("params/plant.mp/low", "small", ['params."plant.mp".low', "a number"]),
        ("base/scenario", "moon", ["base.scenario", "paper", "inline"]),
        ("base/disturbance", "rain", ["base.disturbance", "wind+faults"]),
        ("sweep/metrics", [], ["non-empty"]),
        ("sweep/metrics", ["status"], ["table columns"]),
        ("sweep/runner", "no_colon", ["module:function"]),
    ],
)
def test_bad_specification_is_a_clear_error(path, value, needles):
    with pytest.raises(ConfigError) as info:
        parse_spec(_doc_with(path, value))
    msg = str(info.value)
    for n in needles:
        assert n in msg, f"{n!r} missing from the message: {msg}"


def test_missing_draws_and_controllers_are_errors():
    doc = standin_doc()
    del doc["sweep"]["draws"]
    with pytest.raises(ConfigError, match="missing 'draws'"):
        parse_spec(doc)
    doc = standin_doc()
    doc["controllers"] = {}
    with pytest.raises(ConfigError, match="at least one"):
        parse_spec(doc)
    with pytest.raises(ConfigError, match="unknown key"):
        parse_spec({**standin_doc(), "extra": {}})


def test_options_of_the_other_scenario_mode_are_not_ignored():
    doc = standin_doc()
    doc["controllers"]["a"]["alpha"] = 0.9
    with pytest.raises(ConfigError, match=r"only used with base\.scenario = 'paper'"):
        parse_spec(doc)
    doc = standin_doc()
    doc["base"]["disturbance"] = "wind"
    with pytest.raises(ConfigError, match=r"only used with base\.scenario = 'paper'"):
        parse_spec(doc)
    doc = standin_doc()
    doc["base"]["scenario"] = "paper"
    with pytest.raises(ConfigError, match="only used with scenario = 'inline'"):
        parse_spec(doc)


def test_unknown_parameter_name_lists_the_valid_ones():
    doc = standin_doc()
    doc["params"]["plant.mass"] = {"dist": "uniform", "low": 1.0, "high": 2.0}
    spec = parse_spec(doc)
    with pytest.raises(ConfigError) as info:
        base_configs(spec)
    msg = str(info.value)
    assert "unknown parameter name 'plant.mass'" in msg
    assert "Did you mean" in msg and "plant.mp" in msg
    for valid in ("plant.bp", "wind.qw", "wind.t_on", "controller.gain", "t_end"):
        assert valid in msg, msg


def test_unknown_override_path_and_bad_targets_are_errors():
    doc = standin_doc()
    doc["base"]["set"] = {"plant.nope": 1.0}
    with pytest.raises(ConfigError, match=r"unknown parameter name 'plant\.nope'"):
        base_configs(parse_spec(doc))
    doc = standin_doc()  # a number drawn into a string field
    doc["params"]["name"] = {"dist": "uniform", "low": 0.0, "high": 1.0}
    with pytest.raises(ConfigError, match="expected a number to replace"):
        base_configs(parse_spec(doc))
    doc = standin_doc()  # relative change of a zero nominal value
    doc["base"]["config"]["sleep"] = 0.0
    doc["params"]["sleep"] = {"dist": "uniform", "low": 0.0, "high": 1.0, "scale": "relative"}
    with pytest.raises(ConfigError, match="non-zero nominal"):
        base_configs(parse_spec(doc))


def test_load_spec_reports_toml_errors_and_missing_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\ndraws = 3\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_spec(bad)
    with pytest.raises(ConfigError, match=r"does not exist; .* shipped examples \['paper_robus"):
        load_spec(tmp_path / "absent.toml")


# ----------------------------------------------------------------------------- paths
def test_dotted_paths_reach_dicts_and_list_elements():
    cfg = {"a": {"b": 1.0, "c": [1.0, 2.0, {"d": 3}]}, "e": None}
    assert get_path(cfg, "a.c.1") == 2.0
    assert get_path(cfg, "a.c.2.d") == 3
    apply_path(cfg, "a.c.0", 9.0)
    assert cfg["a"]["c"][0] == 9.0
    assert sorted(leaf_paths(cfg)) == ["a.b", "a.c.0", "a.c.1", "a.c.2.d", "e"]
    for bad in ("a.x", "a.c.5", "a.b.c", "e.f", "a..b"):
        with pytest.raises((KeyError, ConfigError)):
            get_path(cfg, bad)


# ----------------------------------------------------------------------------- designs
@pytest.mark.parametrize("design", ["lhs", "sobol"])
def test_qmc_designs_are_stratified_in_every_column(design):
    n = 32
    u = standin_spec(n, design=design).unit_samples()
    assert u.shape == (n, 4)
    assert np.all((u >= 0) & (u < 1))
    for j in range(u.shape[1]):
        counts = np.bincount((u[:, j] * n).astype(int), minlength=n)
        assert np.all(counts == 1), f"{design} column {j}: strata counts {counts}"


def test_random_design_is_reproducible_and_seeded():
    a = standin_spec(50, design="random")
    b = standin_spec(50, design="random")
    np.testing.assert_array_equal(a.unit_samples(), b.unit_samples())
    assert a.draw_seeds() == b.draw_seeds()
    c = parse_spec(_doc_with("sweep/seed", 8, standin_doc(50, design="random")))
    assert not np.allclose(a.unit_samples(), c.unit_samples())
    assert len(set(a.draw_seeds())) == 50


def test_distributions_follow_their_cdfs():
    # Inverse-CDF sampling checked against scipy's distributions: exact quantiles at fixed u
    # and a Kolmogorov-Smirnov test on a 4000-point Latin hypercube column.
    u = (np.arange(4000) + 0.5) / 4000
    uni = Distribution("uniform", (("low", -0.5), ("high", 1.0)))
    np.testing.assert_allclose(uni.ppf(np.array([0.0, 0.5])), [-0.5, 0.25], rtol=0, atol=1e-15)
    logu = Distribution("loguniform", (("low", 50.0), ("high", 500.0)))
    assert math.isclose(logu.ppf(np.array([0.5]))[0], math.sqrt(50 * 500), rel_tol=1e-14)
    assert stats.kstest(logu.ppf(u), stats.loguniform(50, 500).cdf).statistic < 1e-3
    nrm = Distribution("normal", (("mean", 1.0), ("std", 0.3)))
    assert stats.kstest(nrm.ppf(u), stats.norm(1.0, 0.3).cdf).statistic < 1e-3
    tn = Distribution("normal", (("mean", 1.0), ("std", 0.3), ("low", 0.8)))
    v = tn.ppf(u)
    assert v.min() >= 0.8
    ref = stats.truncnorm((0.8 - 1.0) / 0.3, np.inf, loc=1.0, scale=0.3)
    assert stats.kstest(v, ref.cdf).statistic < 1e-3
    ch = Distribution("choice", (("values", (2.0, "x", 3)),))
    drawn = list(ch.ppf(u))
    counts = np.array([drawn.count(x) for x in (2.0, "x", 3)])
    assert counts.sum() == 4000 and np.abs(counts - 4000 / 3).max() < 1, counts


def test_tasks_are_paired_and_scaled_as_declared():
    spec = standin_spec(8)
    samples = spec.samples()
    tasks = build_tasks(spec)
    assert [t.run_id for t in tasks[:2]] == ["d000000__a", "d000000__b"]
    assert len(tasks) == 16
    for t in tasks:
        s = samples[t.draw]
        # relative: value = nominal * (1 + draw); absolute: value = draw
        assert t.config["plant"]["mp"] == 300.0 * (1.0 + s["plant.mp"])
        assert t.config["plant"]["bp"] == s["plant.bp"]
        assert t.config["t_end"] == s["t_end"]
        assert t.inputs["plant.mp"] == t.config["plant"]["mp"]
        assert t.config["controller"]["name"] == t.controller
    a, b = tasks[0::2], tasks[1::2]
    assert all(x.seed == y.seed and x.inputs == y.inputs for x, y in zip(a, b, strict=True))
    assert b[0].config["controller"]["gain"] == 2.0 and a[0].config["controller"]["gain"] == 1.0


def test_factor_scale_and_digest():
    doc = standin_doc(4)
    doc["params"]["plant.mp"] = {"dist": "uniform", "low": 0.5, "high": 2.0, "scale": "factor"}
    spec = parse_spec(doc)
    for t in build_tasks(spec):
        assert t.config["plant"]["mp"] == 300.0 * spec.samples()[t.draw]["plant.mp"]
    assert spec.digest() == parse_spec(copy.deepcopy(doc)).digest()
    assert spec.digest() != parse_spec(_doc_with("params/plant.mp/high", 2.5, doc)).digest()
    assert spec.digest() != parse_spec(_doc_with("sweep/draws", 5, doc)).digest()


# ----------------------------------------------------------------------------- metric names
def _paper_doc(metrics) -> dict:
    return {
        "sweep": {"name": "m", "draws": 2, "seed": 1, "metrics": metrics},
        "base": {"scenario": "paper", "disturbance": "none", "set": {"t_end": 0.5}},
        "controllers": {"smc": {"controller": "smc"}},
        "params": {"plant.mp": {"dist": "uniform", "low": -0.1, "high": 0.1, "scale": "relative"}},
    }


def test_metric_typo_is_refused_when_the_spec_is_parsed(tmp_path):
    from telecrane.sweep.spec import run_case_metrics

    # Review finding: "ess_psy" was only found after the runs, and the folder was then bound.
    with pytest.raises(ConfigError) as info:
        parse_spec(_paper_doc(["Mp_psi", "ess_psy"]))
    msg = str(info.value)
    assert "unknown metric name(s) ['ess_psy']" in msg, msg
    assert "did you mean ['ess_psi'" in msg, msg
    for valid in run_case_metrics():
        if not valid.startswith("iae_"):  # the old spelling is refused, not listed
            assert valid in msg, f"{valid!r} missing from the list of valid metrics: {msg}"
    # the same through a file, before any run or file in --out
    spec_file = tmp_path / "typo.toml"
    spec_file.write_text(
        "[sweep]\ndraws = 2\nmetrics = ['ess_psy']\n[controllers.smc]\ncontroller = 'smc'\n"
    )
    with pytest.raises(ConfigError, match=r"typo\.toml: sweep\.metrics: unknown metric"):
        load_spec(spec_file)
    assert parse_spec(_paper_doc(["ess_psi", "IAE_q", "chattering_Fe"])).metrics == (
        "ess_psi",
        "IAE_q",
        "chattering_Fe",
    )


def test_the_lower_case_iae_names_are_refused_with_their_new_name():
    with pytest.raises(ConfigError) as info:
        parse_spec(_paper_doc(["ess_psi", "iae_psi"]))
    msg = str(info.value)
    assert msg.startswith("sweep.metrics: 'iae_psi' is now called 'IAE_psi'"), msg
    assert "\n" not in msg


def test_run_case_metric_names_come_from_metrics_summary():
    from telecrane.metrics import DEFINITIONS, OUTPUT_METRICS
    from telecrane.results import INPUT_NAMES, OUTPUT_NAMES
    from telecrane.sweep.spec import RESERVED_COLUMNS, run_case_metrics

    names = run_case_metrics()
    assert len(names) == len(set(names))
    # every output metric of every output (IAE_<output> among them), and the input metrics
    for m in OUTPUT_METRICS:
        for o in OUTPUT_NAMES:
            assert f"{m}_{o}" in names
    for m in ("peak", "effort", "chattering"):
        assert m in DEFINITIONS
        for i in INPUT_NAMES:
            assert f"{m}_{i}" in names
    assert not set(names) & set(RESERVED_COLUMNS)
