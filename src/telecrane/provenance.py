"""Where a result came from: the one helper every result file records.

:func:`provenance` returns a small JSON-able dict (package versions, interpreter, machine, UTC
time, command line, git commit of the source tree when there is one). It is written into
``result.json`` (:meth:`telecrane.results.SimulationResult.save`), ``reproduce.json``
(``telecrane reproduce``) and ``sweep.json`` (``telecrane sweep``), so that any number on disk can
be traced to the code and the environment that produced it.
"""

from __future__ import annotations

import datetime as _dt
import functools
import platform
import shlex
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = ["PACKAGES", "provenance"]

#: Distributions whose versions are recorded (absent ones are recorded as None).
PACKAGES: tuple[str, ...] = ("numpy", "scipy", "numba", "pandas", "pyarrow", "xarray")


@functools.cache
def _version(dist: str) -> str | None:
    # cached: importlib.metadata scans sys.path (about 25 ms a name), versions do not change
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


@functools.lru_cache(maxsize=1)
def _git_commit() -> str | None:
    """The commit of the source tree telecrane is imported from (None outside a checkout).

    A ``+dirty`` suffix marks uncommitted changes to tracked files. Never raises: no git, a
    timeout or an installed (non-checkout) package all give None.
    """
    import telecrane

    here = Path(telecrane.__file__).resolve().parent
    if "site-packages" in here.parts or "dist-packages" in here.parts:
        return None  # an installed copy: a repository around it would be someone else's
    try:
        sha = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"],
            capture_output=True, text=True, timeout=5, check=True,
        ).stdout.strip()  # fmt: skip
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, timeout=5, check=True,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    if not sha:
        return None
    return f"{sha}+dirty" if dirty else sha


def provenance(command: list[str] | str | None = None) -> dict[str, Any]:
    """Provenance of a result written now.

    Parameters
    ----------
    command : list of str or str, optional
        The command line that produced the result. None (default): ``sys.argv`` of this process
        (for an API call from a script or a notebook, that is the script or the kernel).

    Returns
    -------
    dict
        ``telecrane`` (version), ``python`` (version), ``packages`` (``{name: version or
        None}`` for :data:`PACKAGES`), ``platform`` (``platform.platform()``), ``machine``
        (e.g. ``x86_64``), ``time_utc`` (ISO 8601 with ``Z``), ``command`` (one shell-quoted
        string) and ``git_commit`` (the source tree's commit, ``+dirty`` when it has uncommitted
        changes, or None).
    """
    from telecrane import __version__

    if command is None:
        command = list(sys.argv)
    if not isinstance(command, str):
        command = shlex.join(str(c) for c in command)
    now = _dt.datetime.now(_dt.UTC).replace(microsecond=0)
    return {
        "telecrane": __version__,
        "python": platform.python_version(),
        "packages": {name: _version(name) for name in PACKAGES},
        "platform": platform.platform(),
        "machine": platform.machine(),
        "time_utc": now.isoformat().replace("+00:00", "Z"),
        "command": command,
        "git_commit": _git_commit(),
    }
