"""`telecrane export c`: files written, scenario resolution shared with `simulate`, clear errors."""

from __future__ import annotations

import pytest

from telecrane.cli import main
from telecrane.config import load_scenario


def _expected(cname: str, law: str) -> set[str]:
    common = {
        "tc_real.h", "tc_crane.h", "tc_crane.c", "tc_stream.h", "tc_stream.c", "tc_law.h",
        "tc_law.c", "tc_plant.h", "tc_plant.c", "main.c", "Makefile",
    }  # fmt: skip
    return common | {f"telecrane_{cname}.h", f"telecrane_{cname}.c", f"{law}.h", f"{law}.c"}


def test_export_c_writes_the_sources(tmp_path, capsys):
    out = tmp_path / "c"
    argv = ["export", "c", "--controller", "nfoc", "--alpha", "0.95", "--t-end", "0.5"]
    assert main([*argv, "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == _expected("nfoc", "tc_nfoc")
    text = (out / "telecrane_nfoc.c").read_text()
    assert '"alpha": 0.95' in text and "n_steps = 501" in text
    assert "wrote 15 files" in capsys.readouterr().out


def test_export_c_reads_a_scenario_file(tmp_path):
    out = tmp_path / "smc"
    assert main(["export", "c", "src/telecrane/scenarios/paper_smc.toml", "--out", str(out)]) == 0
    scn = load_scenario("src/telecrane/scenarios/paper_smc.toml")
    assert scn.controller.name == "smc"
    assert (out / "telecrane_smc.h").exists()


def test_export_c_pid_stabilised_name(tmp_path):
    out = tmp_path / "p"
    assert main(["export", "c", "--controller", "pid-stabilised", "--out", str(out)]) == 0
    header = (out / "telecrane_pid_stabilised.h").read_text()
    assert (
        "tc_pid_stabilised_state" in header
        and "#define TC_CTRL_STEP tc_pid_stabilised_step" in header
    )


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--controller", "nope"], "--controller: expected one of"),
        (["--alpha", "1.5"], "--alpha: expected 0 < alpha <= 1"),
        (["--controller", "smc", "--alpha", "0.9"], "integer-order"),
        (["--t-end", "-1"], "--t-end: expected a horizon > 0 s"),
        (["src/telecrane/scenarios/paper_smc.toml", "--controller", "nfoc"], "cannot be combined"),
    ],
)
def test_export_c_bad_input_is_one_line(tmp_path, capsys, argv, needle):
    out = tmp_path / "x"
    assert main(["export", "c", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_export_c_refuses_a_non_empty_folder_unless_forced(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    argv = ["export", "c", "--controller", "smc", "--t-end", "0.1", "--out", str(out)]
    assert main(argv) == 2
    assert "not empty" in capsys.readouterr().err
    assert main([*argv, "--force"]) == 0
    assert (out / "keep.txt").exists() and (out / "telecrane_smc.c").exists()


def test_export_without_target_prints_help(capsys):
    assert main(["export"]) == 2
    assert "TARGET" in capsys.readouterr().out
