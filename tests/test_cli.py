import subprocess
import sys

from telecrane import __version__
from telecrane.cli import main


def test_version_flag(capsys):
    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert __version__ in capsys.readouterr().out


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_module_entry_point_runs():
    out = subprocess.run(
        [sys.executable, "-m", "telecrane", "--help"], capture_output=True, text=True, check=True
    )
    assert "simulate" in out.stdout and "reproduce" in out.stdout
