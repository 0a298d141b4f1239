"""Ctrl-C in `telecrane reproduce`: exit 130, one line, only whole run folders, resumable."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from telecrane import reproduce as R
from telecrane.reproduce.io import reusable_runs


@pytest.mark.slow
def test_ctrl_c_exits_130_and_leaves_only_whole_runs(tmp_path):
    out = tmp_path / "r"
    cmd = [sys.executable, "-m", "telecrane", "reproduce", "--quick", "--out", str(out)]
    proc = subprocess.Popen(
        [*cmd, "--no-progress", "--workers", "2"],
        start_new_session=True,  # SIGINT to the group, as a terminal's Ctrl-C does
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    runs = out / "runs"

    def visible():
        return [d for d in runs.iterdir() if not d.name.startswith(".")] if runs.is_dir() else []

    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and proc.poll() is None and len(visible()) < 2:
        time.sleep(0.05)
    assert proc.poll() is None, "the reproduction ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)
    try:
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    with proc.stderr:  # closed here (an unclosed pipe is a ResourceWarning, an error)
        err = proc.stderr.read().decode()
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert proc.returncode == 130, err
    assert len(lines) == 1 and "interrupted" in lines[0] and "resume" in lines[0], err
    assert "Traceback" not in err
    done = visible()
    assert 2 <= len(done) < len(R.build_plan())
    for d in done:  # every run folder there is whole (committed atomically)
        assert (d / "result.json").is_file() and (d / "outcome.json").is_file(), d
    assert not (out / "report.md").exists()
    # a re-run resumes exactly these runs
    jobs = [(s, R.resolve_scenario(s, R.QUICK_TS).to_dict()) for s in R.build_plan()]
    assert set(reusable_runs(runs, jobs)) == {d.name for d in done}


def test_resume_reuses_only_whole_runs_of_the_same_scenario(tmp_path):
    import json
    from types import SimpleNamespace

    from telecrane.reproduce.io import settings_changes

    runs = tmp_path / "runs"
    for rid, scn in (("same", {"Ts": 0.01}), ("other", {"Ts": 0.02}), ("partial", None)):
        d = runs / rid
        d.mkdir(parents=True)
        if scn is not None:
            (d / "scenario.json").write_text(json.dumps(scn))
            (d / "outcome.json").write_text(json.dumps({"id": rid, "status": "ok"}))
    (runs / ".same.partial-x").mkdir()  # a staging folder left by kill -9
    jobs = [(SimpleNamespace(id=r), {"Ts": 0.01}) for r in ("same", "other", "partial", "new")]
    assert set(reusable_runs(runs, jobs)) == {"same"}
    assert sorted(p.name for p in runs.iterdir()) == ["same"]  # the rest will be redone
    old = {"quick": True, "Ts": 0.01, "engine": "compiled", "runs": [{"id": "a"}]}
    assert settings_changes(old, dict(old)) == []
    new = {**old, "Ts": 0.005, "runs": [{"id": "b"}]}
    assert settings_changes(old, new) == [
        "Ts: 0.01 -> 0.005",
        "runs: 1 removed ['a'], 1 added ['b']",
    ]
