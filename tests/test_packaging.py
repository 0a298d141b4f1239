"""Packaging: licence, citation, shipped names in --help, shell completion, Wilson interval."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import telecrane
from telecrane.cli import build_parser, main
from telecrane.commands.completion import bash_script, option_words
from telecrane.scenarios import shipped
from telecrane.sweep import analysis

ROOT = Path(__file__).resolve().parents[1]


def test_license_is_the_mit_text_named_in_pyproject():
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "Copyright (c) 2026 telecrane developers" in text
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"] == {"text": "MIT"}


def test_citation_cites_the_paper_and_this_version():
    cff = (ROOT / "CITATION.cff").read_text()
    assert re.search(r"^cff-version: 1\.2\.0$", cff, re.M)
    assert re.search(rf"^version: {re.escape(telecrane.__version__)}$", cff, re.M)
    for field in (
        "doi: 10.1016/j.apm.2022.04.006",
        "journal: Applied Mathematical Modelling",
        "volume: 108",
        "start: 807",
        "end: 824",
        "year: 2022",
        "family-names: Tuan",
        "family-names: Duong",
    ):
        assert field in cff, field


@pytest.mark.parametrize(
    ("command", "kind"), [("simulate", ""), ("sweep", "sweeps"), ("tune", "tuning")]
)
def test_help_lists_the_shipped_names(command, kind, capsys):
    names = shipped(kind)
    assert names, kind
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    out = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    for name in names:
        assert name in out, (command, name)


def _complete(script: str, words: list[str]) -> list[str]:
    line = " ".join(words)
    prog = (
        f"{script}\nCOMP_WORDS=({line}); COMP_CWORD={len(words) - 1}; _telecrane; "
        'printf "%s\\n" "${COMPREPLY[@]}"'
    )
    out = subprocess.run(["bash", "-c", prog], capture_output=True, text=True, check=True)
    return out.stdout.split()


@pytest.mark.skipif(shutil.which("bash") is None, reason="bash is not installed")
def test_bash_completion_completes_commands_options_and_shipped_names(tmp_path):
    script = bash_script(build_parser(), option_words())
    assert "sweep" in _complete(script, ["telecrane", "sw"])
    assert set(_complete(script, ["telecrane", "sweep", "''"])) >= set(shipped("sweeps"))
    assert _complete(script, ["telecrane", "tune", "smc_l"]) == ["smc_lam_K"]
    assert _complete(script, ["telecrane", "simulate", "--controller", "s"]) == ["smc"]
    assert _complete(script, ["telecrane", "simulate", "--disturbance", "wind+"]) == ["wind+faults"]
    assert _complete(script, ["telecrane", "simulate", "--alpha", "''"]) == []
    assert "--t-end" in _complete(script, ["telecrane", "simulate", "--t"])
    assert _complete(script, ["telecrane", "completion", "''"]) == ["bash"]


def test_completion_command_prints_the_script():
    out = subprocess.run(
        [sys.executable, "-m", "telecrane", "completion", "bash"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.startswith("# bash completion for telecrane")
    assert out.stdout.rstrip().endswith("complete -o filenames -F _telecrane telecrane")


def _wilson_oracle(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval written out (Wilson 1927), the test oracle."""
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


@pytest.mark.parametrize(("k", "n"), [(0, 1), (1, 1), (0, 10), (3, 64), (32, 64), (199, 200)])
def test_wilson_interval_from_scipy_matches_the_formula(k, n):
    lo, hi = analysis.wilson_interval(k, n)
    olo, ohi = _wilson_oracle(k, n)
    assert lo == pytest.approx(olo, abs=1e-12) and hi == pytest.approx(ohi, abs=1e-12)
    assert lo <= k / n <= hi
