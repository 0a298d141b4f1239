"""The one local process executor (telecrane.execution): order, events, dead workers, exits.

The calls below are module-level functions, so spawned workers can import them by name.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from telecrane.errors import ConfigError
from telecrane.execution import (
    WORKERS_ENV,
    Mapper,
    check_workers,
    default_workers,
    map_calls,
    run_calls,
)


def _square(x: int) -> int:
    return x * x


def _slow_square(x: int) -> int:
    time.sleep(0.05 * x)  # the first items finish last
    return x * x


def _fail(x: int) -> int:
    raise ValueError(f"bad item {x}")


def _die(code: int) -> int:
    os._exit(code)  # the worker process ends without an answer (as if killed by the OS)


def _pid_then_sleep(folder: str, i: int, seconds: float) -> int:
    Path(folder, f"{i}.pid").write_text(str(os.getpid()))
    time.sleep(seconds)
    return os.getpid()


def _sigint_state(_: object) -> tuple[bool, bool]:
    """(SIGINT ignored, SIGINT blocked) in this process."""
    blocked = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, set())
    return signal.getsignal(signal.SIGINT) == signal.SIG_IGN, blocked


def _alive(pid: int) -> bool:
    """True while the process exists and is not a zombie (Linux /proc)."""
    stat = Path(f"/proc/{pid}/stat")
    try:
        return stat.read_text().split(")")[-1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def test_map_calls_keeps_the_order_of_the_items():
    items = [4, 3, 2, 1, 0]
    assert map_calls(_slow_square, items, 2, chunksize=1) == [16, 9, 4, 1, 0]
    assert map_calls(_square, items, 1) == [16, 9, 4, 1, 0]  # serial: in this process
    with Mapper(2) as m:  # one pool, several maps
        assert m(_square, range(6)) == [0, 1, 4, 9, 16, 25]
        assert m(_square, [7]) == [49]


def test_map_calls_raises_the_exception_of_a_call():
    with pytest.raises(ValueError, match="bad item 1"):
        map_calls(_fail, [1, 2], 2)


def test_run_calls_yields_every_start_and_done_within_the_bound():
    events = list(run_calls(_slow_square, [(i % 3,) for i in range(7)], 2, in_flight=3))
    starts = [i for kind, i, _ in events if kind == "start"]
    done = {i: r for kind, i, r in events if kind == "done"}
    assert sorted(starts) == list(range(7)) and len(events) == 14
    assert done == {i: (i % 3) ** 2 for i in range(7)}
    running = 0
    for kind, _, result in events:
        running += 1 if kind == "start" else -1
        assert 0 <= running <= 3
        if kind == "start":
            assert result is None
    # each call starts before it ends
    pos = {(kind, i): n for n, (kind, i, _) in enumerate(events)}
    assert all(pos["start", i] < pos["done", i] for i in range(7))


def test_run_calls_records_a_dead_worker_and_a_failed_call():
    (start, done) = list(run_calls(_die, [(1,)], 1))
    assert start == ("start", 0, None)
    kind, i, rec = done
    assert (kind, i, rec["status"]) == ("done", 0, "error")
    assert rec["message"].startswith("worker failed: BrokenProcessPool")
    (_, (_, _, rec)) = list(run_calls(_fail, [(3,)], 1))
    assert rec == {"status": "error", "message": "worker failed: ValueError: bad item 3"}
    marked = list(run_calls(_fail, [(3,)], 1, on_error=lambda exc: f"caught {exc}"))
    assert marked[-1] == ("done", 0, "caught bad item 3")


def test_a_consumer_that_stops_early_terminates_the_workers(tmp_path):
    calls = [(str(tmp_path), 0, 0.0)] + [(str(tmp_path), i, 60.0) for i in (1, 2, 3)]
    events = run_calls(_pid_then_sleep, calls, 2)
    t0 = time.monotonic()
    for kind, i, _ in events:
        if kind == "done":
            assert i == 0
            break
    # call 1 (60 s) was submitted with call 0; it runs in a worker (possibly the one that ran
    # call 0: the pool starts workers on demand, so both calls may share one process)
    sleeper = tmp_path / "1.pid"
    while not sleeper.exists() and time.monotonic() - t0 < 30:
        time.sleep(0.05)
    busy = int(sleeper.read_text())
    workers = {p.pid for p in multiprocessing.active_children()}
    assert busy in workers and all(_alive(p) for p in workers)
    events.close()  # what a consumer's break, return or exception does to the generator
    deadline = time.monotonic() + 20
    while any(_alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(p) for p in workers)
    assert time.monotonic() - t0 < 55  # did not wait for the 60 s call


_DEFERRED = """
import os, signal, time
from telecrane.execution import _sigint_deferred
reached = False
try:
    with _sigint_deferred():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        reached = True  # not interrupted inside the window
except KeyboardInterrupt:
    blocked = signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, set())
    print("deferred" if reached and not blocked else "early")
"""


def test_a_ctrl_c_while_workers_start_is_deferred_not_lost():
    # in a fresh interpreter's main thread (pytest-xdist runs tests in another thread, where
    # signals are not delivered): SIGINT in the window waits, then raises once the window ends
    out = subprocess.run([sys.executable, "-c", _DEFERRED], capture_output=True, text=True)
    assert out.stdout.strip() == "deferred", out.stdout + out.stderr
    # a worker ignores SIGINT and does not keep it blocked; the parent's handler is unchanged
    handler = signal.getsignal(signal.SIGINT)
    assert map_calls(_sigint_state, [0, 1], 2, chunksize=1) == [(True, False)] * 2
    assert list(run_calls(_sigint_state, [(0,)], 1))[-1] == ("done", 0, (True, False))
    assert signal.getsignal(signal.SIGINT) == handler


@pytest.mark.parametrize("bad", [0, -2, True, 2.0, "2", None])
def test_check_workers_says_what_was_expected(bad):
    with pytest.raises(ConfigError) as exc:
        check_workers(bad)
    assert str(exc.value) == (
        f"workers: expected a positive integer (processes to run on), got {bad!r}."
    )
    assert check_workers(3) == 3
    with pytest.raises(ConfigError, match="positive integer"):
        Mapper(bad)


def test_default_workers_is_every_core_or_the_environment_s_cap(monkeypatch):
    monkeypatch.delenv(WORKERS_ENV, raising=False)
    assert default_workers() == len(os.sched_getaffinity(0))
    monkeypatch.setenv(WORKERS_ENV, " 3 ")
    assert default_workers() == 3
    for bad in ("0", "-1", "two", "1.5"):
        monkeypatch.setenv(WORKERS_ENV, bad)
        with pytest.raises(ConfigError) as exc:
            default_workers()
        assert str(exc.value) == (
            f"{WORKERS_ENV}: expected a positive integer (the default number of processes), "
            f"got {bad!r}; set it to e.g. 2, or unset it to use every core."
        )


def test_a_bad_workers_environment_is_one_line_at_the_command_line(tmp_path):
    env = {**os.environ, WORKERS_ENV: "zero"}
    cmd = [sys.executable, "-m", "telecrane", "reproduce", "--quick", "--out", str(tmp_path / "r")]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True)
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert "TELECRANE_WORKERS: expected a positive integer" in out.stderr
    assert not (tmp_path / "r").exists()
