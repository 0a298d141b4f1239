"""The resumable result folder of a sweep.

Layout of ``DIR``::

    sweep.json          the normalised specification, its SHA-256 digest, the package version
    draws.parquet       the design: draw, seed and the drawn number of every uncertain quantity
    parts/<run_id>.json one small file per finished run (written to a temporary name in the
                        same folder and ``os.replace``'d, so a file is either complete or absent)
    results.parquet     the consolidated tidy table (one row per draw and controller)
    results.csv         the same table for a person
    summary.csv  failure_rate.csv  sensitivity.csv  worst_cases.csv  paired.csv
    figures/sweep_*.png

A folder is bound to its specification *and* to the resolved base configuration of every
controller (the scenario dictionaries before any draw) by one SHA-256 digest: opening it with a
different specification, or after a change of the package's scenario defaults, is refused
(:class:`SpecMismatchError`), so old and new results never mix; ``force=True`` deletes the
sweep's own files (only those named above) and starts over. Re-opening with the same
specification resumes: :meth:`SweepStore.completed` lists the runs already on disk and the engine
skips them.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from telecrane import __version__
from telecrane.errors import ConfigError
from telecrane.sweep.spec import SweepSpec

__all__ = ["SpecMismatchError", "SweepStore"]

_OWN_FILES = (
    "sweep.json",
    "draws.parquet",
    "results.parquet",
    "results.csv",
    "summary.csv",
    "failure_rate.csv",
    "sensitivity.csv",
    "worst_cases.csv",
    "paired.csv",
)
_OWN_DIRS = ("parts", "figures")


def _digest(spec: SweepSpec, bases: dict[str, Any] | None) -> str:
    if bases is None:
        return spec.digest()
    text = json.dumps(
        {"spec": spec.digest(), "bases": bases}, sort_keys=True, separators=(",", ":")
    )
    return hashlib.sha256(text.encode()).hexdigest()


class SpecMismatchError(ConfigError):
    """The output folder holds a sweep of a different specification."""


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: temporary file in the same folder, fsync, replace."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


class SweepStore:
    """The result folder of one sweep (see the module docstring).

    Parameters
    ----------
    out : path
        The folder; created if absent.
    spec : SweepSpec
        The specification the folder is (or becomes) bound to.
    force : bool
        Delete an existing sweep's files first (needed when the specification changed).
    bases : dict, optional
        The base configuration of each controller; part of the digest when given.
    """

    def __init__(
        self,
        out: str | Path,
        spec: SweepSpec,
        *,
        force: bool = False,
        bases: dict[str, Any] | None = None,
    ) -> None:
        self.out = Path(out)
        self.spec = spec
        self.digest = _digest(spec, bases)
        self.parts = self.out / "parts"
        self.figures = self.out / "figures"
        self._open(force)

    def _open(self, force: bool) -> None:
        meta_path = self.out / "sweep.json"
        if self.out.exists() and not self.out.is_dir():
            raise ConfigError(f"--out {self.out}: expected a folder, got a file. Choose a folder.")
        if force and self.out.exists():
            for name in _OWN_FILES:
                with contextlib.suppress(FileNotFoundError):
                    (self.out / name).unlink()
            for name in _OWN_DIRS:
                shutil.rmtree(self.out / name, ignore_errors=True)
        if meta_path.exists():
            meta = json.loads(meta_path.read_text())
            if meta.get("digest") != self.digest:
                raise SpecMismatchError(
                    f"{self.out} holds a sweep of a different specification or base scenario "
                    f"(digest {str(meta.get('digest'))[:12]}..., this one "
                    f"{self.digest[:12]}...). Use a new --out folder, or --force to delete the "
                    "old results and start over."
                )
        elif self.out.exists() and any(
            p.name not in _OWN_FILES + _OWN_DIRS for p in self.out.iterdir()
        ):
            raise ConfigError(
                f"{self.out} is not empty and holds no sweep (no sweep.json). Choose an empty "
                "or new --out folder."
            )
        self.parts.mkdir(parents=True, exist_ok=True)
        if not meta_path.exists():
            meta = {
                "digest": self.digest,
                "telecrane_version": __version__,
                "spec": self.spec.to_dict(),
            }
            _atomic_write_bytes(meta_path, json.dumps(meta, indent=2).encode())

    # ----------------------------------------------------------------- parts
    def part_path(self, run_id: str) -> Path:
        """Where the record of ``run_id`` lives."""
        return self.parts / f"{run_id}.json"

    def write(self, record: dict[str, Any]) -> None:
        """Store one finished run's record atomically (complete file or none)."""
        data = json.dumps(record).encode()  # insertion order: metric columns keep their order
        _atomic_write_bytes(self.part_path(record["run_id"]), data)

    def completed(self) -> dict[str, dict[str, Any]]:
        """The records already on disk, by run id.

        Temporary files of an interrupted write are removed; a part that does not parse (which
        atomic writes exclude, but a disk may still corrupt) is deleted so the run is redone.
        """
        done: dict[str, dict[str, Any]] = {}
        for p in self.parts.iterdir():
            if p.name.startswith("."):
                with contextlib.suppress(FileNotFoundError):
                    p.unlink()
                continue
            if p.suffix != ".json":
                continue
            try:
                rec = json.loads(p.read_text())
                done[rec["run_id"]] = rec
            except (json.JSONDecodeError, KeyError, UnicodeDecodeError):
                p.unlink()
        return done

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Write a consolidated file (``results.parquet`` ...) atomically; returns its path."""
        path = self.out / name
        path.parent.mkdir(parents=True, exist_ok=True)
        _atomic_write_bytes(path, data)
        return path
