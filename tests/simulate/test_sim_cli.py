"""`telecrane simulate`: files, columns, resolved configuration, clear errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from telecrane.cli import main
from telecrane.results import SimulationResult
from telecrane.scenario import Scenario

COLUMNS = [
    "t",
    "phi",
    "psi",
    "q",
    "s",
    "theta",
    "phi_dot",
    "psi_dot",
    "q_dot",
    "s_dot",
    "theta_dot",
    "Mh",
    "Fl",
    "Fe",
]


def test_simulate_command_writes_every_file(tmp_path, capsys):
    out = tmp_path / "run"
    argv = [
        "simulate", "--controller", "nfoc", "--alpha", "0.9", "--disturbance", "wind+faults",
        "--t-end", "0.5", "--out", str(out),
    ]  # fmt: skip
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "ok" in printed and "Mp" in printed
    for name in ("timeseries.parquet", "metrics.json", "scenario.json", "result.json"):
        assert (out / name).exists(), name
    assert not (out / "timeseries.csv").exists()  # CSV only with --csv
    frame = pd.read_parquet(out / "timeseries.parquet")
    assert list(frame.columns[: len(COLUMNS)]) == COLUMNS
    assert len(frame) == 501 and frame["t"].iloc[-1] == pytest.approx(0.5)
    assert frame["psi"].iloc[0] == pytest.approx(math.pi / 6, abs=1e-12)  # rad, SI
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "ok"
    assert set(metrics["outputs"]) == {"Mp", "ts", "ess", "IAE"}
    assert "definitions" in metrics and "Mp_psi" in metrics["metrics"]
    scn = Scenario.from_dict(json.loads((out / "scenario.json").read_text()))
    assert scn.controller.alpha == 0.9 and scn.t_end == 0.5 and scn.faults is not None
    res = SimulationResult.load(out)
    np.testing.assert_array_equal(res.x[:, 1], frame["psi"].to_numpy())
    from telecrane.config import load_scenario

    assert load_scenario(out / "scenario.toml") == scn
    # ... and the positional SCENARIO.toml form runs it again
    again = tmp_path / "again"
    assert main(["simulate", str(out / "scenario.toml"), "--out", str(again)]) == 0
    res2 = SimulationResult.load(again)
    np.testing.assert_array_equal(res.x, res2.x)


def test_shipped_scenario_by_name(tmp_path):
    """`telecrane simulate paper --t-end 0.2`: a shipped scenario file, CLI overrides on top."""
    from telecrane import config

    assert "paper" in config.shipped_scenarios()
    out = tmp_path / "paper"
    assert main(["simulate", "paper", "--t-end", "0.2", "--out", str(out)]) == 0
    scn = Scenario.from_dict(json.loads((out / "scenario.json").read_text()))
    assert scn.t_end == 0.2
    assert main(["simulate", "paper", "--alpha", "0.9", "--out", str(tmp_path / "y")]) == 2


def test_refuses_a_non_empty_folder_without_force(tmp_path, capsys):
    out = tmp_path / "busy"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    argv = ["simulate", "--controller", "smc", "--t-end", "0.01", "--out", str(out)]
    assert main(argv) == 2
    assert "--force" in capsys.readouterr().err
    assert main([*argv, "--force"]) == 0
    assert (out / "notes.txt").read_text() == "keep me"
    assert (out / "timeseries.parquet").exists()


def test_refused_continuous_fractional_run_leaves_no_folder(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["simulate", "--mode", "continuous", "--alpha", "0.9", "--out", str(out)]) == 2
    assert "integer-order laws only" in capsys.readouterr().err
    argv = ["simulate", "--mode", "continuous", "--alpha", "1", "--engine", "compiled"]
    assert main([*argv, "--out", str(out)]) == 2
    assert "NumPy engine only" in capsys.readouterr().err
    assert not out.exists()


def test_seed_without_sensor_noise_is_noted(tmp_path, capsys):
    argv = ["simulate", "--controller", "smc", "--t-end", "0.01", "--seed", "7"]
    assert main([*argv, "--out", str(tmp_path / "s")]) == 0
    assert "--seed 7 has no effect" in capsys.readouterr().out


def test_diverged_run_exits_1_and_writes_its_files(tmp_path, capsys):
    out = tmp_path / "pid"
    assert main(["simulate", "--controller", "pid", "--out", str(out)]) == 1
    assert "diverged at t =" in capsys.readouterr().out
    meta = json.loads((out / "metrics.json").read_text())
    assert meta["status"] == "diverged" and meta["t_fail"] > 0


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--controller", "lqr"], "nfoc, nfoc-robust, foc, smc, pid, pid-stabilised"),
        (["--alpha", "1.5"], "0 < alpha <= 1"),
        (["--alpha", "0"], "0 < alpha <= 1"),
        (["--ts", "0"], "--ts"),
        (["--ts=-1e-3"], "--ts"),
        (["--ts", "7e-4"], "multiple of Ts"),
        (["--disturbance", "storm"], "none, wind, wind+faults"),
        (["--engine", "gpu"], "compiled, numpy"),
        (["--controller", "smc", "--alpha", "0.9"], "integer-order"),
    ],
)
def test_bad_options_are_clear_errors(tmp_path, capsys, args, needle):
    assert main(["simulate", *args, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert needle in err, err
    assert not (tmp_path / "x" / "timeseries.parquet").exists()
