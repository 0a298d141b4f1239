"""Every script in examples/ runs headless and exits 0 (conventions: examples run in CI)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


def test_there_are_examples():
    assert EXAMPLES, "examples/ holds no script"


#: Arguments that keep an example short in the test (the defaults are the real study).
SHORT_ARGS = {"train_policy.py": ["--timesteps", "256", "--episodes", "1", "--t-end", "2"]}


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs_headless(script, tmp_path):
    if script.name == "train_policy.py":
        pytest.importorskip("stable_baselines3", reason="the RL example needs the [rl] extra")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run(
        [sys.executable, str(script), *SHORT_ARGS.get(script.name, [])],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, f"{script.name} failed:\n{out.stdout[-2000:]}\n{out.stderr[-4000:]}"
    assert out.stdout.strip(), f"{script.name} printed nothing"
