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
import shutil
from pathlib import Path
from typing import Any

from telecrane import __version__
from telecrane.errors import ConfigError
from telecrane.outdir import LOCK_NAME, atomic_write_bytes
from telecrane.provenance import provenance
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
    """Write ``data`` to ``path`` atomically (:func:`telecrane.outdir.atomic_write_bytes`)."""
    atomic_write_bytes(path, data)


def _diff_keys(old: Any, new: Any, prefix: str = "") -> list[str]:
    """Dotted keys whose values differ between two plain-data trees (added/removed too)."""
    if isinstance(old, dict) and isinstance(new, dict):
        out: list[str] = []
        for k in sorted(set(old) | set(new), key=str):
            key = f"{prefix}{k}"
            if k not in old or k not in new:
                out.append(key)
            else:
                out += _diff_keys(old[k], new[k], f"{key}.")
        return out
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        out = []
        for i, (a, b) in enumerate(zip(old, new, strict=True)):
            out += _diff_keys(a, b, f"{prefix}{i}.")
        return out
    return [] if old == new else [prefix[:-1] if prefix.endswith(".") else prefix]


def _valid_record(rec: Any, run_id: str) -> bool:
    """Whether a part file's content is a whole run record of ``run_id`` (types included)."""
    if not isinstance(rec, dict) or rec.get("run_id") != run_id:
        return False
    kinds = {
        "draw": int,
        "controller": str,
        "seed": int,
        "inputs": dict,
        "outputs": dict,
        "status": str,
        "message": str,
        "t_fail": (int, float, type(None)),
        "wall_time": (int, float),
    }
    for key, kind in kinds.items():
        if key not in rec or not isinstance(rec[key], kind) or isinstance(rec[key], bool):
            return False
    return all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in rec["outputs"].values()
    )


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
        self.bases = bases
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
            meta = self._read_meta(meta_path)
            if meta.get("digest") != self.digest:
                raise SpecMismatchError(
                    f"{self.out} holds a sweep of a different specification or base scenario: "
                    f"{self._changes(meta)}. Use a new --out folder, or --force to delete the "
                    "old results and start over."
                )
        elif self.out.exists() and any(
            p.name not in _OWN_FILES + _OWN_DIRS + (LOCK_NAME,) for p in self.out.iterdir()
        ):
            raise ConfigError(
                f"{self.out} is not empty and holds no sweep (no sweep.json). Choose an empty "
                "or new --out folder."
            )
        self.parts.mkdir(parents=True, exist_ok=True)
        if not meta_path.exists():
            meta = {
                "digest": self.digest,
                "bases": self.bases,
                "telecrane_version": __version__,
                "provenance": provenance(),
                "spec": self.spec.to_dict(),
            }
            _atomic_write_bytes(meta_path, json.dumps(meta, indent=2).encode())

    @staticmethod
    def _read_meta(path: Path) -> dict[str, Any]:
        try:
            meta = json.loads(path.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ConfigError(
                f"{path}: corrupt ({type(exc).__name__}: {exc}); this file binds the folder to "
                "its specification, so the runs in it cannot be vouched for. Use --force to "
                "start over, or a new --out folder."
            ) from None
        if not isinstance(meta, dict):
            raise ConfigError(f"{path}: expected a JSON object; use --force to start over.")
        return meta

    def _changes(self, meta: dict[str, Any]) -> str:
        """Which keys differ between the stored sweep and this one (for the refusal)."""
        old_spec = meta.get("spec")
        parts = []
        if isinstance(old_spec, dict):
            keys = _diff_keys(old_spec, self.spec.to_dict())
            if keys:
                parts.append(f"changed specification keys {keys[:10]}")
        old_bases = meta.get("bases")
        if isinstance(old_bases, dict) and self.bases is not None:
            new_bases = json.loads(json.dumps(self.bases))
            keys = _diff_keys(old_bases, new_bases)
            if keys:
                parts.append(f"changed base-scenario keys {keys[:10]}")
        if not parts:
            old_v = meta.get("telecrane_version")
            parts.append(
                "the same specification, but the resolved base scenarios differ (stored by "
                f"telecrane {old_v}, this is {__version__}: the package's defaults changed)"
            )
        return "; ".join(parts)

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

        Temporary files of an interrupted write are removed; a part that does not parse or is
        not a whole record of its run (wrong types, a missing key, a string metric: which
        atomic writes exclude, but a disk or a hand may still corrupt) is deleted so the run
        is redone.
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
                rec = json.loads(p.read_text(encoding="utf-8"))
            except (json.JSONDecodeError, UnicodeDecodeError):
                rec = None
            if _valid_record(rec, p.stem):
                done[p.stem] = rec
            else:
                p.unlink()
        return done

    def matching(self, records: dict[str, dict[str, Any]], tasks: Any) -> dict[str, dict[str, Any]]:
        """The records that belong to their task (same draw, controller, seed and inputs).

        A part that is whole but describes another run (edited by hand) is deleted, so the
        run is redone rather than mixed into the table.
        """
        by_id = {t.run_id: t for t in tasks}
        keep = {}
        for run_id, rec in records.items():
            t = by_id.get(run_id)
            same = t is not None and (
                rec["draw"] == t.draw
                and rec["controller"] == t.controller
                and rec["seed"] == t.seed
                and json.loads(json.dumps(t.inputs)) == rec["inputs"]
            )
            if same:
                keep[run_id] = rec
            else:
                with contextlib.suppress(FileNotFoundError):
                    self.part_path(run_id).unlink()
        return keep

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Write a consolidated file (``results.parquet`` ...) atomically; returns its path."""
        path = self.out / name
        path.parent.mkdir(parents=True, exist_ok=True)
        _atomic_write_bytes(path, data)
        return path
