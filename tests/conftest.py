"""Fixtures shared by every test folder.

``quick_reproduction``
    The output folder of one ``telecrane reproduce --quick`` per test session (the command
    costs a quarter of a minute to a minute; every test that needs a quick reproduction reads
    this one instead of running its own).

Warnings are errors in the whole suite (``filterwarnings`` in ``pyproject.toml``).

Under pytest-xdist every worker already keeps a core busy, so the jobs a test starts without
asking for a number of processes (reproduce, sweeps) default to the cores left per worker
(``TELECRANE_WORKERS``, set in :func:`pytest_configure` unless the caller set it): on two
cores with ``-n 2`` they run in the test's own process instead of spawning pools that compete
with the other worker. Tests of the parallel paths ask for their workers explicitly.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from telecrane.execution import WORKERS_ENV, available_cores

try:  # POSIX: pytest-xdist workers share one reproduction under a file lock
    import fcntl
except ImportError:  # pragma: no cover - Windows: each worker runs its own
    fcntl = None


def pytest_configure(config: pytest.Config) -> None:
    workerinput = getattr(config, "workerinput", None)  # set in a pytest-xdist worker
    if workerinput is not None and WORKERS_ENV not in os.environ:
        cores = available_cores()
        os.environ[WORKERS_ENV] = str(max(1, cores // int(workerinput["workercount"])))


@contextlib.contextmanager
def _exclusive(lock_path: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``lock_path`` (a no-op where ``fcntl`` is missing)."""
    if fcntl is None:  # pragma: no cover
        yield
        return
    with open(lock_path, "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _shared_temp(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's temporary folder that every pytest-xdist worker of the session sees.

    A worker's base folder is ``<session base>/popen-gwN``; without xdist (or without
    ``fcntl``) it is the process's own base folder.
    """
    base = tmp_path_factory.getbasetemp()
    if fcntl is not None and os.environ.get("PYTEST_XDIST_WORKER"):
        return base.parent
    return base


@pytest.fixture(scope="session")
def quick_reproduction(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``telecrane reproduce --quick`` run once per session; its output folder.

    The command line (``reproduce --quick --out DIR --no-progress --docs-figures DOCS``) writes
    ``DIR`` (returned) and ``DOCS = DIR.parent / "docs_figures"``. Under pytest-xdist the first
    worker that asks runs it under a file lock in the session's shared temporary folder; the
    others wait for it and read the same folder, so the command runs once per session.

    The folder is shared: read it, never write into it. A test that re-runs or changes a
    reproduction copies it first (``shutil.copytree(quick_reproduction, tmp_path / "r")``).
    """
    from telecrane.cli import main

    root = _shared_temp(tmp_path_factory) / "quick_reproduction"
    out, docs, done = root / "results", root / "docs_figures", root / "complete"
    with _exclusive(root.with_suffix(".lock")):
        if not done.is_file():
            if root.exists():  # an earlier worker's attempt failed half-way: start afresh
                shutil.rmtree(root)
            root.mkdir()
            argv = ["reproduce", "--quick", "--out", str(out), "--no-progress"]
            rc = main([*argv, "--docs-figures", str(docs)])
            summary = out / "summary.csv"
            assert rc == 0, summary.read_text() if summary.exists() else f"exit status {rc}"
            done.write_text("telecrane reproduce --quick completed\n")
    return out
