"""`telecrane reproduce --quick` end to end (one run of the command, shared by the tests)."""

from __future__ import annotations

import csv
import json
import math
import shutil

import numpy as np
import pandas as pd
import pytest

from telecrane import reproduce as R
from telecrane.cli import main
from telecrane.config import load_scenario
from telecrane.metrics import disturbance_deviation, output_metrics
from telecrane.paper import paper_value
from telecrane.report import fmt
from telecrane.reproduce.runner import _execute
from telecrane.results import SimulationResult
from telecrane.scenario import Scenario

FIGURES = [
    "fig02_drum_rotation",
    "fig03_boom_luff",
    "fig04_boom_extension",
    "fig05_rope_length",
    "fig06_payload_swing",
    "fig07_drum_torque",
    "fig08_luff_force",
    "fig09_telescopic_force",
    "fig10_estimator",
    "fig11_robustness",
    "fig12_pid",
    "fig13_smc",
]


@pytest.fixture(scope="module")
def out(quick_reproduction):
    """The session's one ``reproduce --quick`` folder (tests/conftest.py); read only."""
    return quick_reproduction


def _summary(out) -> list[dict[str, str]]:
    """The rows of ``summary.csv`` (the file closed again: warnings are errors)."""
    with open(out / "summary.csv", encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def test_every_file_is_written(out):
    for stem in FIGURES:
        for ext in ("png", "svg"):
            p = out / "figures" / f"{stem}.{ext}"
            assert p.is_file() and p.stat().st_size > 1000, p
    for name in ("table3", "table4"):
        assert (out / "tables" / f"{name}.csv").is_file()
        assert (out / "tables" / f"{name}.md").is_file()
    for f in ("report.md", "report.html", "summary.csv", "reproduce.json", R.MARKER):
        assert (out / f).is_file(), f
    assert (out.parent / "docs_figures" / "luff_orders.png").is_file()
    plan = R.build_plan()
    for spec in plan:
        d = out / "runs" / spec.id
        for f in (
            "timeseries.parquet",
            "scenario.json",
            "scenario.toml",
            "metrics.json",
            "result.json",
        ):
            assert (d / f).is_file(), d / f


def test_summary_reports_every_run(out):
    rows = list(_summary(out))
    assert [r["id"] for r in rows] == [s.id for s in R.build_plan()]
    for r in rows:
        assert r["status"] in ("ok", "diverged"), r
        if r["status"] == "diverged":
            assert math.isfinite(float(r["t_fail"])), r
    cfg = json.loads((out / "reproduce.json").read_text())
    assert cfg["quick"] is True and cfg["Ts"] == R.QUICK_TS
    assert set(cfg["timings_s"]) >= {"runs", "analysis", "figures", "report", "total"}
    prov = cfg["provenance"]  # telecrane.provenance: versions, machine, time, command
    assert prov["telecrane"] and prov["packages"]["numpy"] and prov["time_utc"].endswith("Z")
    assert isinstance(prov["command"], str) and "python" in prov


def _load(out, rid):
    return SimulationResult.load(out / "runs" / rid)


@pytest.mark.parametrize("table", [3, 4])
def test_tables_hold_the_metrics_of_the_saved_series(out, table):
    df = pd.read_csv(out / "tables" / f"table{table}.csv")
    assert len(df) == 3 * 5 * 4  # three blocks of 5 metrics x 4 outputs in each table
    assert list(df.columns[:10]) == [
        "table",
        "block",
        "controller",
        "alpha",
        "metric",
        "output",
        "unit",
        "ours",
        "paper",
        "paper_printed",
    ]
    checked = 0
    for (ctrl, alpha), grp in df.groupby(["controller", "alpha"], dropna=False):
        a = None if pd.isna(alpha) else float(alpha)
        pctrl = "pid" if ctrl == "pid-stabilised" else ctrl
        ids = {d: R.main_id(ctrl, a, d) for d in ("none", "wind", "wind+faults")}
        res = {d: _load(out, i) for d, i in ids.items()}
        om = output_metrics(res["none"]) if res["none"].ok else None
        aw = (
            disturbance_deviation(res["wind"], res["none"], 20.0, "Aw")
            if (res["wind"].ok and res["none"].ok)
            else None
        )
        af = (
            disturbance_deviation(res["wind+faults"], res["wind"], 25.0, "Af")
            if (res["wind+faults"].ok and res["wind"].ok)
            else None
        )
        for _, row in grp.iterrows():
            pv = paper_value(pctrl, row["metric"], row["output"], a)
            if pv.value is None:
                assert pd.isna(row["paper"])
            else:
                assert row["paper"] == pv.value
            src = {"Aw": aw, "Af": af}.get(row["metric"], om)
            if src is None:
                assert pd.isna(row["ours"]) and isinstance(row["note"], str), row
                continue
            want = (
                src.loc[row["metric"], row["output"]]
                if row["metric"] in ("Mp", "ts", "ess")
                else src[row["output"]]
            )
            if math.isinf(want):
                assert math.isinf(row["ours"])
            else:
                assert row["ours"] == pytest.approx(want, rel=1e-9, abs=1e-15), row.to_dict()
            checked += 1
    assert checked >= 40


def test_parquet_file_and_loaded_result_agree(out):
    d = out / "runs" / "nfoc-a0.9-wf"
    a = pd.read_parquet(d / "timeseries.parquet")
    b = SimulationResult.load(d).to_frame().reset_index()
    assert list(a.columns) == list(b.columns)
    assert np.array_equal(a.to_numpy(), b.to_numpy(), equal_nan=True)


def _md_tables(md: str) -> dict[str, tuple[list[str], dict[str, list[str]], list[str]]]:
    """``{caption: (header, {metric: cells}, notes)}`` of the Markdown tables in ``md``."""
    tables: dict = {}
    lines = md.splitlines()
    for i, line in enumerate(lines):
        if not (line.startswith("**") and line.endswith("**")):
            continue
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        if j >= len(lines) or not lines[j].startswith("| metric |"):
            continue
        header = [c.strip() for c in lines[j].strip("|").split(" | ")]
        rows, notes = {}, []
        k = j + 2
        while k < len(lines) and lines[k].startswith("| "):
            cells = [c.strip() for c in lines[k].strip().strip("|").split(" | ")]
            rows[cells[0]] = cells
            k += 1
        while k < len(lines) and (not lines[k].strip() or lines[k].startswith("*")):
            if lines[k].startswith("*"):
                notes.append(lines[k].strip("*"))
            k += 1
        tables[line.strip("*")] = (header, rows, notes)
    return tables


@pytest.mark.parametrize("table", [3, 4])
def test_markdown_tables_put_each_number_in_its_cell(out, table):
    df = pd.read_csv(out / "tables" / f"table{table}.csv")
    for md in ((out / "tables" / f"table{table}.md").read_text(), (out / "report.md").read_text()):
        tables = _md_tables(md)
        checked = 0
        for _, r in df.iterrows():
            header, rows, _ = tables[r["block"]]
            cells = rows[r["metric"]]
            assert len(cells) == len(header) == 13, (header, cells)
            ours = cells[header.index(f"{r['output']} ours")]
            paper = cells[header.index(f"{r['output']} paper")]
            diff = cells[header.index(f"{r['output']} diff")]
            assert ours == fmt(r["ours"]), (r.to_dict(), cells)
            assert paper == ("X" if pd.isna(r["paper"]) else fmt(r["paper"])), r.to_dict()
            if pd.isna(r["ours"]) or pd.isna(r["paper"]):
                assert diff == "n/a", (r.to_dict(), cells)
            else:
                assert diff == fmt(r["ours"] - r["paper"]), (r.to_dict(), cells)
            checked += 1
        assert checked == 60


def test_quick_mode_is_flagged_beside_every_table_block(out):
    report = (out / "report.md").read_text()
    assert "later digits" not in report
    assert "**Quick mode** (Ts = 0.01 s" in report
    assert "Af, the settling times ts and the times at which unstable runs diverge" in report
    assert "is the one to compare with the paper" in report
    for table in (3, 4):
        for md in (report, (out / "tables" / f"table{table}.md").read_text()):
            blocks = pd.read_csv(out / "tables" / f"table{table}.csv")["block"].unique()
            tables = _md_tables(md)
            for b in blocks:
                notes = tables[b][2]
                assert sum("QUICK MODE (Ts = 0.01 s" in n for n in notes) == 1, (b, notes)
                assert any("Af, ts and the divergence times" in n for n in notes), (b, notes)


def test_pid_block_has_one_footnote_naming_its_rows(out):
    _, rows, notes = _md_tables((out / "report.md").read_text())["PID (59) as printed"]
    status = {r["id"]: r for r in _summary(out)}
    assert status["pid-none"]["status"] == "diverged", status["pid-none"]
    na = [n for n in notes if n.startswith("n/a")]
    assert len(na) == 1, notes
    t_fail = float(status["pid-none"]["t_fail"])
    assert f"run pid-none diverged at t = {t_fail:.2f} s (rows Mp, ts, ess" in na[0], na[0]
    assert all(c == "n/a" for c in rows["Mp"][1::3]), rows["Mp"]


def test_settling_paragraph_uses_ours_minus_paper(out):
    report = (out / "report.md").read_text()
    df = pd.read_csv(out / "tables" / "table3.csv")
    cf = pd.read_csv(out / "tables" / "closed_form.csv")
    gaps = []
    for _, r in cf.iterrows():
        row = df[
            (df["block"] == f"FO = {r['alpha']:g}")
            & (df["metric"] == "ts")
            & (df["output"] == r["output"])
        ].iloc[0]
        gaps.append(row["ours"] - row["paper"])
    assert "paper - ours" not in report
    assert (
        f"Ours differ from the paper's values by {fmt(min(gaps))} to {fmt(max(gaps))} s "
        "(diff = ours - paper" in report
    )


def test_markdown_tables_and_report_quote_the_computed_numbers(out):
    df = pd.read_csv(out / "tables" / "table3.csv")
    report = (out / "report.md").read_text()
    cf = pd.read_csv(out / "tables" / "closed_form.csv")
    assert len(cf) == 6
    for _, r in cf.iterrows():
        # each sentence quotes our ess (from Table 3) and the closed-form prediction
        ess = df[
            (df["block"] == f"FO = {r['alpha']:g}")
            & (df["metric"] == "ess")
            & (df["output"] == r["output"])
        ]["ours"].iloc[0]
        assert f"our ess is {fmt(ess)}" in report
        assert f"prediction is {fmt(r['ess_pred'])}" in report
    status = {r["id"]: r for r in _summary(out)}
    oc = status["pid-none"]
    # The printed PID (59) diverges with the Table 2 gains (spec section 5); the report says so.
    assert oc["status"] == "diverged", oc
    assert f"diverges at t = {float(oc['t_fail']):.2f} s" in report


def test_html_report_is_self_contained(out):
    html = (out / "report.html").read_text()
    n_png = len(list((out / "figures").glob("*.png")))
    assert html.count("data:image/png;base64,") == n_png >= len(FIGURES)
    assert 'src="figures/' not in html and "<table>" in html


def test_saved_scenarios_reload(out):
    for rid in ("nfoc-a0.9-wf", "sens-case1", "lit-eq43"):
        d = out / "runs" / rid
        from_toml = load_scenario(d / "scenario.toml")
        res = _load(out, rid)
        assert from_toml.Ts == R.QUICK_TS
        assert from_toml.to_dict()["controller"] == res.scenario["controller"]
        assert isinstance(from_toml, Scenario) and from_toml.name == rid


def test_rerun_resumes_the_complete_runs_and_refuses_other_settings(out, tmp_path, capsys):
    out = shutil.copytree(out, tmp_path / "results")  # a copy: the shared folder stays as it is
    runs = sorted((out / "runs").iterdir())
    assert len(runs) == len(R.build_plan()) and all((d / "outcome.json").is_file() for d in runs)
    stamps = {d.name: (d / "result.json").stat().st_mtime_ns for d in runs}
    capsys.readouterr()
    assert main(["reproduce", "--quick", "--out", str(out), "--no-progress"]) == 0
    assert f"{len(runs)} resumed" in capsys.readouterr().out
    # not one run was redone: every run folder is the one written by the first reproduction
    assert {d.name: (d / "result.json").stat().st_mtime_ns for d in runs} == stamps
    assert main(["reproduce", "--ts", "0.005", "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "other settings" in err and "Ts: 0.01 -> 0.005" in err and "quick" in err
    assert "--force" in err and "Traceback" not in err


def test_force_only_replaces_reproduction_folders(tmp_path):
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("precious")
    for force in (False, True):
        with pytest.raises(FileExistsError, match="not written by telecrane reproduce") as exc:
            R.prepare_output(other, force=force)
        # --force would not help here, so it is not suggested as the fix
        assert "re-run with --force" not in str(exc.value)
        assert "Choose another --out" in str(exc.value)
    assert (other / "thesis.tex").read_text() == "precious"
    old = tmp_path / "old"
    R.prepare_output(old, force=False)
    (old / "stale.csv").write_text("x")
    R.prepare_output(old, force=True)
    assert not (old / "stale.csv").exists() and (old / R.MARKER).exists()


def test_a_failed_run_does_not_stop_the_others(tmp_path):
    good = R.RunSpec("good", "main", "good", "smc", None, "none")
    bad = R.RunSpec("bad", "main", "bad", "smc", None, "none")
    d_good = R.resolve_scenario(good, 1e-2).to_dict()
    d_good["t_end"] = 0.5
    d_bad = dict(d_good, Ts=-1.0)
    (tmp_path / "runs").mkdir()
    outcomes = _execute(
        [(bad, d_bad), (good, d_good)],
        tmp_path / "runs",
        2,
        "compiled",
        progress=False,
        console=None,
    )
    assert outcomes["bad"].status == "error" and "Ts" in outcomes["bad"].message
    assert outcomes["good"].status == "ok"
    assert SimulationResult.load(tmp_path / "runs" / "good").ok


def test_the_reports_explanations_hold_in_numbers(out):
    # The report explains the sensitivity offsets by the static model mismatch and the
    # fractional ess by the Mittag-Leffler closed form; both must agree with the runs (10 %).
    sens = pd.read_csv(out / "tables" / "sensitivity.csv")
    assert len(sens) == 2
    for _, r in sens.iterrows():
        assert abs(r["pred_change_q"] - r["meas_change_q"]) <= 0.1 * abs(r["meas_change_q"]), r
    cf = pd.read_csv(out / "tables" / "closed_form.csv")
    for _, r in cf[cf["alpha"] < 1].iterrows():
        assert abs(r["ess_meas"] - r["ess_pred"]) <= 0.1 * r["ess_pred"], r.to_dict()
    nominal = R.static_offset_prediction(_load(out, "nfoc-a0.95-wf"))
    assert nominal["dL_q"] == 0.0 and nominal["pred_change_q"] == 0.0
