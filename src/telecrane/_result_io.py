"""File-level helpers of :mod:`telecrane.results`: checksums and labelled Parquet files.

Private: :meth:`telecrane.results.SimulationResult.save` / ``load`` are the public interface.
The atomic folder commit itself is :func:`telecrane.outdir.staged_folder` (one home for it).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from telecrane.errors import ConfigError

#: The file that commits a result folder (written last).
COMMIT_FILE = "result.json"
#: Key of the Parquet schema metadata entry holding units and descriptions.
PARQUET_META_KEY = b"telecrane"


class ResultFileError(ConfigError):
    """A result folder is missing, incomplete, corrupt or not a telecrane result."""


# ----------------------------------------------------------------------------- checksums
def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a file's bytes (read in 1 MiB blocks)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_record(path: Path) -> dict[str, Any]:
    """``{"bytes": size, "sha256": hex}`` of a written file (after an fsync)."""
    with open(path, "rb") as fh:
        os.fsync(fh.fileno())
    return {"bytes": path.stat().st_size, "sha256": sha256_file(path)}


def verify_files(src: Path, files: Any) -> None:
    """Check that every file listed in ``result.json`` is present, whole and unchanged."""
    if not isinstance(files, dict) or not files:
        raise ResultFileError(
            f"{src / COMMIT_FILE}: no 'files' table of sizes and checksums (written by an older "
            "telecrane, or edited by hand); the result cannot be vouched for. Re-run the "
            "simulation to write it again."
        )
    for name, rec in files.items():
        path = src / name
        if not isinstance(name, str) or "/" in name or name.startswith("."):
            raise ResultFileError(f"{src / COMMIT_FILE}: invalid file name {name!r} in 'files'.")
        if not path.is_file():
            raise ResultFileError(
                f"{path}: missing (listed in {COMMIT_FILE}); the result folder is incomplete. "
                "Re-run the simulation."
            )
        size = path.stat().st_size
        want = rec.get("bytes") if isinstance(rec, dict) else None
        if size != want:
            raise ResultFileError(
                f"{path}: {size} bytes, but {COMMIT_FILE} records {want} (truncated or "
                "replaced). Re-run the simulation."
            )
        if sha256_file(path) != rec.get("sha256"):
            raise ResultFileError(
                f"{path}: its SHA-256 does not match {COMMIT_FILE} (the file was changed after "
                "it was written). Re-run the simulation."
            )


# ----------------------------------------------------------------------------- Parquet
def write_parquet(
    path: Path,
    columns: Mapping[str, np.ndarray],
    units: Mapping[str, str],
    descriptions: Mapping[str, str],
) -> None:
    """One float64 column per name, zstd-compressed, units and descriptions in the metadata.

    Each field carries ``unit`` and ``description`` in its field metadata; the schema metadata
    key ``telecrane`` holds ``{"units": {...}, "descriptions": {...}}`` as JSON (what
    :func:`read_parquet` reads back). Byte-stream-split encoding roughly halves the size of
    float data under zstd (5.0 MB against 8.0 MB for a 45 s run at 1 ms, measured).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    fields = [
        pa.field(
            name,
            pa.float64(),
            metadata={b"unit": units[name].encode(), b"description": descriptions[name].encode()},
        )
        for name in columns
    ]
    meta = {"units": dict(units), "descriptions": dict(descriptions)}
    schema = pa.schema(fields, metadata={PARQUET_META_KEY: json.dumps(meta).encode()})
    arrays = [pa.array(np.ascontiguousarray(v, dtype=np.float64)) for v in columns.values()]
    table = pa.Table.from_arrays(arrays, schema=schema)
    pq.write_table(
        table, path, compression="zstd", use_dictionary=False, use_byte_stream_split=True
    )


def read_parquet(path: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Columns and the ``telecrane`` schema metadata of a file of :func:`write_parquet`."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        raise ResultFileError(f"{path}: not a readable Parquet file ({exc}).") from None
    raw = (table.schema.metadata or {}).get(PARQUET_META_KEY)
    meta = json.loads(raw) if raw else {}
    cols = {name: table.column(name).to_numpy() for name in table.column_names}
    return cols, meta
