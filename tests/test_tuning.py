"""Tests of controller gain tuning (telecrane.tuning and `telecrane tune`).

Short runs (t_end 2-5 s at Ts = 2 ms) and tiny budgets keep the file fast; the simulator's
numbers are compared to hand computations from telecrane.metrics on the same runs.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib

import numpy as np
import pandas as pd
import pytest

from telecrane.cli import main
from telecrane.controllers import make_config
from telecrane.errors import ConfigError
from telecrane.metrics import summary
from telecrane.scenario import DivergenceBounds, paper_scenario
from telecrane.simulation import simulate
from telecrane.tuning import (
    METRICS,
    Case,
    Objective,
    Parameter,
    TuningProblem,
    get_param,
    load_tuning_spec,
    parse_tuning_spec,
    set_param,
    shipped_specs,
    tunable_fields,
    tune,
)

TS = 2e-3


def _smc_base(t_end: float = 5.0):
    return paper_scenario("smc", t_end=t_end, Ts=TS)


# ------------------------------------------------------------------------------ parameter paths
def test_get_set_vector_entry_on_frozen_config():
    cfg = make_config("smc")
    assert get_param(cfg, "controller.lam[1]") == 0.4
    new = set_param(cfg, "controller.lam[1]", 1.25)
    assert new.lam == (0.8, 1.25, 0.5)
    assert cfg.lam == (0.8, 0.4, 0.5)  # the original is untouched (frozen, replaced)
    assert type(new) is type(cfg)
    # the sweep's dotted index is the same path
    assert get_param(new, "controller.lam.1") == 1.25


def test_get_set_matrix_entry_and_tied_vector():
    cfg = make_config("smc")
    assert get_param(cfg, "controller.rho[0][0]") == 1.1
    new = set_param(cfg, "controller.rho[2, 0]", 0.05)
    assert new.rho == ((1.1, 0.0), (0.0, 0.9), (0.05, 0.0))
    assert get_param(new, "controller.rho[2][0]") == 0.05
    tied = set_param(cfg, "controller.K", 99.0)
    assert tied.K == (99.0, 99.0, 99.0)
    assert get_param(tied, "controller.K") == 99.0
    with pytest.raises(ConfigError, match="unequal entries"):
        get_param(cfg, "controller.K")  # (250, 210, 220): a tie is undefined
    nf = set_param(make_config("nfoc"), "controller.alpha", 0.95)
    assert nf.alpha == 0.95 and get_param(nf, "controller.alpha") == 0.95


def test_path_errors_list_the_tunable_fields():
    cfg = make_config("smc")
    assert tunable_fields(cfg) == {"lam": (3,), "rho": (3, 2), "K": (3,)}
    with pytest.raises(ConfigError) as exc:
        get_param(cfg, "controller.eta[0]")
    msg = str(exc.value)
    assert "'eta'" in msg and "lam (3,)" in msg and "rho (3, 2)" in msg and "K (3,)" in msg
    with pytest.raises(ConfigError, match="tunable"):
        get_param(cfg, "controller.sign")  # a string field is not a gain
    with pytest.raises(ConfigError, match="out of range"):
        get_param(cfg, "controller.lam[3]")
    with pytest.raises(ConfigError, match="index"):
        get_param(cfg, "controller.rho[1]")
    with pytest.raises(ConfigError, match="only controller gains"):
        get_param(cfg, "plant.mp")
    # the config's own validation runs on every candidate
    with pytest.raises(ConfigError, match="positive"):
        set_param(cfg, "controller.lam[0]", -1.0)


def test_parameter_box_validation():
    with pytest.raises(ConfigError, match="low < high"):
        Parameter("controller.lam[0]", 2.0, 2.0)
    with pytest.raises(ConfigError, match="low < high"):
        Parameter("controller.lam[0]", 3.0, 1.0)
    with pytest.raises(ConfigError, match="log scale needs low > 0"):
        Parameter("controller.rho[0][0]", 0.0, 1.0, "log")
    with pytest.raises(ConfigError, match="scale"):
        Parameter("controller.lam[0]", 0.1, 1.0, "cubic")
    p = Parameter("controller.K.0", 10.0, 1000.0, "log")
    assert p.path == "controller.K[0]"
    assert p.from_unit(0.5) == pytest.approx(100.0, rel=1e-12)
    assert p.to_unit(100.0) == pytest.approx(0.5, rel=1e-12)
    # a bound that the config rejects is reported when the problem is built
    with pytest.raises(ConfigError, match="bound"):
        TuningProblem(_smc_base(), {"controller.lam[0]": (0.0, 1.0)}, Objective({"IAE_psi": 1}))
    with pytest.raises(ConfigError, match="same entry"):
        TuningProblem(
            _smc_base(),
            {"controller.lam[0]": (0.1, 1.0), "controller.lam": (0.1, 1.0)},
            Objective({"IAE_psi": 1}),
        )


# ------------------------------------------------------------------------------ spec validation
_SPEC = """
[tune]
name = "t"
method = "random"
budget = 4
seed = 3

[base]
controller = "smc"
set = { t_end = 2.0, Ts = 0.002 }

[parameters."controller.lam[1]"]
low = 0.2
high = 2.0
scale = "log"

[objective]
terms = { IAE_psi = 1.0, IAE_q = 1.0 }

[cases.nominal]
"""


def _spec(extra: str = "", replace: tuple[str, str] | None = None) -> dict:
    text = _SPEC if replace is None else _SPEC.replace(*replace)
    return tomllib.loads(text + extra)


def test_spec_parses_and_shipped_example_loads():
    spec = parse_tuning_spec(_spec())
    assert spec.method == "random" and spec.budget == 4 and spec.seed == 3
    assert spec.problem.paths == ("controller.lam[1]",)
    assert spec.problem.base.t_end == 2.0 and spec.problem.base.controller.name == "smc"
    assert "smc_lam_K" in shipped_specs()
    shipped = load_tuning_spec("smc_lam_K")
    assert [c.name for c in shipped.problem.objective.cases] == ["nominal", "wind"]
    wind = shipped.problem.objective.cases[1].apply(shipped.problem.base)
    assert wind.wind is not None and wind.wind.t_on == 2.0 and wind.wind.scale == 5.0
    pid = load_tuning_spec("pid_stabilised_lqr")
    heavy = pid.problem.objective.cases[2].apply(pid.problem.base)
    assert heavy.plant.mp == pytest.approx(2.0 * heavy.nominal.mp, rel=1e-12)
    assert heavy.nominal == pid.problem.base.nominal and heavy.wind is None
    assert pid.problem.objective.aggregate == "max"


@pytest.mark.parametrize(
    ("extra", "replace", "match"),
    [
        ("", ("[tune]", "bogus = 1\n[tune]"), "unknown key 'bogus'; valid keys: description, tune"),
        ("", ('name = "t"', 'name = "t"\nbudgets = 3'), "unknown key 'budgets'.*budget"),
        ("", ('scale = "log"', 'scale = "log"\nstep = 1'), "unknown key 'step'.*low, high"),
        (
            "",
            ("controller.lam[1]", "controller.gamma[1]"),
            r"no tunable field 'gamma'.*lam \(3,\), rho \(3, 2\), K \(3,\)",
        ),
        ("", ("high = 2.0", "high = 0.2"), "low < high"),
        ("", ("IAE_q", "IAE_z"), "unknown metric 'IAE_z'"),
        ("", ('method = "random"', 'method = "bayes"'), "method expected one of"),
        ("weights = 2\n", None, "unknown key 'weights'.*weight, disturbance"),
        ("", ('controller = "smc"', 'controller = "smc"\nscenario = "paper_smc"'), "excludes"),
        ("", ('controller = "smc"', 'controller = "smc"\nconfig = {}'), "only used with"),
        ("", ("t_end = 2.0", "t_end = 2.0, tend = 3"), "unknown key 'tend'"),
        ("", ("budget = 4", "budget = 0"), "budget expected an integer >= 1"),
    ],
)
def test_spec_errors(extra, replace, match):
    with pytest.raises(ConfigError, match=match):
        parse_tuning_spec(_spec(extra, replace))


def test_base_table_is_the_one_base_grammar(tmp_path):
    """[base] of a tuning spec is telecrane.config.base's: paper (default), inline or a file."""
    default = parse_tuning_spec(_spec()).problem.base
    paper = parse_tuning_spec(
        _spec("", ('controller = "smc"', 'scenario = "paper"\ncontroller = "smc"'))
    )
    assert paper.problem.base.to_dict() == default.to_dict()
    inline = _spec()
    inline["base"] = {"scenario": "inline", "config": default.to_dict()}
    assert parse_tuning_spec(inline).problem.base.to_dict() == default.to_dict()
    # a scenario file relative to the spec's folder, with an indexed override of a gain
    dump_path = tmp_path / "start.toml"
    from telecrane.config import dump_scenario

    dump_scenario(default, dump_path)
    doc = _spec()
    doc["base"] = {"scenario": "start.toml", "set": {"controller.rho[0][1]": 0.25}}
    base = parse_tuning_spec(doc, root=tmp_path).problem.base
    assert base.controller.rho[0] == (default.controller.rho[0][0], 0.25)
    assert base.controller.lam == default.controller.lam and base.t_end == default.t_end
    with pytest.raises(ConfigError, match=r"unknown parameter name 'controller.lam\[7\]'"):
        doc["base"]["set"] = {"controller.lam[7]": 0.25}
        parse_tuning_spec(doc, root=tmp_path)


def test_case_and_objective_validation():
    with pytest.raises(ConfigError, match="disturbance"):
        Case("x", disturbance="storm")
    with pytest.raises(ConfigError, match="unique"):
        Objective({"IAE_psi": 1.0}, cases=(Case("a"), Case("a")))
    with pytest.raises(ConfigError, match="at least one weight"):
        Objective({"IAE_psi": 0.0})
    with pytest.raises(ConfigError, match="unknown key"):
        # a bad dotted override is caught when the problem is built, not mid-search
        TuningProblem(
            _smc_base(),
            {"controller.lam[0]": (0.1, 1.0)},
            Objective({"IAE_psi": 1.0}, cases=(Case("w", set={"wind.nope": 1.0}),)),
        )
    assert len(METRICS) == 5 * 4 + 3 * 3


# ------------------------------------------------------------------------------ the objective
def _trapz(t, g):
    return float(np.sum(0.5 * (g[1:] + g[:-1]) * np.diff(t)))


def test_objective_equals_hand_computation_from_metrics():
    base = _smc_base(4.0)
    terms = {"IAE_psi": 1.0, "ts_q": 0.5, "effort_Fl": 1e-6, "ITAE_theta": 2.0, "Mp_s": 0.3}
    cases = (
        Case("nominal", weight=1.0),
        Case("windy", weight=0.5, disturbance="wind", set={"wind.t_on": 1.0, "wind.scale": 8.0}),
    )
    prob = TuningProblem(base, {"controller.lam[1]": (0.2, 3.0, "log")}, Objective(terms, cases))
    values = {"controller.lam[1]": 0.9}
    rec = prob.evaluate(values)

    total = 0.0
    for case in cases:
        scn = case.apply(base)
        scn = dataclasses.replace(
            scn, controller=dataclasses.replace(scn.controller, lam=(0.8, 0.9, 0.5))
        )
        res = simulate(scn)
        assert res.ok
        s = summary(res)
        theta = res.output("theta")
        itae = _trapz(res.t, res.t * np.abs(theta - res.ref[4])) * 180.0 / math.pi
        ts_q = s["ts_q"] if math.isfinite(s["ts_q"]) else scn.t_end
        hand = s["IAE_psi"] + 0.5 * ts_q + 1e-6 * s["effort_Fl"] + 2.0 * itae + 0.3 * s["Mp_s"]
        got = rec[f"{case.name}.objective"]
        print(f"{case.name}: objective {got!r} vs hand {hand!r}")
        assert got == pytest.approx(hand, rel=1e-12, abs=0.0), abs(got - hand)
        assert rec[f"{case.name}.ITAE_theta"] == pytest.approx(itae, rel=1e-12)
        assert rec[f"{case.name}.IAE_psi"] == s["IAE_psi"]
        total += case.weight * hand
    assert rec["objective"] == pytest.approx(total, rel=1e-12)
    # the worst case instead of the sum
    prob_max = TuningProblem(
        base,
        {"controller.lam[1]": (0.2, 3.0, "log")},
        Objective(terms, cases, aggregate="max"),
    )
    rec_max = prob_max.evaluate(values)
    worst = max(c.weight * rec[f"{c.name}.objective"] for c in cases)
    assert rec_max["objective"] == pytest.approx(worst, rel=1e-12)
    # normalised by a baseline's values: each term divided by its scale
    scales = {f"{c.name}.{m}": 2.0 for c in cases for m in terms}
    rec_n = prob.score(prob.measure(values), scales)
    assert rec_n["objective"] == pytest.approx(total / 2.0, rel=1e-12)


def test_diverged_run_is_penalised_by_its_failure_time():
    # a tight swing bound (0.005 rad) makes the SMC run count as diverged at t = 0.31 s
    base = paper_scenario("smc", t_end=4.0, Ts=TS, bounds=DivergenceBounds(theta_max=0.005))
    prob = TuningProblem(
        base,
        {"controller.lam[0]": (0.5, 3.0)},
        Objective({"IAE_psi": 1.0}, divergence_penalty=100.0),
    )
    rec = prob.evaluate(prob.baseline_values())
    res = simulate(base)
    print(res.status, res.message)
    assert res.status == "diverged"
    assert rec["nominal.status"] == "diverged" and rec["status"] == "diverged"
    expected = 100.0 * (2.0 - res.t_fail / base.t_end)
    assert rec["objective"] == pytest.approx(expected, rel=1e-12)
    assert 0.0 < res.t_fail < base.t_end
    assert math.isnan(rec["nominal.IAE_psi"])
    assert "theta" in rec["nominal.message"]


# ------------------------------------------------------------------------------ the search
def _lam_problem(t_end=3.0):
    return TuningProblem(
        _smc_base(t_end),
        {"controller.lam[1]": (0.2, 4.0, "log"), "controller.lam[2]": (0.2, 4.0, "log")},
        Objective({"IAE_psi": 1.0, "IAE_q": 10.0, "IAE_s": 10.0}),
    )


def test_same_seed_same_history():
    prob = _lam_problem()
    a = tune(prob, method="differential_evolution", budget=10, seed=7, popsize=5)
    b = tune(prob, method="differential_evolution", budget=10, seed=7, popsize=5)
    c = tune(prob, method="differential_evolution", budget=10, seed=8, popsize=5)
    ha, hb, hc = (r.history.drop(columns="wall_time") for r in (a, b, c))
    pd.testing.assert_frame_equal(ha, hb, check_exact=True)
    assert not ha[list(prob.paths)].equals(hc[list(prob.paths)])
    assert len(ha) == 11 and (ha["phase"] == "search").sum() == 10
    # the baseline point seeds the initial population and is served from the cache
    assert bool(ha.loc[1, "cached"]) and ha.loc[1, "objective"] == ha.loc[0, "objective"]
    assert a.best_objective == ha.loc[a.best_eval, "objective"] == ha["objective"][1:].min()


def test_tuning_improves_the_default_smc_gains():
    # Measured beforehand: the Table-2 SMC gains (lam = 0.8, 0.4, 0.5) score J = 109.7 on this
    # 5 s nominal run; this search (24 evaluations) raises lam_phi and lam_q, lowers lam_psi,
    # and reaches J = 38.0 (-65 %).
    prob = TuningProblem(
        _smc_base(5.0),
        {
            "controller.lam[0]": (0.2, 4.0, "log"),
            "controller.lam[1]": (0.2, 4.0, "log"),
            "controller.lam[2]": (0.2, 4.0, "log"),
        },
        Objective({"IAE_psi": 0.1, "IAE_q": 10.0, "IAE_s": 10.0, "IAE_theta": 1.0}),
    )
    r = tune(prob, method="differential_evolution", budget=24, seed=1, popsize=6)
    print(
        f"baseline J = {r.baseline_objective:.6g}, tuned J = {r.best_objective:.6g}, "
        f"improvement = {100 * r.improvement:.2f} %, best = {r.best_params}"
    )
    assert r.improvement > 0.0
    assert r.best_objective < r.baseline_objective
    # the tuned scenario reproduces the best objective
    again = prob.evaluate(r.best_params)["objective"]
    assert again == r.best_objective
    assert r.scenario.controller.lam == tuple(r.best_params[p] for p in prob.paths)


def _quadratic(scn):
    """An analytic stand-in objective: minimum 0 at lam = (*, 1.3, 0.45), K[0] = 300."""
    lam = scn.controller.lam
    k = scn.controller.K[0]
    return (lam[1] - 1.3) ** 2 + 4.0 * (lam[2] - 0.45) ** 2 + (math.log10(k / 300.0)) ** 2


def _quad_problem():
    return TuningProblem(
        _smc_base(),
        {
            "controller.lam[1]": (0.1, 3.0),
            "controller.lam[2]": (0.1, 3.0, "log"),
            "controller.K[0]": (10.0, 5000.0, "log"),
        },
        _quadratic,
    )


@pytest.mark.parametrize(
    ("method", "budget", "tol"),
    [("differential_evolution", 600, 1e-3), ("nelder-mead", 400, 1e-6), ("random", 400, 0.15)],
)
def test_optimiser_finds_known_minimum_of_a_quadratic(method, budget, tol):
    prob = _quad_problem()
    # nelder-mead is deterministic and refuses a seed (it would ignore it)
    r = tune(prob, method=method, budget=budget, seed=0 if method == "nelder-mead" else 11)
    x = r.best_params
    err = max(
        abs(x["controller.lam[1]"] - 1.3),
        abs(x["controller.lam[2]"] - 0.45),
        abs(math.log10(x["controller.K[0]"] / 300.0)),
    )
    print(f"{method}: best {x}, J = {r.best_objective:.3g}, largest error {err:.3g}")
    assert err < tol, err
    assert r.best_objective == pytest.approx(_quadratic(r.scenario), rel=1e-12)
    n_search = int((r.history["phase"] == "search").sum())
    assert n_search <= budget
    if method == "random":
        assert n_search == budget


def test_process_pool_gives_the_serial_history():
    prob = _quad_problem()
    serial = tune(prob, method="differential_evolution", budget=30, seed=5, popsize=6)
    pooled = tune(prob, method="differential_evolution", budget=30, seed=5, popsize=6, workers=2)
    pd.testing.assert_frame_equal(
        serial.history.drop(columns="wall_time"), pooled.history.drop(columns="wall_time")
    )
    with pytest.raises(ConfigError, match="workers must be 1"):
        tune(prob, method="nelder-mead", budget=5, workers=2)
    with pytest.raises(ConfigError, match="budget >= 2"):
        tune(prob, method="differential_evolution", budget=8, popsize=5)


# ------------------------------------------------------------------------------ the CLI
def test_cli_writes_every_file_and_refuses_a_non_empty_folder(tmp_path, capsys):
    spec = tmp_path / "spec.toml"
    spec.write_text(_SPEC + '\n[cases.windy]\ndisturbance = "wind"\n', encoding="utf-8")
    out = tmp_path / "out"
    assert main(["tune", str(spec), "--out", str(out), "--budget", "3"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(
        ["history.csv", "best.toml", "tuned_scenario.toml", "summary.json", "convergence.png"]
    )
    hist = pd.read_csv(out / "history.csv")
    assert len(hist) == 4 and list(hist["phase"]) == ["baseline"] + ["search"] * 3
    summ = json.loads((out / "summary.json").read_text())
    assert summ["budget"] == 3 and set(summ["cases"]) == {"nominal", "windy"}
    assert summ["tuned"]["objective"] == pytest.approx(hist["objective"][1:].min(), rel=1e-12)
    assert summ["baseline"]["objective"] == pytest.approx(hist["objective"][0], rel=1e-12)
    from telecrane.config import load_scenario

    best = load_scenario(out / "best.toml")
    assert best.controller.lam[1] == pytest.approx(summ["tuned"]["params"]["controller.lam[1]"])
    tuned = load_scenario(out / "tuned_scenario.toml")
    assert tuned.t_end == 2.0 and tuned.controller == best.controller
    assert (out / "convergence.png").stat().st_size > 1000
    capsys.readouterr()
    assert main(["tune", str(spec), "--out", str(out), "--budget", "3"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert main(["tune", str(spec), "--out", str(out), "--budget", "2", "--force"]) == 0
    assert len(pd.read_csv(out / "history.csv")) == 3
    bad = tmp_path / "bad.toml"
    bad.write_text(_SPEC.replace("controller.lam[1]", "controller.zeta"), encoding="utf-8")
    assert main(["tune", str(bad), "--out", str(tmp_path / "o2")]) == 2
    err = capsys.readouterr().err
    assert "zeta" in err and "lam (3,)" in err


# ------------------------------------------------------------- method-specific options
@pytest.mark.parametrize(
    ("method", "extra", "needles"),
    [
        ("random", "popsize = 8", ["[tune].popsize", "'differential_evolution'", "'random'"]),
        ("nelder-mead", "popsize = 8", ["[tune].popsize", "'nelder-mead' would ignore it"]),
        ("nelder-mead", "seed = 3", ["[tune].seed", "'random'", "'nelder-mead'"]),
        ("nelder-mead", "workers = 2", ["[tune].workers", "'nelder-mead'"]),
    ],
)
def test_spec_refuses_options_the_method_ignores(method, extra, needles):
    text = _SPEC.replace('method = "random"', f'method = "{method}"').replace("seed = 3\n", "")
    text = text.replace('name = "t"', f'name = "t"\n{extra}')
    with pytest.raises(ConfigError) as info:
        parse_tuning_spec(tomllib.loads(text))
    msg = str(info.value)
    for n in needles:
        assert n in msg, f"{n!r} missing from: {msg}"


def test_spec_accepts_options_where_they_apply():
    text = _SPEC.replace('method = "random"', 'method = "differential_evolution"')
    spec = parse_tuning_spec(tomllib.loads(text.replace('name = "t"', 'name = "t"\npopsize = 8')))
    assert spec.popsize == 8 and spec.seed == 3
    nm = parse_tuning_spec(
        tomllib.loads(
            _SPEC.replace('method = "random"', 'method = "nelder-mead"').replace("seed = 3\n", "")
        )
    )
    assert nm.method == "nelder-mead" and nm.seed == 0 and nm.popsize is None


def test_tune_refuses_options_the_method_ignores():
    prob = _quad_problem()
    for method in ("random", "nelder-mead"):
        with pytest.raises(ConfigError, match=r"popsize \(= 6\) applies to method"):
            tune(prob, method=method, budget=5, popsize=6)
    with pytest.raises(ConfigError, match=r"seed \(= 4\).*nelder-mead is deterministic"):
        tune(prob, method="nelder-mead", budget=5, seed=4)


def test_cli_method_override_refuses_an_ignored_spec_option(tmp_path, capsys):
    text = _SPEC.replace('method = "random"', 'method = "differential_evolution"')
    spec = tmp_path / "de.toml"
    spec.write_text(text.replace('name = "t"', 'name = "t"\npopsize = 5'), encoding="utf-8")
    out = tmp_path / "o"
    assert main(["tune", str(spec), "--out", str(out), "--method", "random"]) == 2
    err = capsys.readouterr().err
    assert "[tune].popsize = 5" in err and "--method random" in err, err
    plain = tmp_path / "plain.toml"
    plain.write_text(_SPEC, encoding="utf-8")  # random with seed = 3
    assert main(["tune", str(plain), "--out", str(out), "--method", "nelder-mead"]) == 2
    err = capsys.readouterr().err
    assert "[tune].seed = 3" in err and "--method nelder-mead" in err, err
    assert not out.exists()
