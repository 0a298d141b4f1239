"""Sweeps over the real simulator (telecrane.simulation.run_case) on short horizons."""

from __future__ import annotations

import copy
import math

import numpy as np
import pandas as pd
import pytest

from telecrane.errors import ConfigError
from telecrane.sweep import base_configs, build_tasks, load_spec, parse_spec, run_sweep

from .sweep_helpers import comparable

T_END = 0.5  # s: 500 samples at Ts = 1 ms; enough to leave the start and excite every channel


def real_doc(draws: int = 3, disturbance: str = "wind+faults") -> dict:
    return {
        "sweep": {"name": "real", "draws": draws, "seed": 11, "design": "lhs"},
        "base": {"scenario": "paper", "disturbance": disturbance, "set": {"t_end": T_END}},
        "controllers": {
            "nfoc-0.95": {"controller": "nfoc", "alpha": 0.95},
            "smc": {"controller": "smc"},
        },
        "params": {
            "plant.mp": {"dist": "uniform", "low": -0.5, "high": 1.0, "scale": "relative"},
            "plant.bp": {"dist": "uniform", "low": -0.2, "high": 0.2, "scale": "relative"},
            "sensor_noise.std_psi": {"dist": "loguniform", "low": 1e-6, "high": 1e-4},
        },
    }


def test_unknown_scenario_path_lists_the_scenario_paths():
    doc = real_doc()
    doc["params"]["plant.mpp"] = {"dist": "uniform", "low": 0.0, "high": 1.0}
    with pytest.raises(ConfigError) as info:
        base_configs(parse_spec(doc))
    msg = str(info.value)
    assert "'plant.mpp'" in msg and "Did you mean ['plant.mp'" in msg
    for valid in ("plant.kl", "wind.qw", "wind.t_on", "faults.t_on.1", "sensor_noise.std_q"):
        assert valid in msg
    doc = real_doc(disturbance="none")
    doc["params"]["wind.qw"] = {"dist": "uniform", "low": 100.0, "high": 300.0}
    with pytest.raises(ConfigError, match="wind = None"):
        base_configs(parse_spec(doc))


def test_shipped_example_is_valid():
    spec = load_spec("paper_robustness")
    assert spec.draws == 200 and [c.label for c in spec.controllers] == ["nfoc-0.95", "smc"]
    tasks = build_tasks(spec)  # every path exists in the paper scenario and holds a number
    assert len(tasks) == 400
    t = tasks[0].config
    assert t["controller"]["name"] == "nfoc" and t["controller"]["alpha"] == 0.95
    assert tasks[1].config["controller"]["name"] == "smc"
    assert t["nominal"]["mp"] == 300.0 and t["plant"]["mp"] != 300.0  # plant only


@pytest.fixture(scope="module")
def serial_real(tmp_path_factory):
    return run_sweep(
        parse_spec(real_doc()), tmp_path_factory.mktemp("real"), executor="serial", reports=False
    )


def test_real_sweep_matches_the_simulators_own_uncertainty_path(serial_real):
    from telecrane.scenario import SensorNoise, paper_scenario
    from telecrane.simulation import run_case

    df = serial_real.table
    assert (df["status"] == "ok").all(), df[["run_id", "status", "message"]]
    # The draws reach the simulation: the luff IAE differs between draws for each controller.
    for _, sub in df.groupby("controller"):
        assert sub["IAE_psi"].nunique() == len(sub)
    # Independent cross-path: the same run built by paper_scenario(uncertainty=...) (the
    # simulator's ParameterUncertainty) instead of the sweep's dotted-path edits.
    spec = parse_spec(real_doc())
    nominal = {"mp": 300.0, "bp": 120.0}
    for _, row in df.iterrows():
        entry = next(c for c in spec.controllers if c.label == row["controller"])
        kw = {"alpha": entry.alpha} if entry.alpha is not None else {}
        scn = paper_scenario(
            controller=entry.controller,
            disturbance="wind+faults",
            uncertainty={k: row[f"plant.{k}"] / v - 1.0 for k, v in nominal.items()},
            t_end=T_END,
            sensor_noise=SensorNoise(std_psi=row["sensor_noise.std_psi"]),
            **kw,
        )
        direct = run_case(scn.to_dict(), int(row["seed"]))
        worst = max(
            abs(row[m] - direct[m]) / max(abs(direct[m]), 1e-300)
            for m in serial_real.metrics
            if math.isfinite(direct[m]) and direct[m] != 0
        )
        assert worst < 1e-9, f"{row['run_id']}: largest relative difference {worst:.3e}"


def test_real_sweep_on_dask_equals_serial(serial_real, tmp_path):
    distributed = pytest.importorskip("distributed")
    with (
        # dashboard_address ":0": a free port (the scheduler's HTTP server warns, an error
        # here, when the default 8787 is taken by another cluster on the machine)
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        dask = run_sweep(parse_spec(real_doc()), tmp_path, scheduler=client, reports=False)
    pd.testing.assert_frame_equal(comparable(dask.table), comparable(serial_real.table))


@pytest.mark.slow
def test_real_sweep_on_process_pool_equals_serial(serial_real, tmp_path):
    # Two spawned workers each load the compiled kernels (numba cache) once: ~10-30 s.
    pool = run_sweep(parse_spec(real_doc()), tmp_path, executor="process", workers=2, reports=False)
    pd.testing.assert_frame_equal(comparable(pool.table), comparable(serial_real.table))
    assert np.all(pool.table["wall_time"] > 0)


def test_real_divergence_is_recorded_not_dropped(tmp_path):
    # A 5 % softer luffing cylinder makes both controllers lose the boom (measured: the luff
    # passes 90 deg after about 3.5 s, see docs/sweeps.md); the rows stay, with their status.
    doc = real_doc(draws=1)
    doc["base"]["set"] = {"t_end": 6.0}
    doc["params"] = {"plant.kl": {"dist": "choice", "values": [-0.05], "scale": "relative"}}
    doc["controllers"] = {"smc": {"controller": "smc"}}
    res = run_sweep(parse_spec(copy.deepcopy(doc)), tmp_path, executor="serial", reports=False)
    row = res.table.iloc[0]
    assert row["status"] == "diverged", row["message"]
    assert 0 < row["t_fail"] < 6.0 and "diverged at t" in row["message"]
    assert math.isnan(row["IAE_psi"])


def test_docs_examples_run(capsys):
    # docs/sweeps.md quotes code that runs: its TOML specification validates against the paper
    # scenario, and its Python snippet prints the valid paths.
    import re
    import tomllib
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "sweeps.md").read_text()
    blocks = re.findall(r"```(toml|python)\n(.*?)```", text, flags=re.S)
    toml_blocks = [b for kind, b in blocks if kind == "toml"]
    py_blocks = [b for kind, b in blocks if kind == "python"]
    assert toml_blocks and py_blocks
    spec = parse_spec(tomllib.loads(toml_blocks[0]))
    assert [c.label for c in spec.controllers] == ["nfoc-0.95", "smc"]
    tasks = build_tasks(spec)
    assert len(tasks) == 2 * spec.draws
    exec(compile(py_blocks[0], "docs/sweeps.md", "exec"), {})
    assert "plant.mp" in capsys.readouterr().out


def test_metric_list_is_what_run_case_returns(serial_real):
    # Independent path: the metric columns of a real sweep without a metric list (every
    # numeric output of run_case) are exactly the names the spec validation accepts.
    from telecrane.sweep.spec import run_case_metrics

    assert serial_real.metrics == list(run_case_metrics())
