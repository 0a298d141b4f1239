"""Result folders: units in the files, completeness checks on load, atomic saves, provenance,
xarray/NetCDF and the reprs."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from telecrane import _result_io as rio
from telecrane.provenance import PACKAGES, provenance
from telecrane.results import (
    COLUMN_DESCRIPTIONS,
    FORMATS,
    TIMESERIES_COLUMNS,
    ResultFileError,
    SimulationResult,
)


def _result(n=301, status="ok", seed=0) -> SimulationResult:
    rng = np.random.default_rng(seed)
    return SimulationResult(
        t=np.arange(n) * 1e-3,
        x=rng.standard_normal((n, 10)),
        u=rng.standard_normal((n, 3)) * 1e5,
        ref=rng.standard_normal(5),
        e=rng.standard_normal((n, 3)),
        Lhat=rng.standard_normal((n, 3)),
        status=status,
        message="reached t_end = 0.3 s",
        scenario={"name": "unit", "Ts": 1e-3, "t_end": 0.3, "controller": {"name": "smc"}},
        engine="numpy",
        mode="sampled",
        wall_time=0.25,
    )


def _same(a: SimulationResult, b: SimulationResult) -> None:
    for name in ("t", "x", "u", "ref", "e", "Lhat"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.array_equal(x, y), (name, np.max(np.abs(x - y)))


# ----------------------------------------------------------------------------- units
def test_parquet_carries_units_and_descriptions_and_load_reads_them(tmp_path):
    import pyarrow.parquet as pq

    res = _result()
    res.save(tmp_path)
    schema = pq.read_schema(tmp_path / "timeseries.parquet")
    assert schema.names == list(TIMESERIES_COLUMNS)
    assert schema.field("psi").metadata[b"unit"] == b"rad"
    assert schema.field("Fl").metadata[b"unit"] == b"N"
    assert schema.field("s").metadata[b"description"].decode() == COLUMN_DESCRIPTIONS["s"]
    meta = json.loads(schema.metadata[b"telecrane"])
    assert meta["units"] == dict(SimulationResult.units)
    assert (
        pq.ParquetFile(tmp_path / "timeseries.parquet").metadata.row_group(0).column(1).compression
        == "ZSTD"
    )
    _same(res, SimulationResult.load(tmp_path))
    frame = SimulationResult.load(tmp_path).to_frame()
    assert frame.index.name == "t" and frame.attrs["units"]["theta_dot"] == "rad/s"


def test_load_refuses_parquet_whose_units_differ(tmp_path):
    res = _result()
    res.save(tmp_path)
    cols = {c: v for c, v in zip(TIMESERIES_COLUMNS, [res.t, *res.to_frame().to_numpy().T])}
    units = dict(res.units, psi="deg")
    rio.write_parquet(tmp_path / "timeseries.parquet", cols, units, COLUMN_DESCRIPTIONS)
    meta = json.loads((tmp_path / "result.json").read_text())
    meta["files"]["timeseries.parquet"] = rio.file_record(tmp_path / "timeseries.parquet")
    (tmp_path / "result.json").write_text(json.dumps(meta))
    with pytest.raises(ResultFileError, match=r"timeseries\.parquet: the units"):
        SimulationResult.load(tmp_path)


# ----------------------------------------------------------------------------- completeness
@pytest.mark.parametrize("fmt", ["parquet", "csv"])
def test_a_truncated_time_series_is_refused_naming_the_file(tmp_path, fmt):
    _result().save(tmp_path, formats=(fmt,))
    path = tmp_path / FORMATS[fmt]
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])
    with pytest.raises(ResultFileError, match=rf"{FORMATS[fmt]}: \d+ bytes, but result\.json"):
        SimulationResult.load(tmp_path)


def test_a_header_only_csv_is_refused(tmp_path):
    _result().save(tmp_path, formats=("csv",))
    path = tmp_path / "timeseries.csv"
    path.write_text(path.read_text().splitlines()[0] + "\n")
    with pytest.raises(ResultFileError, match=r"timeseries\.csv"):
        SimulationResult.load(tmp_path)


def test_a_changed_byte_is_refused_by_the_checksum(tmp_path):
    _result().save(tmp_path, formats=("csv",))
    path = tmp_path / "timeseries.csv"
    text = path.read_text()
    i = text.index("\n") + 5  # a digit of the first data row: same size, other number
    digit = text[i]
    assert digit.isdigit(), digit
    path.write_text(text[:i] + str((int(digit) + 1) % 10) + text[i + 1 :])
    assert path.stat().st_size == len(text)
    with pytest.raises(ResultFileError, match=r"timeseries\.csv: its SHA-256 does not match"):
        SimulationResult.load(tmp_path)


def test_the_scenario_file_is_checked_too(tmp_path):
    _result().save(tmp_path)
    (tmp_path / "scenario.json").unlink()
    with pytest.raises(ResultFileError, match=r"scenario\.json: missing"):
        SimulationResult.load(tmp_path)


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda m: m.pop("files"), "no 'files' table"),
        (lambda m: m.update(format="telecrane-result/1"), "expected format"),
        (lambda m: m.update(n_samples=501), "301 samples, but result.json records 501"),
        (lambda m: m.update(status="maybe"), "malformed"),
    ],
)
def test_a_doctored_or_old_result_json_is_refused(tmp_path, edit, needle):
    _result().save(tmp_path)
    meta = json.loads((tmp_path / "result.json").read_text())
    edit(meta)
    (tmp_path / "result.json").write_text(json.dumps(meta))
    with pytest.raises(ResultFileError, match=needle):
        SimulationResult.load(tmp_path)


def test_without_result_json_nothing_loads(tmp_path):
    _result().save(tmp_path)
    (tmp_path / "result.json").unlink()
    with pytest.raises(ResultFileError, match=r"result\.json: missing, so .* is not a complete"):
        SimulationResult.load(tmp_path)
    (tmp_path / "result.json").write_text("{ not json")
    with pytest.raises(ResultFileError, match="not valid JSON"):
        SimulationResult.load(tmp_path)


# ----------------------------------------------------------------------------- atomic saves
def _boom(*args, **kwargs):
    raise KeyboardInterrupt  # as Ctrl-C in the middle of writing the time series


def test_a_crash_while_saving_a_new_folder_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(rio, "write_parquet", _boom)
    with pytest.raises(KeyboardInterrupt):
        _result().save(tmp_path / "run")
    assert list(tmp_path.iterdir()) == []  # neither the folder nor a temporary one


def test_a_crash_while_overwriting_keeps_the_old_result(tmp_path, monkeypatch):
    old = _result(seed=1)
    old.save(tmp_path / "run", formats=("parquet", "csv"))
    (tmp_path / "run" / "notes.txt").write_text("mine")
    before = {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir()}
    monkeypatch.setattr(rio, "write_parquet", _boom)
    with pytest.raises(KeyboardInterrupt):
        _result(seed=2).save(tmp_path / "run")
    assert {p.name: p.read_bytes() for p in (tmp_path / "run").iterdir()} == before
    assert [p.name for p in tmp_path.iterdir()] == ["run"]
    _same(old, SimulationResult.load(tmp_path / "run"))


def test_overwriting_replaces_the_result_and_keeps_other_files(tmp_path):
    _result(seed=1).save(tmp_path, formats=("parquet", "csv"))
    (tmp_path / "notes.txt").write_text("mine")
    new = _result(seed=2, n=11)
    new.save(tmp_path)  # parquet only: the earlier CSV is removed, not left stale
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "notes.txt",
        "result.json",
        "scenario.json",
        "timeseries.parquet",
    ]
    _same(new, SimulationResult.load(tmp_path))


@pytest.mark.parametrize("umask", [0o022, 0o002])
def test_file_modes_follow_the_umask(tmp_path, umask):
    old = os.umask(umask)
    try:
        _result().save(tmp_path / "run", formats=("parquet", "csv"))
    finally:
        os.umask(old)
    assert (tmp_path / "run").stat().st_mode & 0o777 == 0o777 & ~umask
    for p in (tmp_path / "run").iterdir():
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask, p


def test_bad_formats_are_refused():
    with pytest.raises(ValueError, match="holding 'parquet' or 'csv'"):
        _result().save("unused", formats=("netcdf",))
    with pytest.raises(ValueError, match="subset of"):
        _result().save("unused", formats=("hdf5",))


# ----------------------------------------------------------------------------- provenance
def test_provenance_fields(tmp_path):
    p = provenance(["telecrane", "simulate", "--out", "a b"])
    assert p["command"] == "telecrane simulate --out 'a b'"
    assert set(p["packages"]) == set(PACKAGES) and p["packages"]["numpy"] == np.__version__
    for key in ("telecrane", "python", "platform", "machine", "time_utc", "git_commit"):
        assert key in p, key
    assert p["time_utc"].endswith("Z")
    _result().save(tmp_path, command="my-script --x 1")
    meta = json.loads((tmp_path / "result.json").read_text())
    assert meta["provenance"]["command"] == "my-script --x 1"
    assert meta["provenance"]["packages"]["pyarrow"] is not None
    assert meta["n_samples"] == 301
    assert set(meta["files"]) == {"timeseries.parquet", "scenario.json"}


def test_extra_files_are_committed_and_checked(tmp_path):
    _result().save(
        tmp_path,
        extra_files={
            "metrics.json": "{}",
            "b.bin": b"\x00\x01",
            "c.txt": lambda p: p.write_text("c"),
        },
    )
    meta = json.loads((tmp_path / "result.json").read_text())
    assert {"metrics.json", "b.bin", "c.txt"} <= set(meta["files"])
    (tmp_path / "c.txt").write_text("d")
    with pytest.raises(ResultFileError, match=r"c\.txt: its SHA-256"):
        SimulationResult.load(tmp_path)
    with pytest.raises(ValueError, match="not allowed"):
        _result().save(tmp_path, extra_files={"result.json": "{}"})


# ----------------------------------------------------------------------------- xarray, NetCDF
def test_to_xarray_labels_time_units_and_scenario():
    xr = pytest.importorskip("xarray", reason="xarray is the optional 'netcdf' extra")
    res = _result()
    ds = res.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["psi"].dims == ("time",) and np.array_equal(ds["time"].values, res.t)
    assert ds["time"].attrs["units"] == "s" and ds["time"].attrs["standard_name"] == "time"
    assert ds["psi"].attrs == {"units": "rad", "long_name": COLUMN_DESCRIPTIONS["psi"]}
    assert ds["Mh"].attrs["units"] == "N m"
    assert np.array_equal(ds["theta_dot"].values, res.x[:, 9])
    assert json.loads(ds.attrs["scenario"]) == res.scenario
    assert ds.attrs["status"] == "ok" and ds.attrs["Conventions"].startswith("CF")


def test_netcdf_round_trip(tmp_path):
    xr = pytest.importorskip("xarray", reason="xarray is the optional 'netcdf' extra")
    res = _result(status="diverged")
    res.save(tmp_path, formats=("parquet", "netcdf"))
    with xr.open_dataset(tmp_path / "timeseries.nc", engine="scipy") as ds:
        back = SimulationResult.from_xarray(ds.load())
        assert ds["q_dot"].attrs["units"] == "m/s"
    _same(res, back)
    assert back.status == "diverged" and back.scenario == res.scenario and back.mode == "sampled"
    SimulationResult.load(tmp_path)  # the .nc is checksummed with the rest


def test_without_xarray_the_hint_names_the_extra(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match=r"telecrane\[netcdf\]"):
        _result().to_xarray()


# ----------------------------------------------------------------------------- reprs
def test_reprs():
    res = _result(n=3)
    assert repr(res) == "<SimulationResult 'unit' ok, n=3, t=[0, 0.002] s>"
    html = res._repr_html_()
    assert ">ok</span>" in html and "reached t_end" in html and "<summary>scenario" in html
    assert "<td>smc</td>" in html


def test_html_repr_of_a_real_run_shows_metrics_with_units():
    from telecrane.scenario import paper_scenario
    from telecrane.simulation import simulate

    res = simulate(paper_scenario("smc", t_end=2.0, Ts=1e-2), engine="numpy")
    html = res._repr_html_()
    assert "<th>Mp</th>" in html and "<th>IAE</th>" in html
    assert " deg</td>" in html and " m</td>" in html and "<th>theta</th>" in html
    assert "Ts</th><td>0.01 s" in html
    assert len(html) < 5000  # a small table, not the 2,000-character scenario dump


def test_cli_netcdf_option(tmp_path, capsys, monkeypatch):
    import sys

    from telecrane.cli import main

    argv = ["simulate", "--controller", "smc", "--t-end", "0.05", "--engine", "numpy", "--netcdf"]
    if pytest.importorskip("xarray", reason="xarray is the optional 'netcdf' extra"):
        assert main([*argv, "--out", str(tmp_path / "nc")]) == 0
        assert (tmp_path / "nc" / "timeseries.nc").is_file()
        SimulationResult.load(tmp_path / "nc")
    monkeypatch.setitem(sys.modules, "xarray", None)
    assert main([*argv, "--out", str(tmp_path / "no")]) == 2
    assert "telecrane[netcdf]" in capsys.readouterr().err
    assert not (tmp_path / "no").exists()


def test_sweep_json_records_the_provenance(tmp_path):
    from telecrane.sweep.store import SweepStore

    from .sweep.sweep_helpers import standin_spec

    SweepStore(tmp_path, standin_spec(draws=2), bases={"a": {"x": 1.0}})
    meta = json.loads((tmp_path / "sweep.json").read_text())
    assert meta["provenance"]["telecrane"] and meta["provenance"]["packages"]["numpy"]
    assert meta["provenance"]["time_utc"].endswith("Z")
