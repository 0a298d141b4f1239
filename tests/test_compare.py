"""Tests of robust tuning over draws (telecrane.tuning.draws) and of telecrane compare."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pandas as pd
import pytest

from telecrane.compare import load_compare_spec, parse_compare_spec, run_compare, stats
from telecrane.compare.runner import estimator_metrics
from telecrane.errors import ConfigError
from telecrane.sweep.engine import build_tasks
from telecrane.sweep.spec import parse_spec
from telecrane.tuning import parse_tuning_spec
from telecrane.tuning.draws import aggregate_scores

# A short scenario with the wind pulse and the faults inside it (3 s, Ts = 2 ms).
_SHORT = {
    "t_end": 3.0,
    "Ts": 0.002,
    "wind.t_on": 1.0,
    "wind.t_off": 2.0,
    "faults.t_on": [2.0, 1.5, 2.5],
    "faults.t_off": [math.inf, 2.5, math.inf],
}
_PARAMS = {
    "plant.mp": {"dist": "uniform", "low": -0.5, "high": 1.0, "scale": "relative"},
    "plant.kl": {"dist": "uniform", "low": -0.01, "high": 0.01, "scale": "relative"},
    "wind.qw": {"dist": "loguniform", "low": 50.0, "high": 1000.0},
    "faults.delta.1": {"dist": "loguniform", "low": 0.1, "high": 10.0, "scale": "factor"},
}


def _compare_doc(seed: int = 424242, draws: int = 2) -> dict:
    return {
        "compare": {"name": "tiny", "draws": draws, "seed": seed, "design": "lhs"},
        "base": {"scenario": "paper", "disturbance": "wind+faults", "set": dict(_SHORT)},
        "controllers": {
            "nfoc": {"controller": "nfoc", "alpha": 1.0},
            "nfoc-noest": {"controller": "nfoc", "alpha": 1.0, "use_estimator": False},
            "smc": {"controller": "smc"},
        },
        "params": {k: dict(v) for k, v in _PARAMS.items()},
    }


def _tuning_doc(controller: str, params: dict, seed: int = 31, aggregate: str = "max") -> dict:
    return {
        "tune": {"name": "t", "method": "random", "budget": 2, "seed": 1},
        "base": {"controller": controller, "disturbance": "wind+faults", "set": dict(_SHORT)},
        "parameters": params,
        "objective": {"terms": {"IAE_q": 1.0, "ess_s": 2.0}, "aggregate": aggregate},
        "draws": {"draws": 3, "seed": seed, "design": "lhs", "params": dict(_PARAMS)},
    }


_SMC_P = {"controller.K[0]": {"low": 100.0, "high": 400.0}}
_PID_P = {"controller.r": {"low": 0.1, "high": 10.0, "scale": "log"}}


# ------------------------------------------------------------------ robust tuning over draws
def test_tuning_draws_is_a_deprecated_alias_of_tuning_draws_module():
    import importlib
    import sys

    import telecrane.tuning.draws as draws

    sys.modules.pop("telecrane.tuning_draws", None)
    with pytest.warns(DeprecationWarning, match="moved to telecrane.tuning.draws"):
        old = importlib.import_module("telecrane.tuning_draws")
    assert old.__all__ == draws.__all__
    assert all(getattr(old, n) is getattr(draws, n) for n in draws.__all__)


def test_tuning_draws_are_paired_and_are_the_sweeps_draws():
    smc = parse_tuning_spec(_tuning_doc("smc", _SMC_P))
    pid = parse_tuning_spec(_tuning_doc("pid-stabilised", _PID_P))
    a, b = smc.problem.objective.cases, pid.problem.objective.cases
    assert [c.name for c in a] == ["d000", "d001", "d002"]
    assert [c.set for c in a] == [c.set for c in b]  # same draws, same seeds, other controller
    # the same draws a sweep of the same quantities and seed makes (one generator, not two)
    sweep = parse_spec(
        {
            "sweep": {"draws": 3, "seed": 31, "design": "lhs"},
            "base": {"scenario": "paper", "disturbance": "wind+faults", "set": dict(_SHORT)},
            "controllers": {"smc": {"controller": "smc"}},
            "params": dict(_PARAMS),
        }
    )
    tasks = build_tasks(sweep)
    for case, task in zip(a, tasks, strict=True):
        sets = dict(case.set)
        assert sets["seed"] == task.seed
        for path in ("plant.mp", "plant.kl", "wind.qw"):
            assert sets[path] == task.inputs[path]
        assert sets["faults.delta"][1] == task.inputs["faults.delta.1"]
    # and the scaled value is nominal * (1 + draw) of the design's number
    mp0 = smc.problem.base.plant.mp
    assert dict(a[1].set)["plant.mp"] == pytest.approx(mp0 * (1 + sweep.samples()[1]["plant.mp"]))
    # a case applied to the base puts the value into the true plant only
    scn = a[1].apply(smc.problem.base)
    assert scn.plant.mp == dict(a[1].set)["plant.mp"] and scn.nominal.mp == mp0


def test_aggregate_scores_by_hand():
    s = [3.0, 1.0, 2.0, 10.0]
    assert aggregate_scores(s, "sum") == 16.0
    assert aggregate_scores(s, "max") == 10.0
    # ceil(q n)-th smallest: q = 0.5 -> 2nd (2.0); 0.75 -> 3rd (3.0); 0.76 -> 4th; 1 -> max
    assert aggregate_scores(s, "quantile", 0.5) == 2.0
    assert aggregate_scores(s, "quantile", 0.75) == 3.0
    assert aggregate_scores(s, "quantile", 0.76) == 10.0
    assert aggregate_scores(s, "quantile", 1.0) == 10.0
    rng = np.random.default_rng(3)
    for _ in range(20):
        v = rng.normal(size=int(rng.integers(1, 30)))
        q = float(rng.uniform(0.01, 1.0))
        want = np.quantile(v, q, method="inverted_cdf")
        assert aggregate_scores(v, "quantile", q) == pytest.approx(want, rel=0, abs=0)


@pytest.mark.parametrize("aggregate", ["max", "quantile"])
def test_robust_objective_worst_case_and_quantile_with_a_failed_draw(aggregate):
    doc = _tuning_doc("smc", _SMC_P, aggregate=aggregate)
    if aggregate == "quantile":
        doc["objective"]["quantile"] = 0.5
    prob = parse_tuning_spec(doc).problem
    obj = prob.objective
    # a record as measure() makes it: d000 and d002 ran, d001 diverged at half the run
    raw = {"controller.K[0]": 250.0}
    metrics = {"d000": (0.5, 0.1), "d002": (0.2, 0.4)}
    for name, (iae_q, ess_s) in metrics.items():
        raw |= {f"{name}.status": "ok", f"{name}.message": "", f"{name}.t_fail_fraction": math.nan}
        raw |= {f"{name}.IAE_q": iae_q, f"{name}.ess_s": ess_s}
    raw |= {"d001.status": "diverged", "d001.message": "x", "d001.t_fail_fraction": 0.5}
    raw |= {"d001.IAE_q": math.nan, "d001.ess_s": math.nan}
    rec = prob.score(raw, None)
    j = {"d000": 0.5 + 2 * 0.1, "d002": 0.2 + 2 * 0.4, "d001": obj.divergence_penalty * 1.5}
    for name, want in j.items():
        assert rec[f"{name}.objective"] == pytest.approx(want, rel=1e-15)
    # worst case: the failed draw's penalty; median of (0.7, 1.0, 1500): the 2nd smallest
    want = j["d001"] if aggregate == "max" else j["d002"]
    assert rec["objective"] == pytest.approx(want, rel=1e-15)
    assert rec["status"] == "diverged"


def test_robust_objective_on_simulated_draws():
    doc = _tuning_doc("smc", _SMC_P, aggregate="quantile")
    doc["objective"]["quantile"] = 0.6
    prob = parse_tuning_spec(doc).problem
    rec = prob.evaluate(prob.baseline_values())
    per = sorted(rec[f"d{i:03d}.objective"] for i in range(3))
    for i in range(3):
        pre = f"d{i:03d}."
        if rec[pre + "status"] == "ok":
            assert rec[pre + "objective"] == pytest.approx(
                rec[pre + "IAE_q"] + 2 * rec[pre + "ess_s"]
            )
    assert rec["objective"] == per[1]  # ceil(0.6 * 3) = 2nd smallest
    assert len(set(per)) == 3  # the draws differ


def test_draws_spec_errors():
    doc = _tuning_doc("smc", _SMC_P)
    doc["cases"] = {"nominal": {}}
    with pytest.raises(ConfigError, match=r"\[draws\] and \[cases\]"):
        parse_tuning_spec(doc)
    doc = _tuning_doc("smc", _SMC_P)
    doc["objective"]["quantile"] = 0.9
    with pytest.raises(ConfigError, match="only used with aggregate = 'quantile'"):
        parse_tuning_spec(doc)
    with pytest.raises(ConfigError, match="needs a number 0 < quantile <= 1"):
        parse_tuning_spec(_tuning_doc("smc", _SMC_P, aggregate="quantile"))
    doc = _tuning_doc("smc", _SMC_P)
    doc["draws"]["n"] = 3
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['n'\]"):
        parse_tuning_spec(doc)
    doc = _tuning_doc("smc", _SMC_P)
    doc["draws"]["params"]["plant.mpp"] = {"dist": "uniform", "low": 0.0, "high": 1.0}
    with pytest.raises(ConfigError, match=r"plant\.mpp"):
        parse_tuning_spec(doc)


def test_shipped_robust_tuning_specs_share_objective_draws_and_budget():
    from importlib import resources

    root = resources.files("telecrane.scenarios").joinpath("tuning")
    docs = {
        p.name: tomllib.loads(p.read_text())
        for p in root.iterdir()
        if p.name.endswith("_robust.toml") or "_robust_" in p.name
    }
    assert {"smc_robust.toml", "pid_stabilised_robust.toml"} <= set(docs)
    first = next(iter(docs.values()))
    for d in docs.values():
        assert d["objective"] == first["objective"]
        assert d["draws"] == first["draws"]
        assert d["tune"]["budget"] == first["tune"]["budget"]
        assert d["objective"]["aggregate"] in ("max", "quantile")


# ------------------------------------------------------------------ statistics
def test_wilson_interval_from_scipy_matches_the_closed_form():
    from telecrane.sweep.analysis import wilson_interval

    for k, n in [(0, 64), (1, 64), (17, 64), (64, 64), (3, 7), (0, 1)]:
        lo, hi = stats.wilson_ci(k, n)
        lo2, hi2 = wilson_interval(k, n)
        assert lo == pytest.approx(lo2, abs=1e-9) and hi == pytest.approx(hi2, abs=1e-9)
    df = pd.DataFrame(
        {"draw": [0, 1, 2, 0, 1, 2], "controller": ["a"] * 3 + ["b"] * 3}
        | {"status": ["ok", "diverged", "ok", "ok", "ok", "ok"]}
    )
    ft = stats.failure_table(df).set_index("controller")
    assert ft.loc["a", "failures"] == 1 and ft.loc["b", "failures"] == 0
    assert (ft.loc["a", "low95"], ft.loc["a", "high95"]) == pytest.approx(stats.wilson_ci(1, 3))


def _rank_df(values: dict, failed: set) -> pd.DataFrame:
    rows = []
    for (draw, ctrl), (m1, m2) in values.items():
        st = "diverged" if (draw, ctrl) in failed else "ok"
        rows.append({"draw": draw, "controller": ctrl, "status": st, "m1": m1, "m2": m2})
    return pd.DataFrame(rows)


def test_ranking_follows_the_numbers():
    # draw 0: m1 A<B<C, m2 B<C<A; draw 1: A failed, m1 C<B, m2 B = C
    vals = {
        (0, "A"): (1.0, 3.0),
        (0, "B"): (2.0, 1.0),
        (0, "C"): (3.0, 2.0),
        (1, "A"): (math.nan, math.nan),
        (1, "B"): (5.0, 1.0),
        (1, "C"): (4.0, 1.0),
    }
    df = _rank_df(vals, {(1, "A")})
    ranks, labels = stats.rank_matrix(df, ["m1", "m2"])
    assert labels == ["A", "B", "C"]
    np.testing.assert_array_equal(ranks[0], [[1, 2, 3], [3, 1, 2]])
    np.testing.assert_array_equal(ranks[1], [[3, 2, 1], [3, 1.5, 1.5]])
    r = stats.ranking(df, ["m1", "m2"]).set_index("controller")
    # mean ranks by hand: A (1+3+3+3)/4, B (2+1+2+1.5)/4, C (3+2+1+1.5)/4
    assert r["mean_rank"].to_dict() == pytest.approx({"A": 2.5, "B": 1.625, "C": 1.875})
    assert list(r.sort_values("place").index) == ["B", "C", "A"]
    assert r.loc["A", "failures"] == 1
    # make A the smallest everywhere (and not failed): A moves to the first place
    better = {k: (0.0, 0.0) if k[1] == "A" else v for k, v in vals.items()}
    r2 = stats.ranking(_rank_df(better, set()), ["m1", "m2"]).set_index("controller")
    assert r2.loc["A", "place"] == 1 and r2.loc["A", "mean_rank"] == 1.0
    assert r2.loc["A", "p_first"] == 1.0
    # equal numbers: equal places and a shared P(first)
    same = {k: (1.0, 1.0) for k in vals}
    r3 = stats.ranking(_rank_df(same, set()), ["m1", "m2"])
    assert list(r3["place"]) == [1, 1, 1]
    assert r3["p_first"].to_numpy() == pytest.approx([1 / 3] * 3)


def test_paired_differences_and_sign_test():
    from scipy.stats import binomtest

    rng = np.random.default_rng(5)
    ref = rng.uniform(1, 2, 20)
    other = ref - 0.3  # better on every draw by 0.3
    df = pd.DataFrame(
        {"draw": np.r_[np.arange(20), np.arange(20)], "controller": ["r"] * 20 + ["o"] * 20}
        | {"status": "ok", "m": np.r_[ref, other]}
    )
    p = stats.paired_differences(df, ["m"], "r").iloc[0]
    assert p["n_better"] == 20 and p["n_worse"] == 0
    assert p["median_diff"] == pytest.approx(-0.3) and p["diff_low95"] == pytest.approx(-0.3)
    assert p["p_sign"] == pytest.approx(binomtest(20, 20).pvalue)


def test_estimator_metrics_by_hand():
    t = np.linspace(0.0, 3.0, 301)
    lmis = np.column_stack([np.sin(t), 2 + 0 * t, t])
    m = estimator_metrics(t, 0.5 * lmis, lmis, 1.0)
    for name in ("Mh", "Fl", "Fe"):
        assert m[f"Lhat_err_{name}"] == pytest.approx(0.5)
    assert m["Lmis_rms_Fl"] == pytest.approx(2.0)
    assert estimator_metrics(t, lmis, lmis, 1.0)["Lhat_err_Fe"] == 0.0
    assert estimator_metrics(t, 0 * lmis, lmis, 1.0)["Lhat_err_Mh"] == pytest.approx(1.0)


# ------------------------------------------------------------------ the compare spec
def test_held_out_seed_is_checked(tmp_path):
    with pytest.raises(ConfigError, match="smc_robust"):
        parse_compare_spec(_compare_doc(seed=5101))  # the shipped robust tunings' draw seed
    spec = tmp_path / "mine.toml"
    spec.write_text("[tune]\nseed = 3\n[draws]\nseed = 123456\n")
    doc = _compare_doc(seed=123456)
    doc["compare"]["tuning_specs"] = [str(spec)]
    with pytest.raises(ConfigError, match="held-out draws the tuning never saw"):
        parse_compare_spec(doc)
    parse_compare_spec(_compare_doc(seed=123457))  # another seed passes
    # gains from a tune folder: the seed of its draws (summary.json) is held out too
    run = tmp_path / "tune-out"
    run.mkdir()
    (run / "best.toml").write_text('[controller]\nname = "smc"\nK = [300.0, 210.0, 220.0]\n')
    (run / "summary.json").write_text('{"draws": {"seed": 4321}}')
    doc = _compare_doc(seed=4321)
    doc["controllers"]["smc"]["gains"] = str(run / "best.toml")
    with pytest.raises(ConfigError, match="its tuning's"):
        parse_compare_spec(doc)
    doc["compare"]["seed"] = 4322
    entry = {e.label: e for e in parse_compare_spec(doc).entries}["smc"]
    assert ("controller.K", [300.0, 210.0, 220.0]) in entry.overrides


def test_compare_spec_errors(tmp_path):
    doc = _compare_doc()
    doc["controllers"]["smc"]["gain"] = "printed"
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['gain'\]"):
        parse_compare_spec(doc)
    doc = _compare_doc()
    doc["controllers"]["smc"]["gains"] = "no_such_gains"
    with pytest.raises(ConfigError, match="neither 'printed'"):
        parse_compare_spec(doc)
    doc = _compare_doc()
    doc["compare"]["reference"] = "pid"
    with pytest.raises(ConfigError, match="not a controller label"):
        parse_compare_spec(doc)
    doc = _compare_doc()
    doc["params"]["plant.mq"] = {"dist": "uniform", "low": 0.0, "high": 1.0}
    with pytest.raises(ConfigError, match=r"plant\.mq"):
        parse_compare_spec(doc)
    doc = _compare_doc()
    doc["compare"]["rank_by"] = ["ess_psy"]
    with pytest.raises(ConfigError, match="not metrics of this comparison"):
        parse_compare_spec(doc)
    doc = _compare_doc()
    doc["compare"]["deviations"] = False
    assert "Aw_q" not in parse_compare_spec(doc).rank_by  # default list without Aw / Af
    doc["compare"]["rank_by"] = ["Aw_q"]
    with pytest.raises(ConfigError, match="need deviations = true"):
        parse_compare_spec(doc)
    gains = tmp_path / "best.toml"
    gains.write_text('[controller]\nname = "pid"\n')
    doc = _compare_doc()
    doc["controllers"]["smc"]["gains"] = str(gains)
    with pytest.raises(ConfigError, match="gains of controller 'pid'"):
        parse_compare_spec(doc)


def test_cli_refuses_a_bad_spec_with_one_line(tmp_path, capsys):
    from telecrane.cli import main

    bad = tmp_path / "bad.toml"
    bad.write_text("[compare]\ndraws = 2\nseed = 5101\n[controllers.smc]\ncontroller = 'smc'\n")
    assert main(["compare", str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "held-out" in err[0] and "Traceback" not in err[0]
    assert not (tmp_path / "out").exists()


def test_shipped_paper_uncertainty_spec():
    spec = load_compare_spec("paper_uncertainty")
    sw = spec.sweep
    assert sw.draws >= 64 and sw.disturbance == "wind+faults"
    assert dict(sw.base_set) == {"t_end": 45.0, "Ts": 0.001}
    ranges = {p.path: (p.dist.kind, dict(p.dist.params), p.scale) for p in sw.params}
    for k in ("kp", "kl", "ke"):
        assert ranges[f"plant.{k}"] == ("uniform", {"low": -0.1, "high": 0.1}, "relative")
    assert ranges["plant.mp"] == ("uniform", {"low": -0.5, "high": 1.0}, "relative")
    for b in ("bp", "bl", "be"):
        assert ranges[f"plant.{b}"] == ("uniform", {"low": -0.3, "high": 0.3}, "relative")
    assert ranges["wind.qw"][1] == {"low": 50.0, "high": 1000.0}
    for i in range(3):
        assert ranges[f"faults.delta.{i}"] == ("loguniform", {"low": 0.1, "high": 10.0}, "factor")
    assert sw.seed not in spec.checked_seeds.values()
    assert {"nfoc", "smc", "pid-stabilised"} <= {e.controller for e in spec.entries}


# ------------------------------------------------------------------ a tiny comparison, run
@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    from telecrane.cli import main

    out = tmp_path_factory.mktemp("compare")
    spec = out / "tiny.toml"
    import tomli_w

    spec.write_bytes(tomli_w.dumps(_compare_doc()).encode())
    assert main(["compare", str(spec), "--out", str(out / "res"), "--serial", "--no-progress"]) == 0
    return spec, out / "res"


def test_compare_pairs_every_controller_on_the_same_draws(tiny):
    _, res = tiny
    table = pd.read_parquet(res / "runs" / "results.parquet")
    assert sorted(set(table["controller"])) == ["nfoc", "nfoc-noest", "smc"]
    for _, grp in table.groupby("draw"):
        assert grp["seed"].nunique() == 1
        for col in ("plant.mp", "plant.kl", "wind.qw", "faults.delta.1"):
            assert grp[col].nunique() == 1
    assert table.groupby("controller").size().to_dict() == {"nfoc": 2, "nfoc-noest": 2, "smc": 2}
    # Aw / Af measured (three runs per draw), and the estimator compared only where it is on
    ok = table[table["status"] == "ok"]
    assert np.isfinite(ok[["Aw_q", "Af_psi"]].to_numpy(dtype=float)).all()
    if "Lhat_err_Fl" in table:
        assert table.loc[table["controller"] == "nfoc-noest", "Lhat_err_Fl"].isna().all()


def test_compare_writes_report_with_figures_and_tables(tiny):
    _, res = tiny
    md = (res / "report.md").read_text()
    for head in ("## Ranking", "## Failures", "## Metric distributions", "## Paired differences"):
        assert head in md
    assert "## Estimator" in md and "nfoc / nfoc-noest" in md  # the with/without table
    for png in ("compare_failures", "compare_ess", "compare_deviations", "compare_inputs"):
        assert (res / "figures" / f"{png}.png").stat().st_size > 1000
        assert f"figures/{png}.png" in md
    html = (res / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 5
    rank = pd.read_csv(res / "ranking.csv")
    assert sorted(rank["controller"]) == ["nfoc", "nfoc-noest", "smc"]
    table = pd.read_parquet(res / "runs" / "results.parquet")
    spec = load_compare_spec(tiny[0])
    want = stats.ranking(table, [m for m in spec.rank_by if m in table.columns])
    pd.testing.assert_frame_equal(rank, want, check_dtype=False)
    fails = pd.read_csv(res / "failure_rates.csv")
    assert set(fails.columns) >= {"controller", "failures", "low95", "high95"}
    assert "Only 2 draws: a smoke run" in md


def test_interrupted_compare_resumes(tiny, tmp_path):
    spec_path, res = tiny
    spec = load_compare_spec(spec_path)
    seen = []

    def stop_after_two(rec):
        seen.append(rec["run_id"])
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_compare(spec, tmp_path / "r", executor="serial", on_record=stop_after_two)
    assert len(list((tmp_path / "r" / "runs" / "parts").glob("*.json"))) == 2
    again = run_compare(spec, tmp_path / "r", executor="serial", report=False)
    assert again.sweep.n_skipped == 2 and again.sweep.n_run == again.sweep.n_total - 2
    full = pd.read_parquet(res / "runs" / "results.parquet")
    cols = [c for c in full.columns if c != "wall_time"]
    pd.testing.assert_frame_equal(again.sweep.table[cols], full[cols])


def test_compare_spec_file_errors_are_one_line(tmp_path):
    """A folder, a non-UTF-8 file and an unknown name each give a ConfigError naming the fix."""
    with pytest.raises(ConfigError, match="is a folder, not a file"):
        load_compare_spec(tmp_path)
    latin = tmp_path / "latin.toml"
    latin.write_bytes("description = 'Gr\xfc\xdfe'\n".encode("latin-1"))
    with pytest.raises(ConfigError, match="not UTF-8 text"):
        load_compare_spec(latin)
    with pytest.raises(ConfigError, match=r"one of the shipped specs \['paper_uncertainty'\]"):
        load_compare_spec("no_such_spec")
