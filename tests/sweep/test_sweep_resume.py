"""Interruption and resumption: nothing lost, nothing duplicated, changed specs refused."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pandas as pd
import pytest

from telecrane.errors import ConfigError
from telecrane.sweep import SpecMismatchError, SweepStore, parse_spec, run_sweep

from . import sweep_standin
from .sweep_helpers import comparable, standin_doc, standin_spec, to_toml

#: The repository root: the command-line subprocesses import the stand-in runner from there.
ROOT = Path(__file__).resolve().parents[2]


class _Stop(KeyboardInterrupt):
    pass


def test_injected_interruption_then_resume(tmp_path):
    spec = standin_spec(12)
    seen = []

    def interrupt_after_seven(rec):
        seen.append(rec["run_id"])
        if len(seen) == 7:
            raise _Stop

    with pytest.raises(_Stop):
        run_sweep(
            spec, tmp_path / "sw", executor="serial", reports=False, on_record=interrupt_after_seven
        )
    parts = sorted(p.stem for p in (tmp_path / "sw" / "parts").glob("*.json"))
    assert parts == sorted(seen), "every record handed out must be on disk"
    resumed_ids = []
    res = run_sweep(
        spec,
        tmp_path / "sw",
        executor="serial",
        on_record=lambda r: resumed_ids.append(r["run_id"]),
    )
    assert (res.n_skipped, res.n_run, res.n_total) == (7, 17, 24)
    assert not set(resumed_ids) & set(seen), "completed runs were executed again"
    assert not res.table.duplicated(["draw", "controller"]).any()
    fresh = run_sweep(spec, tmp_path / "fresh", executor="serial", reports=False)
    pd.testing.assert_frame_equal(comparable(res.table), comparable(fresh.table))
    again = run_sweep(spec, tmp_path / "sw", executor="serial", reports=False)
    assert (again.n_skipped, again.n_run) == (24, 0)


def test_sigkill_halfway_then_rerun_completes(tmp_path):
    # A real process pool killed with SIGKILL while runs are in flight, then the same sweep
    # re-run: the final table has every run exactly once and equals an uninterrupted sweep.
    doc = standin_doc(16)
    doc["base"]["config"]["sleep"] = 0.05
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(to_toml(doc))
    assert tomllib.loads(spec_path.read_text()) == doc
    out = tmp_path / "sw"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
        "STANDIN_LOG": str(tmp_path / "first.log"),
    }
    cmd = [sys.executable, "-m", "telecrane", "sweep", str(spec_path), "--allow-runner"]
    cmd += ["--out", str(out)]
    proc = subprocess.Popen(
        [*cmd, "--workers", "2", "--quiet"],
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline:
            n = len(list((out / "parts").glob("*.json"))) if (out / "parts").exists() else 0
            if n >= 6 or proc.poll() is not None:
                break
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the whole session we started: CLI and workers
        proc.wait(timeout=30)
    with proc.stderr:  # closed here (an unclosed pipe is a ResourceWarning, an error)
        err = proc.stderr.read().decode()
    assert proc.returncode == -signal.SIGKILL, err
    before = {p.name: p.read_bytes() for p in (out / "parts").glob("*.json")}
    assert 6 <= len(before) < 32, f"expected a partial sweep, found {len(before)} part files"
    for data in before.values():  # atomic writes: every part file parses
        json.loads(data)
    assert not (out / "results.parquet").exists()

    first = (tmp_path / "first.log").read_text().splitlines()
    assert len(first) >= len(before)  # every stored run was executed by the killed sweep

    log = tmp_path / "second.log"
    os.environ["STANDIN_LOG"] = str(log)
    try:
        res = run_sweep(parse_spec(doc), out, executor="serial", reports=False)
    finally:
        del os.environ["STANDIN_LOG"]
    assert res.n_skipped == len(before) and res.n_run == 32 - len(before)
    # The stand-in logs every executed run: exactly the missing ones ran again.
    assert len(log.read_text().splitlines()) == res.n_run
    for name, data in before.items():  # stored runs were not rewritten
        assert (out / "parts" / name).read_bytes() == data
    assert len(res.table) == 32 and not res.table.duplicated(["draw", "controller"]).any()
    doc["base"]["config"]["sleep"] = 0.0  # same runs without the delay (sleep is no input)
    fresh = run_sweep(parse_spec(doc), tmp_path / "fresh", executor="serial", reports=False)
    pd.testing.assert_frame_equal(comparable(res.table), comparable(fresh.table))


def test_changed_spec_is_refused_and_force_starts_over(tmp_path):
    out = tmp_path / "sw"
    run_sweep(standin_spec(3), out, executor="serial", reports=False)
    with pytest.raises(SpecMismatchError, match="different specification"):
        run_sweep(standin_spec(4), out, executor="serial", reports=False)
    res = run_sweep(standin_spec(4), out, executor="serial", reports=False, force=True)
    assert (res.n_skipped, res.n_run) == (0, 8)
    assert len(list((out / "parts").glob("*.json"))) == 8


def test_changed_base_scenario_is_refused(tmp_path):
    # The folder is bound to the resolved base configurations too: if the package's scenario
    # defaults change between an interrupted run and its resumption, the results never mix.
    spec = standin_spec(2)
    SweepStore(tmp_path, spec, bases={"a": {"x": 1.0}})
    SweepStore(tmp_path, spec, bases={"a": {"x": 1.0}})  # same: reopens
    with pytest.raises(SpecMismatchError, match="base scenario"):
        SweepStore(tmp_path, spec, bases={"a": {"x": 1.5}})


def test_foreign_folder_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match="holds no sweep"):
        run_sweep(standin_spec(2), tmp_path, executor="serial")
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_cli_errors_and_summary(tmp_path, capsys):
    from telecrane.cli import main

    doc = standin_doc(3)
    doc["params"]["plant.mp"]["dist"] = "beta"
    bad = tmp_path / "bad.toml"
    bad.write_text(to_toml(doc))
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "unknown distribution 'beta'" in err and "loguniform" in err
    good = tmp_path / "good.toml"
    good.write_text(to_toml(standin_doc(3)))
    assert main(["sweep", str(good), "--out", str(tmp_path / "o"), "--serial", "--no-reports"]) == 0
    out = capsys.readouterr().out
    assert "6 runs executed" in out and "controller" in out
    assert main(["sweep", str(good), "--out", str(tmp_path / "o"), "--draws", "0"]) == 2
    assert "--draws" in capsys.readouterr().err
    assert main(["sweep", str(good), "--out", str(tmp_path / "o"), "--draws", "4"]) == 2
    assert "different specification" in capsys.readouterr().err
    assert sweep_standin.BASE["sleep"] == 0.0


def test_dask_missing_gives_an_install_hint(tmp_path, monkeypatch, capsys):
    from telecrane.cli import main

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(ImportError, match=r"pip install 'telecrane\[dask\]'"):
        run_sweep(standin_spec(2), tmp_path / "a", scheduler="tcp://127.0.0.1:1")
    good = tmp_path / "good.toml"
    good.write_text(to_toml(standin_doc(2)))
    args = ["sweep", str(good), "--out", str(tmp_path / "b"), "--scheduler", "tcp://x:1"]
    assert main(args) == 2
    assert "telecrane[dask]" in capsys.readouterr().err


def test_unreachable_scheduler_is_a_clear_error(tmp_path):
    pytest.importorskip("distributed")
    import dask

    with (
        dask.config.set({"distributed.comm.timeouts.connect": "1s"}),
        pytest.raises(ConfigError, match="cannot connect to a Dask scheduler"),
    ):
        run_sweep(standin_spec(2), tmp_path, scheduler="tcp://127.0.0.1:9", reports=False)


def test_ctrl_c_stops_cleanly_and_resumes(tmp_path):
    # SIGINT to the whole process group (what Ctrl-C in a terminal does): the parent stores what
    # finished, stops its workers, prints one line (no worker tracebacks) and exits with 130.
    doc = standin_doc(20)
    doc["base"]["config"]["sleep"] = 0.05
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text(to_toml(doc))
    out = tmp_path / "sw"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    cmd = [sys.executable, "-m", "telecrane", "sweep", str(spec_path), "--allow-runner"]
    cmd += ["--out", str(out)]
    proc = subprocess.Popen(
        [*cmd, "--workers", "2", "--quiet"],
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "parts").exists() and len(list((out / "parts").glob("*.json"))) >= 4:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    with proc.stderr:  # closed here (an unclosed pipe is a ResourceWarning, an error)
        err = proc.stderr.read().decode()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err, err
    n_before = len(list((out / "parts").glob("*.json")))
    assert n_before < 40
    res = run_sweep(parse_spec(doc), out, executor="serial", reports=False)
    assert (res.n_skipped, res.n_run) == (n_before, 40 - n_before)
    assert not res.table.duplicated(["draw", "controller"]).any() and len(res.table) == 40


@pytest.mark.parametrize(
    ("extra", "needles"),
    [
        (["--serial", "--workers", "2"], ["--serial", "--workers", "ignored"]),
        (["--serial", "--scheduler", "tcp://x:1"], ["--serial", "--scheduler"]),
        (["--serial", "--chunk-size", "3"], ["--serial", "--chunk-size"]),
        (["--scheduler", "tcp://x:1", "--workers", "2"], ["--workers", "--scheduler"]),
    ],
)
def test_cli_contradictory_executor_options_are_errors(tmp_path, capsys, extra, needles):
    from telecrane.cli import main

    good = tmp_path / "good.toml"
    good.write_text(to_toml(standin_doc(2)))
    out = tmp_path / "o"
    assert main(["sweep", str(good), "--out", str(out), "--quiet", *extra]) == 2
    err = capsys.readouterr().err
    for n in needles:
        assert n in err, f"{n!r} missing from: {err}"
    assert not out.exists(), "nothing may be written before the options are checked"
