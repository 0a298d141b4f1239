"""Bad input, one test per defect class of issue 10 (``docs/reliability.md``).

Every command-line case goes through ``telecrane.cli.main([...])`` and checks the promise of
the command line: exit status 2, one line on stderr, no traceback, and the file or key named.
The API cases check the same message without the exit status.
"""

from __future__ import annotations

import errno
import json
import math
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from telecrane.cli import main
from telecrane.errors import ConfigError


def _one_line(capsys, rc: int, *needles: str, status: int = 2) -> str:
    """Assert the CLI promise: exit ``status``, one stderr line, no traceback, needles in it."""
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == status, err
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], f"{n!r} not in: {lines[0]}"
    return lines[0]


def _write(path: Path, text: str | bytes) -> Path:
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


SMC = ["simulate", "--controller", "smc", "--t-end", "0.01"]


# ------------------------------------------------------------------ 2: file-system errors
def _read_only_folder(tmp_path: Path) -> Path:
    """A folder this process cannot write (root ignores modes: use sysfs then)."""
    from telecrane.outdir import check_writable

    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cand = Path("/sys/kernel")
    else:
        cand = tmp_path / "ro"
        cand.mkdir()
        cand.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        check_writable(cand)
    except ConfigError:
        return cand
    pytest.skip("no folder that this process cannot write is available")


def test_output_location_is_checked_before_the_run(tmp_path, capsys):
    afile = _write(tmp_path / "afile", "x")
    rc = main([*SMC, "--out", str(afile / "sub")])
    _one_line(capsys, rc, str(afile), "is a file, not a folder")
    rc = main([*SMC, "--out", str(afile)])
    _one_line(capsys, rc, str(afile), "not a folder")
    ro = _read_only_folder(tmp_path)
    rc = main([*SMC, "--out", str(ro / "run")])
    _one_line(capsys, rc, str(ro), "cannot write")
    for cmd in (["tune", "smc_lam_K"], ["sweep", "paper_robustness"], ["reproduce", "--quick"]):
        rc = main([*cmd, "--out", str(afile / "sub")])
        _one_line(capsys, rc, str(afile))


@pytest.mark.parametrize(
    ("exc", "status", "needles"),
    [
        (PermissionError(errno.EACCES, "Permission denied", "/x/out"), 2, ["/x/out", "permission"]),
        (IsADirectoryError(errno.EISDIR, "Is a directory", "/x/f"), 2, ["/x/f", "folder"]),
        (OSError(errno.ENOSPC, "No space left on device", "/x/big"), 2, ["/x/big", "no space"]),
        (NotADirectoryError(errno.ENOTDIR, "Not a directory", "/x/a"), 2, ["/x/a", "a file"]),
        (
            UnicodeDecodeError("utf-8", b"\xfc", 0, 1, "invalid start byte"),
            2,
            ["not UTF-8"],
        ),
        (KeyboardInterrupt(), 130, ["interrupted"]),
        (MemoryError(), 2, ["out of memory"]),
    ],
    ids=["permission", "is-a-dir", "disk-full", "not-a-dir", "unicode", "ctrl-c", "memory"],
)
def test_every_os_error_and_interrupt_is_one_line(monkeypatch, capsys, exc, status, needles):
    import telecrane.commands.simulate as cmd

    def boom(args):
        raise exc

    monkeypatch.setattr(cmd, "run", boom)
    rc = main(["simulate", "--out", "x"])
    _one_line(capsys, rc, *needles, status=status)


def test_a_bug_keeps_its_traceback_and_never_exits_1(monkeypatch, capsys):
    import telecrane.commands.simulate as cmd

    def bug(args):
        raise RuntimeError("an internal inconsistency")

    monkeypatch.setattr(cmd, "run", bug)
    assert main(["simulate", "--out", "x"]) == 3  # 1 means "diverged"
    err = capsys.readouterr().err
    assert "Traceback" in err and "internal error" in err and "report" in err


# ------------------------------------------------------------------ 3: Ctrl-C leaves nothing
def test_ctrl_c_while_writing_leaves_no_partial_result(tmp_path, monkeypatch, capsys):
    from telecrane import results

    out = tmp_path / "run"

    def interrupted(self, tmp, fmts):
        (tmp / "timeseries.csv").write_text("t,phi\n")  # a header, then Ctrl-C
        raise KeyboardInterrupt

    monkeypatch.setattr(results.SimulationResult, "_write_series", interrupted)
    rc = main([*SMC, "--out", str(out)])
    _one_line(capsys, rc, "interrupted", status=130)
    leftovers = list(tmp_path.rglob("*")) if tmp_path.exists() else []
    assert not out.exists() and leftovers == [], leftovers


# ------------------------------------------------------------------ 5: locked output folders
@pytest.mark.parametrize(
    "cmd",
    [["tune", "smc_lam_K"], ["sweep", "paper_robustness"], ["reproduce", "--quick"]],
    ids=["tune", "sweep", "reproduce"],
)
def test_a_folder_in_use_is_refused(tmp_path, capsys, cmd):
    from telecrane.outdir import FolderLock

    out = tmp_path / "busy"
    with FolderLock(out):
        rc = main([*cmd, "--out", str(out), *(["--no-progress"] if "reproduce" in cmd else [])])
        _one_line(capsys, rc, str(out), "in use by another telecrane process", str(os.getpid()))
    assert list(out.iterdir()) == []  # the lock file goes with the lock


# ------------------------------------------------------------------ 6: encodings, folders
@pytest.mark.parametrize("kind", ["scenario", "sweep", "tune"])
def test_latin1_and_folders_name_the_file(tmp_path, capsys, monkeypatch, kind):
    bad = _write(tmp_path / "bad.toml", 'description = "M\xfcller"\n'.encode("latin-1"))
    argv = {
        "scenario": ["simulate", str(bad), "--out", str(tmp_path / "o")],
        "sweep": ["sweep", str(bad), "--out", str(tmp_path / "o")],
        "tune": ["tune", str(bad), "--out", str(tmp_path / "o")],
    }[kind]
    _one_line(capsys, main(argv), str(bad), "not UTF-8", "line 1, column 17")
    argv[1] = str(tmp_path)
    _one_line(capsys, main(argv), str(tmp_path), "is a folder, not a file")
    monkeypatch.chdir(tmp_path)  # a bare folder name, not a path
    (tmp_path / "adir").mkdir()
    argv[1] = "adir"
    _one_line(capsys, main(argv), "'adir'", "is a folder, not a file")


def test_a_utf8_bom_is_accepted(tmp_path):
    from telecrane.config import load_scenario

    p = _write(tmp_path / "bom.toml", b'\xef\xbb\xbf[preset]\ncontroller = "smc"\n')
    assert load_scenario(p).controller.name == "smc"


# ------------------------------------------------------------------ 7: strings and booleans
RESOLVED = 'name = "x"\nunset = ["wind", "faults"]\n'


@pytest.mark.parametrize(
    ("text", "key"),
    [
        (RESOLVED + '[controller]\nname = "nfoc"\nalpha = "0.95"\n', "controller.alpha"),
        (RESOLVED + '[controller]\nname = "nfoc"\nlam = ["1", "1", "1"]\n', "controller.lam"),
        (RESOLVED + '[controller]\nname = "nfoc"\nalpha = true\n', "controller.alpha"),
        (RESOLVED + '[plant]\nmp = "300"\n', "plant.mp"),
        (RESOLVED + 'x0 = ["0", "0.5", "1", "5", "0", "0", "0", "0", "0", "0"]\n', "x0"),
        ('[preset]\ncontroller = "nfoc"\n[controller]\nalpha = "0.9"\n', "controller.alpha"),
        ('t_end = true\n[preset]\ncontroller = "smc"\n', "t_end"),
    ],
    ids=["alpha-str", "lam-str", "alpha-bool", "mp-str", "x0-str", "preset-str", "t_end-bool"],
)
def test_strings_and_booleans_are_not_numbers_in_files(tmp_path, capsys, text, key):
    p = _write(tmp_path / "s.toml", text)
    _one_line(capsys, main(["simulate", str(p), "--out", str(tmp_path / "o")]), str(p), key)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"alpha": "0.9"}, "alpha"),
        ({"alpha": True}, "alpha"),
        ({"lam": ("1", "1", "1")}, "lam"),
        ({"use_estimator": "no"}, "use_estimator"),
        ({"uncertainty": "mp=1"}, "uncertainty expected a dict"),
        ({"Ts": "1e-3"}, "Ts"),
    ],
    ids=["alpha-str", "alpha-bool", "lam-str", "flag-str", "uncertainty-str", "Ts-str"],
)
def test_strings_and_booleans_are_not_numbers_in_the_api(kwargs, needle):
    from telecrane.scenario import paper_scenario

    with pytest.raises(ConfigError, match=needle) as info:
        paper_scenario(**kwargs)
    assert "dictionary update sequence" not in str(info.value)


def test_strings_are_not_numbers_in_sweeps_and_tuning(tmp_path, capsys):
    spec = _write(
        tmp_path / "sw.toml",
        '[sweep]\ndraws = 2\n[base]\nset = { "controller.alpha" = "0.9" }\n'
        '[controllers.nfoc]\ncontroller = "nfoc"\n'
        '[params."plant.mp"]\ndist = "uniform"\nlow = 200.0\nhigh = 400.0\n',
    )
    rc = main(["sweep", str(spec), "--out", str(tmp_path / "o")])
    _one_line(capsys, rc, "controllers.nfoc", "controller.alpha", "string")
    assert not (tmp_path / "o").exists()
    tune = _write(
        tmp_path / "tu.toml",
        '[base]\ncontroller = "smc"\nalpha = "1"\n[parameters."controller.K[0]"]\n'
        "low = 1.0\nhigh = 2.0\n[objective]\nterms = { IAE_psi = 1.0 }\n",
    )
    rc = main(["tune", str(tune), "--out", str(tmp_path / "t")])
    _one_line(capsys, rc, str(tune), "alpha")


# ------------------------------------------------------------------ 8: empty files
@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "sets nothing"),
        ("# only a comment\n\n", "sets nothing"),
        ('description = "mine"\nformat = 1\n', "sets nothing"),
        ('[controller]\nname = "smc"\n', "['name', 'wind', 'faults']"),
    ],
    ids=["empty", "comment-only", "description-only", "controller-only"],
)
def test_files_that_do_not_say_what_they_run_are_refused(tmp_path, capsys, text, needle):
    p = _write(tmp_path / "e.toml", text)
    rc = main(["simulate", str(p), "--out", str(tmp_path / "o")])
    _one_line(capsys, rc, str(p), needle, "[preset]")


# ------------------------------------------------------------------ 9, 11, 13, 14: sweeps
SWEEP = (
    '[sweep]\ndraws = {draws}\n{runner}\n[base]\n{set}\n[controllers.smc]\ncontroller = "smc"\n'
    '[params."plant.mp"]\ndist = "uniform"\nlow = -0.1\nhigh = 0.1\nscale = "relative"\n'
)


def _sweep(tmp_path, draws=2, runner="", set_="", name="sw.toml") -> Path:
    return _write(tmp_path / name, SWEEP.format(draws=draws, runner=runner, set=set_))


@pytest.mark.parametrize(
    ("set_", "needles"),
    [
        ("set = { t_end = nan }", ["controllers.smc", "t_end", "finite"]),
        ("set = { t_end = 1e9 }", ["controllers.smc", "memory"]),
        ('set = { "plant.mp" = 250.0 }', ["base.set", "plant.mp", "drawn in [params]"]),
    ],
    ids=["nan-horizon", "huge-horizon", "set-and-drawn"],
)
def test_sweep_bases_are_validated_before_any_run(tmp_path, capsys, set_, needles):
    spec = _sweep(tmp_path, set_=set_)
    rc = main(["sweep", str(spec), "--out", str(tmp_path / "o")])
    _one_line(capsys, rc, *needles)
    assert not (tmp_path / "o").exists()


def test_huge_draws_are_refused_up_front(tmp_path, capsys):
    spec = _sweep(tmp_path, draws=10_000_000_000)
    rc = main(["sweep", str(spec), "--out", str(tmp_path / "o")])
    _one_line(capsys, rc, "sweep.draws", "10000000000", "fewer")
    argv = ["sweep", str(_sweep(tmp_path)), "--out", str(tmp_path / "o")]
    rc = main([*argv, "--draws", str(10**10)])
    _one_line(capsys, rc, "sweep.draws", "fewer")
    assert not (tmp_path / "o").exists()


def test_a_spec_file_naming_a_runner_is_code(tmp_path, capsys):
    spec = _sweep(tmp_path, runner='runner = "os:system"')
    rc = main(["sweep", str(spec), "--out", str(tmp_path / "o")])
    _one_line(capsys, rc, str(spec), "os:system", "--allow-runner", "registered")
    assert not (tmp_path / "o").exists()


def _runner_ok(config: dict, seed: int) -> dict:
    """A stand-in runner for the sweep cases below (pure, instantaneous)."""
    return {"status": "ok", "y": 2.0 * config["a"], "seed_mod": float(seed % 7)}


def _runner_fails(config: dict, seed: int) -> dict:
    raise RuntimeError("this runner always fails")


def _inline(draws: int, runner: str) -> str:
    return (
        f'[sweep]\ndraws = {draws}\nrunner = "{__name__}:{runner}"\n'
        '[base]\nscenario = "inline"\n[base.config]\na = 1.0\n[controllers.c]\n'
        '[params.a]\ndist = "uniform"\nlow = 0.0\nhigh = 1.0\n'
    )


def test_a_sweep_where_every_run_failed_exits_non_zero(tmp_path, capsys):
    spec = _write(tmp_path / "f.toml", _inline(3, "_runner_fails"))
    argv = ["sweep", str(spec), "--out", str(tmp_path / "o"), "--serial", "--quiet"]
    rc = main([*argv, "--allow-runner"])
    line = _one_line(capsys, rc, "every one of the 3 runs failed", status=1)
    assert "always fails" in line


def test_corrupt_sweep_files_are_redone_or_named(tmp_path, capsys):
    from telecrane.sweep import load_spec, run_sweep

    spec_path = _write(tmp_path / "ok.toml", _inline(4, "_runner_ok"))
    spec = load_spec(spec_path, allow_runner=True)
    out = tmp_path / "o"
    first = run_sweep(spec, out, executor="serial", reports=False)
    parts = sorted((out / "parts").glob("*.json"))
    assert len(parts) == 4 and all(p.stat().st_mode & 0o777 == 0o666 & ~_umask() for p in parts)
    parts[0].write_text("[1, 2, 3]")
    rec = json.loads(parts[1].read_text())
    del rec["status"]
    parts[1].write_text(json.dumps(rec))
    rec = json.loads(parts[2].read_text())
    rec["outputs"]["y"] = "large"
    parts[2].write_text(json.dumps(rec))
    (out / "draws.parquet").write_bytes(b"PAR1 truncated")
    again = run_sweep(spec, out, executor="serial", reports=False)
    assert (again.n_skipped, again.n_run) == (1, 3)
    cols = ["draw", "controller", "seed", "y", "status"]
    assert again.table[cols].equals(first.table[cols])
    import pandas as pd

    assert len(pd.read_parquet(out / "draws.parquet")) == 4  # rewritten, not trusted
    text = (out / "sweep.json").read_text()
    (out / "sweep.json").write_text(text[: len(text) // 2])
    rc = main(["sweep", str(spec_path), "--out", str(out), "--allow-runner", "--serial"])
    _one_line(capsys, rc, str(out / "sweep.json"), "corrupt", "--force")


def test_the_resume_refusal_names_the_changed_keys(tmp_path, capsys):
    spec = _write(tmp_path / "ok.toml", _inline(2, "_runner_ok"))
    base = ["sweep", str(spec), "--out", str(tmp_path / "o"), "--allow-runner", "--serial"]
    assert main([*base, "--quiet"]) == 0
    capsys.readouterr()
    rc = main([*base, "--draws", "3"])
    _one_line(capsys, rc, "different specification", "changed specification keys", "draws")
    _write(spec, _inline(2, "_runner_ok").replace("high = 1.0", "high = 2.0"))
    rc = main(base)
    _one_line(capsys, rc, "params.0.dist.params.1.1")


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


# ------------------------------------------------------------------ 12: reproduce --ts
@pytest.mark.parametrize(
    ("ts", "needles"),
    [
        ("inf", ["--ts", "finite"]),
        ("0", ["--ts", "> 0"]),
        ("0.007", ["--ts 0.007", "20, 25, 30, 32, 45", "not multiples", "0.001"]),
    ],
    ids=["inf", "zero", "not-a-divisor"],
)
def test_reproduce_ts_is_checked_before_anything(tmp_path, capsys, ts, needles):
    out = tmp_path / "r"
    rc = main(["reproduce", "--ts", ts, "--out", str(out), "--no-progress"])
    _one_line(capsys, rc, *needles)
    assert not out.exists()


# ------------------------------------------------------------------ 15: minor
def test_atomic_writes_follow_the_umask(tmp_path):
    from telecrane.outdir import atomic_write_text

    old = os.umask(0o027)
    try:
        p = atomic_write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert p.stat().st_mode & 0o777 == 0o640


def test_long_values_are_not_echoed_whole():
    from telecrane.scenario import paper_scenario

    for kw in ({"lam": list(range(100_000))}, {"x0": list(range(100_000))}):
        with pytest.raises(ConfigError) as info:
            paper_scenario(**kw)
        assert len(str(info.value)) < 600, len(str(info.value))


def test_env_reset_with_a_nan_start_state_says_so():
    pytest.importorskip("gymnasium", reason="gymnasium (the envs extra) is not installed")
    from telecrane.envs.crane_env import TelescopicCraneEnv

    env = TelescopicCraneEnv()
    with pytest.raises(ConfigError, match=r"options\['x0'\] must be finite; entries \[0\]") as e:
        env.reset(options={"x0": [math.nan, *np.zeros(9)]})
    assert "diverged" not in str(e.value)
    with pytest.raises(ConfigError, match="must be 10 numbers"):
        env.reset(options={"x0": [0.0] * 3})
