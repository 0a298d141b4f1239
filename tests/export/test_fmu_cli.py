"""``telecrane export fmu``: one build through the command line, and its usage errors."""

from __future__ import annotations

import pytest

from telecrane.cli import main

from .fmu_helpers import require_fmpy


def _run(argv, capsys) -> tuple[int, str]:
    code = main(["export", "fmu", *argv])
    out = capsys.readouterr()
    return code, out.out + out.err


def test_cli_writes_a_valid_plant_fmu(tmp_path, capsys):
    from .c_helpers import require_cc

    require_cc()
    fmpy = require_fmpy()
    from fmpy.validation import validate_fmu

    out = tmp_path / "crane.fmu"
    code, text = _run(["--what", "plant", "--out", str(out)], capsys)
    assert code == 0, text
    assert "wrote" in text and "plant FMU" in text
    assert validate_fmu(str(out)) == []
    md = fmpy.read_model_description(str(out))
    assert md.coSimulation.modelIdentifier == "telecrane_plant"
    code, text = _run(["--what", "plant", "--out", str(out)], capsys)
    assert code == 2 and "pass --force" in text


def test_cli_writes_a_valid_fmi3_plant_fmu(tmp_path, capsys):
    from .c_helpers import require_cc

    require_cc()
    fmpy = require_fmpy()
    from fmpy.validation import validate_fmu

    out = tmp_path / "crane3.fmu"
    code, text = _run(["--what", "plant", "--fmi-version", "3", "--out", str(out)], capsys)
    assert code == 0, text
    assert "FMI 3.0 co-simulation" in text, text
    assert validate_fmu(str(out)) == []
    assert fmpy.read_model_description(str(out)).fmiVersion == "3.0"


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--what", "plan", "--out", "a.fmu"], "--what: expected one of plant, controller"),
        (["--what", "plant", "--out", "a.zip"], "ending in .fmu"),
        (["--what", "plant", "--out", "no/such/dir/a.fmu"], "does not exist"),
        (["paper", "--alpha", "0.9", "--what", "plant", "--out", "a.fmu"], "cannot be combined"),
        (["--what", "controller", "--alpha", "1.5", "--out", "a.fmu"], "0 < alpha <= 1"),
        (["--what", "plant", "--fmi-version", "2.0", "--out", "a.fmu"], "expected 2 or 3"),
    ],
)
def test_cli_usage_errors_are_one_line_with_status_2(argv, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, text = _run(argv, capsys)
    assert code == 2
    assert words in text, text
    assert "Traceback" not in text and len(text.strip().splitlines()) == 1, text


def test_cli_without_a_compiler_says_so(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-telecrane")
    code, text = _run(["--what", "plant", "--out", str(tmp_path / "a.fmu")], capsys)
    assert code == 2
    assert "cannot build the FMU binary: no C compiler found" in text, text
    assert not (tmp_path / "a.fmu").exists()
