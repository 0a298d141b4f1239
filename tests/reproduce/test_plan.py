"""The run list of the reproduction: complete, paired, and every scenario resolves."""

from __future__ import annotations

import pytest

from telecrane import reproduce as R
from telecrane.cli import build_parser
from telecrane.errors import ConfigError


def test_plan_is_complete_and_paired():
    plan = R.build_plan()
    ids = [s.id for s in plan]
    assert len(ids) == len(set(ids))
    assert {s.group for s in plan} == {"main", "sensitivity", "estimator", "literal"}
    for ctrl, alpha in (
        ("nfoc", 1.0),
        ("nfoc", 0.95),
        ("nfoc", 0.9),
        ("smc", None),
        ("pid", None),
        ("pid-stabilised", None),
    ):
        for d in ("none", "wind", "wind+faults"):
            assert R.main_id(ctrl, alpha, d) in ids
    for s in plan:
        if s.group != "main":
            assert s.reference in ids, s
    sens = [s for s in plan if s.group == "sensitivity"]
    assert [dict(s.uncertainty) for s in sens] == list(R.SENSITIVITY_CASES.values())
    assert all(s.alpha == 0.95 and s.disturbance == "wind+faults" for s in sens)


def test_every_run_resolves_with_its_overrides():
    for spec in R.build_plan():
        scn = R.resolve_scenario(spec, Ts=1e-2)
        assert scn.name == spec.id and scn.Ts == 1e-2
        assert scn.controller.name == spec.controller
        assert (scn.wind is None) == (spec.disturbance == "none")
        assert (scn.faults is None) == (spec.disturbance != "wind+faults")
        d = scn.to_dict()
        for dotted, value in spec.overrides:
            cur = d
            for part in dotted.split("."):
                cur = cur[part]
            assert cur == value, (spec.id, dotted)


def test_bad_override_is_a_clear_error():
    spec = R.RunSpec(
        "x", "literal", "x", "nfoc", 1.0, "none", overrides=(("controller.use_modle", False),)
    )
    with pytest.raises(ConfigError, match=r"controller\.use_modle"):
        R.resolve_scenario(spec)


def test_reproduce_rejects_bad_options(tmp_path):
    with pytest.raises(ConfigError, match="engine"):
        R.reproduce(out=tmp_path / "a", engine="gpu", progress=False)
    with pytest.raises(ConfigError, match="workers"):
        R.reproduce(out=tmp_path / "b", workers=0, progress=False)
    with pytest.raises(ConfigError, match="unknown group"):
        R.reproduce(out=tmp_path / "c", groups=["nope"], progress=False)
    assert not (tmp_path / "a").exists()


def test_command_line_options():
    p = build_parser()
    args = p.parse_args(
        [
            "reproduce",
            "--quick",
            "--out",
            "x",
            "--workers",
            "3",
            "--force",
            "--docs-figures",
            "d",
            "--no-progress",
            "--ts",
            "0.002",
        ]
    )
    assert args.quick and args.force and args.no_progress
    assert (args.out, args.workers, args.docs_figures, args.ts) == ("x", 3, "d", 0.002)


def test_the_plan_reads_the_papers_facts():
    from telecrane.disturbances import DISTURBANCES
    from telecrane.paper import SECTION_4_3_CASES

    assert R.SENSITIVITY_CASES == {k: dict(v) for k, v in SECTION_4_3_CASES.items()}
    main = [s for s in R.build_plan() if s.group == "main"]
    assert {s.disturbance for s in main} == set(DISTURBANCES)
    assert len(main) == 6 * len(DISTURBANCES)


def test_every_figure_draws_runs_of_the_plan():
    from telecrane.reproduce.figures import KINDS

    ids = {s.id for s in R.build_plan()}
    for sp in R.FIGURES:
        used = {rid for _, rid in (*sp.runs, *sp.baselines)} | {sp.reference} - {None}
        assert used <= ids, (sp.stem, sorted(used - ids))
        assert sp.kind in KINDS, sp
    specs, missing = R.figure_specs(ids)
    assert missing == [] and [s.stem for s in specs] == [s.stem for s in R.FIGURES]
    specs, missing = R.figure_specs(ids - {"sens-case2", "nfoc-a0.95-wf"})
    assert "fig11b_robustness_deviation: its runs are missing" in missing
    assert "fig11_robustness: drawn without ['nfoc-a0.95-wf', 'sens-case2']" in missing
