"""SimulationResult: labels, validation and an exact save/load round trip (CSV and Parquet)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from telecrane.results import TIMESERIES_COLUMNS, ResultFileError, SimulationResult


def _random_result(rng, n=257, status="ok") -> SimulationResult:
    return SimulationResult(
        t=np.arange(n) * 1e-3,
        x=rng.standard_normal((n, 10)),
        u=rng.standard_normal((n, 3)) * 1e5,
        ref=rng.standard_normal(5),
        e=rng.standard_normal((n, 3)),
        Lhat=rng.standard_normal((n, 3)) * 1e-4,
        status=status,
        message="diverged at t = 0.256 s: theta = 2 rad" if status != "ok" else "ok",
        t_fail=0.256 if status != "ok" else float("nan"),
        scenario={"name": "test", "Ts": 1e-3, "x0": None},
        engine="numpy",
        mode="sampled",
        wall_time=0.5,
    )


@pytest.mark.parametrize("formats", [("parquet",), ("csv",), ("parquet", "csv")])
def test_save_load_round_trip_is_exact(tmp_path, formats):
    rng = np.random.default_rng(1)
    res = _random_result(rng, status="diverged")
    res.save(tmp_path, formats=formats)
    assert (tmp_path / "timeseries.parquet").exists() == ("parquet" in formats)
    assert (tmp_path / "timeseries.csv").exists() == ("csv" in formats)
    if "csv" in formats:
        header = (tmp_path / "timeseries.csv").read_text().splitlines()[0].split(",")
        assert header == list(TIMESERIES_COLUMNS)
    back = SimulationResult.load(tmp_path)
    for name in ("t", "x", "u", "ref", "e", "Lhat"):
        a, b = getattr(res, name), getattr(back, name)
        assert np.array_equal(a, b), (name, np.max(np.abs(a - b)))
    assert back.status == "diverged"
    assert back.t_fail == 0.256
    assert back.message == res.message
    assert back.scenario == res.scenario
    assert back.engine == "numpy" and back.mode == "sampled"
    meta = json.loads((tmp_path / "result.json").read_text())
    assert meta["units"]["psi"] == "rad" and meta["units"]["Fl"] == "N"


def test_csv_only_load_is_exact(tmp_path):
    """A person's CSV alone (formats=("csv",)) reloads bit for bit (17 digits)."""
    res = _random_result(np.random.default_rng(2))
    res.save(tmp_path, formats=("csv",))
    assert not (tmp_path / "timeseries.parquet").exists()
    back = SimulationResult.load(tmp_path)
    assert np.array_equal(res.x, back.x), np.max(np.abs(res.x - back.x))
    assert np.isnan(back.t_fail)


def test_labels_and_bad_shapes():
    res = _random_result(np.random.default_rng(3), n=5)
    assert res.names[1] == "psi" and res.units["psi_dot"] == "rad/s"
    np.testing.assert_array_equal(res.output("s"), res.x[:, 3])
    with pytest.raises(KeyError, match="valid names"):
        res.output("alpha")
    frame = res.to_frame()
    assert frame.index.name == "t" and np.array_equal(frame.index.to_numpy(), res.t)
    assert list(frame.columns) == list(TIMESERIES_COLUMNS[1:])
    assert list(frame.reset_index().columns) == list(TIMESERIES_COLUMNS)
    with pytest.raises(ValueError, match=r"expected shape \(5, 10\)"):
        SimulationResult(t=res.t, x=res.x[:, :9], u=res.u, ref=res.ref, e=res.e, Lhat=res.Lhat)
    with pytest.raises(ValueError, match="status"):
        SimulationResult(
            t=res.t, x=res.x, u=res.u, ref=res.ref, e=res.e, Lhat=res.Lhat, status="maybe"
        )


def test_load_missing_folder_and_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        SimulationResult.load(tmp_path / "nope")
    with pytest.raises(ResultFileError, match=r"result\.json: missing"):
        SimulationResult.load(tmp_path)
