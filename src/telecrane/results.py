"""Labelled simulation results and their storage in open formats.

A :class:`SimulationResult` is what :func:`telecrane.simulation.simulate` returns: the sampled
time series of one closed-loop run with the names and units of every column, the status of the
run (``"ok"`` or ``"diverged"``), and the fully resolved scenario that produced it (a plain dict,
:meth:`telecrane.scenario.Scenario.to_dict`), so that any number can be traced back to its
configuration.

Storage (:meth:`SimulationResult.save` / :meth:`SimulationResult.load`) writes one folder,
atomically (a temporary folder beside it, then a rename: an interruption leaves the old state or
nothing that loads):

``timeseries.parquet``
    one row per stored control sample, zstd-compressed; columns ``t``, the ten states
    ``phi, psi, q, s, theta`` and their rates with a ``_dot`` suffix, the inputs ``Mh, Fl, Fe``,
    then the controller's sliding variables ``e_phi, e_psi, e_q`` and the estimator output
    ``Lhat_phi, Lhat_psi, Lhat_q``. SI units, angles in rad; the unit and a description of
    every column are in the Parquet schema (field metadata ``unit``, ``description``, and the
    schema metadata key ``telecrane``).
``timeseries.csv``
    the same table for a person, on request (``formats=("parquet", "csv")``, ``telecrane
    simulate --csv``); 17 significant digits, so the round trip is exact.
``timeseries.nc``
    the :meth:`SimulationResult.to_xarray` dataset as NetCDF, on request (``"netcdf"``; needs
    the ``netcdf`` extra, xarray).
``scenario.json``
    the resolved scenario dict (``Infinity`` is written for an infinite time, as Python's
    ``json`` does, so that it round-trips through :meth:`telecrane.scenario.Scenario.from_dict`).
``result.json``
    written last: status, message, failure time, target ``ref``, engine, mode, wall time,
    sample count, names, units, the provenance (:func:`telecrane.provenance.provenance`) and the
    size and SHA-256 of every other file. :meth:`SimulationResult.load` refuses a folder whose
    files are missing, truncated or changed (:class:`ResultFileError`, a ``ConfigError``).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from telecrane import _result_io as rio
from telecrane._result_io import ResultFileError
from telecrane.crane.model import INPUT_NAMES, INPUT_UNITS, STATE_NAMES, STATE_UNITS

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr

__all__ = [
    "COLUMN_DESCRIPTIONS",
    "FORMATS",
    "INPUT_NAMES",
    "INPUT_UNITS",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "STATE_UNITS",
    "TIMESERIES_COLUMNS",
    "ResultFileError",
    "SimulationResult",
]

# The state and input names and units are the plant's (re-exported here for result readers).
#: Sliding variables e (25) of the actuated channels and the estimator output Lhat (46).
E_NAMES: tuple[str, ...] = ("e_phi", "e_psi", "e_q")
E_UNITS: tuple[str, ...] = ("rad/s^alpha", "rad/s^alpha", "m/s^alpha")
LHAT_NAMES: tuple[str, ...] = ("Lhat_phi", "Lhat_psi", "Lhat_q")
#: The lumped mismatch H that Lhat estimates (telecrane.mismatch), known in simulation.
H_NAMES: tuple[str, ...] = ("H_phi", "H_psi", "H_q")
H_UNITS: tuple[str, ...] = ("N m", "N m", "N")
LHAT_UNITS: tuple[str, ...] = ("N m", "N m", "N")
#: The outputs of the paper's Tables 3-4.
OUTPUT_NAMES: tuple[str, ...] = ("psi", "q", "s", "theta")
#: Every column of ``timeseries.csv``, in order.
TIMESERIES_COLUMNS: tuple[str, ...] = (
    "t", *STATE_NAMES, *INPUT_NAMES, *E_NAMES, *LHAT_NAMES, *H_NAMES,
)  # fmt: skip
_COLUMN_UNITS: tuple[str, ...] = (
    "s", *STATE_UNITS, *INPUT_UNITS, *E_UNITS, *LHAT_UNITS, *H_UNITS,
)  # fmt: skip
_Q_WORDS = (
    ("phi", "hoisting-drum angle (> 0 winds the rope in)"),
    ("psi", "boom luff angle above the horizontal"),
    ("q", "boom extension (top-section travel)"),
    ("s", "rope length from the boom tip to the payload"),
    ("theta", "payload swing from the vertical (> 0 outward)"),
)
#: A description of every column (the ``long_name`` of :meth:`SimulationResult.to_xarray`).
COLUMN_DESCRIPTIONS: Mapping[str, str] = MappingProxyType(
    {
        "t": "time since the start of the run",
        **{n: w for n, w in _Q_WORDS},
        **{f"{n}_dot": f"rate of the {w.split(' (')[0]}" for n, w in _Q_WORDS},
        "Mh": "drum torque (held over the sample)",
        "Fl": "luffing-cylinder force (held over the sample)",
        "Fe": "telescopic-cylinder force (held over the sample)",
        **{f"e_{n}": f"sliding variable e (25) of the {n} channel" for n in ("phi", "psi", "q")},
        **{
            f"Lhat_{n}": f"estimator output Lhat (46) of the {n} channel"
            for n in ("phi", "psi", "q")
        },
        **{
            f"H_{n}": f"lumped mismatch H of the {n} channel, what Lhat estimates "
            f"(telecrane.mismatch; NaN when not computed)"
            for n in ("phi", "psi", "q")
        },
    }
)
#: Files :meth:`SimulationResult.save` can write (``formats``), and their names.
FORMATS: Mapping[str, str] = MappingProxyType(
    {"parquet": "timeseries.parquet", "csv": "timeseries.csv", "netcdf": "timeseries.nc"}
)
#: The ``format`` tag of ``result.json`` (2: with sample count and checksums).
RESULT_FORMAT = "telecrane-result/2"

_STATUSES = ("ok", "diverged")


def _json_safe(value: Any) -> Any:
    """Replace non-finite floats by None so the JSON written is standard (RFC 8259)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


@dataclass(eq=False)
class SimulationResult:
    """The sampled time series of one closed-loop run, labelled.

    Row ``k`` of every array belongs to the control sample ``t_k = k Ts``: ``x[k]`` is the true
    plant state at ``t_k``, ``u[k]`` the input computed from the (noisy) measurement at ``t_k``
    and held on ``[t_k, t_k + Ts)`` (sampled mode), ``e[k]`` and ``Lhat[k]`` the controller's
    sliding variable (25) and estimator output (46) at that sample.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times [s].
    x : ndarray, shape (n, 10)
        States ``[phi, psi, q, s, theta, phi_dot, psi_dot, q_dot, s_dot, theta_dot]`` (SI, rad).
    u : ndarray, shape (n, 3)
        Inputs ``[Mh, Fl, Fe]`` [N m, N, N].
    ref : ndarray, shape (5,)
        The target ``qd = [phi_d, psi_d, q_d, s_d, theta_d]``.
    e : ndarray, shape (n, 3)
        Sliding variables of the actuated channels (NaN for controllers without one).
    Lhat : ndarray, shape (n, 3)
        Estimator output (zero for controllers without an estimator).
    H : ndarray, shape (n, 3), optional
        The lumped mismatch ``H = Jua Ua - Meq qa_ddot - L_nom`` that ``Lhat`` estimates, from
        the true plant at every sample (:mod:`telecrane.mismatch`; the simulator fills it; NaN
        when not given) [N m, N m, N].
    status : str
        ``"ok"`` or ``"diverged"``.
    message : str
        Human-readable account of the run; for a diverged run it names the time and the state.
    t_fail : float
        Time of the first sample that failed the divergence checks (NaN if none).
    scenario : dict
        The resolved scenario (:meth:`telecrane.scenario.Scenario.to_dict`).
    engine, mode : str
        Which engine (``"numpy"``, ``"compiled"``) and scheme (``"sampled"``, ``"continuous"``)
        produced the numbers.
    wall_time : float
        Wall-clock seconds of the simulation loop proper: from the first sample to the last,
        after the controller's set-up and any JIT compilation (NaN when unknown).
    setup_time : float
        Wall-clock seconds of everything else in the call: models, controller ``init`` /
        ``compile`` (e.g. the fast history's kernel approximation), JIT compilation or cache
        loading on first use in a process (NaN when unknown).
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    ref: np.ndarray
    e: np.ndarray
    Lhat: np.ndarray
    status: str = "ok"
    message: str = ""
    t_fail: float = float("nan")
    scenario: dict = field(default_factory=dict)
    engine: str = ""
    mode: str = ""
    wall_time: float = float("nan")
    setup_time: float = float("nan")
    H: np.ndarray | None = None

    #: Names of the state columns of ``x``, in order.
    names: ClassVar[tuple[str, ...]] = STATE_NAMES
    #: Unit of every column of :meth:`to_frame` (read-only).
    units: ClassVar[Mapping[str, str]] = MappingProxyType(
        dict(zip(TIMESERIES_COLUMNS, _COLUMN_UNITS))
    )

    def __post_init__(self) -> None:
        self.t = np.asarray(self.t, dtype=np.float64)
        n = self.t.shape[0]
        if self.H is None:
            self.H = np.full((n, 3), np.nan)
        for name, width in (("x", 10), ("u", 3), ("e", 3), ("Lhat", 3), ("H", 3)):
            arr = np.asarray(getattr(self, name), dtype=np.float64)
            if arr.shape != (n, width):
                raise ValueError(
                    f"SimulationResult.{name}: expected shape ({n}, {width}) to match t of "
                    f"length {n}, got {arr.shape}"
                )
            setattr(self, name, arr)
        self.ref = np.asarray(self.ref, dtype=np.float64)
        if self.ref.shape != (5,):
            raise ValueError(f"SimulationResult.ref: expected shape (5,), got {self.ref.shape}")
        if self.status not in _STATUSES:
            raise ValueError(
                f"SimulationResult.status: expected one of {_STATUSES}, got {self.status!r}"
            )

    # ----------------------------------------------------------------- views
    @property
    def ok(self) -> bool:
        """True when the run reached its end time without tripping a divergence check."""
        return self.status == "ok"

    @property
    def n(self) -> int:
        """Number of stored samples."""
        return int(self.t.shape[0])

    def output(self, name: str) -> np.ndarray:
        """Time series of one state by name (e.g. ``"psi"``, ``"s_dot"``)."""
        try:
            return self.x[:, STATE_NAMES.index(name)]
        except ValueError:
            raise KeyError(
                f"unknown state {name!r}; valid names: {', '.join(STATE_NAMES)}"
            ) from None

    def to_frame(self) -> pd.DataFrame:
        """The time series as a :class:`pandas.DataFrame` indexed by time ``t`` [s].

        Columns: those of ``timeseries.parquet`` after ``t`` (states, inputs, ``e_*``,
        ``Lhat_*``). ``frame.attrs["units"]`` and ``frame.attrs["descriptions"]`` give the unit
        and meaning of every column and of the index (``frame.reset_index()`` restores the
        ``t`` column).
        """
        import pandas as pd

        data = np.column_stack([self.x, self.u, self.e, self.Lhat, self.H])
        index = pd.Index(self.t, name="t")
        frame = pd.DataFrame(data, columns=list(TIMESERIES_COLUMNS[1:]), index=index)
        frame.attrs["units"] = dict(self.units)
        frame.attrs["descriptions"] = dict(COLUMN_DESCRIPTIONS)
        return frame

    def to_xarray(self) -> xr.Dataset:
        """The time series as an :class:`xarray.Dataset` along the dimension ``time``.

        One data variable per column (``phi``, ..., ``Lhat_q``) with CF-style ``units`` and
        ``long_name`` attributes; the coordinate ``time`` [s]; dataset attributes ``status``,
        ``message``, ``t_fail``, ``ref``, ``engine``, ``simulation_mode`` (the scheme), the wall
        times and the resolved ``scenario`` as a JSON string. Needs xarray (the ``netcdf``
        extra).
        """
        from telecrane._result_views import to_xarray

        return to_xarray(self)

    @classmethod
    def from_xarray(cls, ds: xr.Dataset) -> SimulationResult:
        """Rebuild a result from :meth:`to_xarray`'s dataset (e.g. a NetCDF file read back)."""
        from telecrane._result_views import from_xarray

        return from_xarray(cls, ds)

    def to_netcdf(self, path: str | Path) -> Path:
        """Write :meth:`to_xarray` to a NetCDF file (scipy's NetCDF3 writer, no C library)."""
        self.to_xarray().to_netcdf(path, engine="scipy", format="NETCDF3_64BIT")
        return Path(path)

    def _meta(self) -> dict:
        return {
            "format": RESULT_FORMAT,
            "status": self.status,
            "message": self.message,
            "t_fail": float(self.t_fail),
            "ref": [float(v) for v in self.ref],
            "engine": self.engine,
            "mode": self.mode,
            "wall_time": float(self.wall_time),
            "setup_time": float(self.setup_time),
            "n_samples": self.n,
            "store_every": int(self.scenario.get("store_every", 1) or 1),
            "columns": list(TIMESERIES_COLUMNS),
            "units": dict(self.units),
            "descriptions": dict(COLUMN_DESCRIPTIONS),
        }

    # --------------------------------------------------------------- storage
    def save(
        self,
        directory: str | Path,
        formats: tuple[str, ...] | list[str] = ("parquet",),
        *,
        extra_files: Mapping[str, Any] | None = None,
        command: list[str] | str | None = None,
    ) -> Path:
        """Write the result into ``directory`` atomically; return its path.

        Parameters
        ----------
        directory : path
            The result folder (created, with its parents, if needed). Files of another result
            in it are replaced; other files are kept. Refusing a non-empty folder is the
            caller's decision (the command line does it unless ``--force``).
        formats : sequence of {"parquet", "csv", "netcdf"}
            Time-series files to write (:data:`FORMATS`); at least one of ``parquet`` and
            ``csv`` (the ones :meth:`load` reads). Parquet (zstd) is the default; ``csv`` is
            for a person (about 4x larger, 17 digits); ``netcdf`` needs xarray.
        extra_files : mapping, optional
            More files of the same folder, committed and checksummed with it: ``{name: text}``,
            ``{name: bytes}`` or ``{name: callable(path)}`` that writes the file at ``path``
            (e.g. the command line's ``metrics.json`` and ``scenario.toml``).
        command : list of str or str, optional
            The command line for the provenance (default ``sys.argv``).

        Notes
        -----
        Everything is written into a temporary folder beside ``directory`` and committed by a
        rename (``result.json``, holding the size and SHA-256 of every other file, comes last),
        so an interruption leaves the old state or nothing that :meth:`load` accepts. Modes
        follow the umask.
        """
        from telecrane.outdir import staged_folder
        from telecrane.provenance import provenance

        fmts = _check_formats(formats)
        out = Path(directory)
        extra = dict(extra_files or {})
        for name in extra:
            if name in _OWN_FILES or "/" in str(name) or str(name).startswith("."):
                raise ValueError(f"SimulationResult.save: extra file name {name!r} not allowed")

        def write(tmp: Path) -> None:
            self._write_series(tmp, fmts)
            with open(tmp / "scenario.json", "w", encoding="utf-8") as fh:
                # Infinity is kept (e.g. a fault that never ends): Python's json reads it
                # back, so Scenario.from_dict(json.load(...)) round-trips exactly.
                json.dump(self.scenario, fh, indent=2)
            for name, content in extra.items():
                _write_extra(tmp / name, content)
            meta = self._meta()
            meta["provenance"] = provenance(command)
            meta["files"] = {
                p.name: rio.file_record(p) for p in sorted(tmp.iterdir()) if p.is_file()
            }
            text = json.dumps(_json_safe(meta), indent=2, allow_nan=False)
            with open(tmp / rio.COMMIT_FILE, "w", encoding="utf-8") as fh:
                fh.write(text + "\n")
                fh.flush()
                os.fsync(fh.fileno())

        if out.exists() and not out.is_dir():
            raise NotADirectoryError(f"{out}: exists and is not a folder; choose another folder")
        with staged_folder(out, last=(rio.COMMIT_FILE,)) as tmp:
            write(tmp)
        for fmt, name in FORMATS.items():
            if fmt not in fmts:  # a file of an earlier save: unlisted, so load ignores it
                (out / name).unlink(missing_ok=True)
        return out

    def _write_series(self, tmp: Path, fmts: tuple[str, ...]) -> None:
        cols = dict(zip(TIMESERIES_COLUMNS, _columns(self), strict=True))
        if "parquet" in fmts:
            rio.write_parquet(tmp / FORMATS["parquet"], cols, self.units, COLUMN_DESCRIPTIONS)
        if "csv" in fmts:
            self.to_frame().reset_index().to_csv(
                tmp / FORMATS["csv"], index=False, float_format="%.17g"
            )
        if "netcdf" in fmts:
            self.to_netcdf(tmp / FORMATS["netcdf"])

    @classmethod
    def load(cls, directory: str | Path) -> SimulationResult:
        """Read a result written by :meth:`save`, verified whole.

        ``result.json`` must be present and list the size and SHA-256 of every file; each must
        match, and the time series must hold ``n_samples`` rows with every column and the
        units of :attr:`units` (read back from the Parquet schema). The series comes from
        ``timeseries.parquet`` when saved, else ``timeseries.csv``.

        Raises
        ------
        FileNotFoundError
            No folder at ``directory``.
        ResultFileError
            (a :class:`~telecrane.errors.ConfigError`) one line naming the file that is
            missing, truncated, changed or malformed.
        """
        src = Path(directory)
        if not src.is_dir():
            raise FileNotFoundError(f"no result folder at {src}")
        meta = _read_meta(src)
        rio.verify_files(src, meta.get("files"))
        listed = meta["files"]
        if FORMATS["parquet"] in listed:
            path = src / FORMATS["parquet"]
            cols, pmeta = rio.read_parquet(path)
            if pmeta.get("units") != dict(cls.units):
                raise ResultFileError(
                    f"{path}: the units in its schema {pmeta.get('units')} differ from "
                    f"telecrane's {dict(cls.units)}; it was not written by this version."
                )
        elif FORMATS["csv"] in listed:
            path = src / FORMATS["csv"]
            cols = _read_csv(path)
        else:
            raise ResultFileError(f"{src / rio.COMMIT_FILE}: lists no time-series file.")
        missing = [c for c in TIMESERIES_COLUMNS if c not in cols]
        if missing:
            raise ResultFileError(f"{path}: the time series lacks the columns {missing}.")
        n = len(cols["t"])
        if n != meta.get("n_samples"):
            raise ResultFileError(
                f"{path}: {n} samples, but result.json records {meta.get('n_samples')}."
            )
        scenario = json.loads((src / "scenario.json").read_text(encoding="utf-8"))

        def _num(v):
            return float("nan") if v is None else float(v)

        def stack(names):
            return np.column_stack([cols[c] for c in names]) if n else np.empty((0, len(names)))

        try:
            return cls(
                t=np.asarray(cols["t"], dtype=np.float64),
                x=stack(STATE_NAMES),
                u=stack(INPUT_NAMES),
                ref=np.asarray(meta["ref"], dtype=float),
                e=stack(E_NAMES),
                Lhat=stack(LHAT_NAMES),
                H=stack(H_NAMES),
                status=meta["status"],
                message=meta.get("message", ""),
                t_fail=_num(meta.get("t_fail")),
                scenario=scenario,
                engine=meta.get("engine", ""),
                mode=meta.get("mode", ""),
                wall_time=_num(meta.get("wall_time")),
                setup_time=_num(meta.get("setup_time")),
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise ResultFileError(f"{src / rio.COMMIT_FILE}: malformed ({exc}).") from None

    # ------------------------------------------------------------------ repr
    def __repr__(self) -> str:
        name = self.scenario.get("name", "?") if isinstance(self.scenario, dict) else "?"
        t_last = self.t[-1] if self.n else float("nan")
        return f"<SimulationResult {name!r} {self.status}, n={self.n}, t=[0, {t_last:g}] s>"

    def _repr_html_(self) -> str:
        """Jupyter's view: status, message, metrics with units, the scenario summary."""
        from telecrane._result_views import repr_html

        return repr_html(self)


_OWN_FILES = (*FORMATS.values(), "scenario.json", rio.COMMIT_FILE)


def _columns(res: SimulationResult) -> list[np.ndarray]:
    """The 23 columns of the time series, in :data:`TIMESERIES_COLUMNS` order."""
    blocks = (res.x, res.u, res.e, res.Lhat, res.H)
    return [res.t, *(b[:, i] for b in blocks for i in range(b.shape[1]))]


def _check_formats(formats: Any) -> tuple[str, ...]:
    if isinstance(formats, str):
        formats = (formats,)
    fmts = tuple(formats)
    bad = [f for f in fmts if f not in FORMATS]
    if bad or not ({"parquet", "csv"} & set(fmts)):
        raise ValueError(
            f"SimulationResult.save: formats expected a subset of {list(FORMATS)} holding "
            f"'parquet' or 'csv', got {list(fmts)}."
        )
    return fmts


def _write_extra(path: Path, content: Any) -> None:
    if callable(content):
        content(path)
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(str(content), encoding="utf-8")


def _read_meta(src: Path) -> dict:
    path = src / rio.COMMIT_FILE
    if not path.is_file():
        raise ResultFileError(
            f"{path}: missing, so {src} is not a complete result (an interrupted save, or not "
            "written by SimulationResult.save). Re-run the simulation."
        )
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ResultFileError(f"{path}: not valid JSON ({exc}).") from None
    if not isinstance(meta, dict) or meta.get("format") != RESULT_FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise ResultFileError(
            f"{path}: expected format {RESULT_FORMAT!r} (with sample count and checksums), got "
            f"{got!r}; re-run the simulation with this version of telecrane."
        )
    return meta


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    import pandas as pd

    try:
        frame = pd.read_csv(path)  # pandas >= 2 parses 17-digit floats exactly
    except (ValueError, pd.errors.ParserError) as exc:
        raise ResultFileError(f"{path}: not a readable CSV time series ({exc}).") from None
    return {c: frame[c].to_numpy(dtype=np.float64) for c in frame.columns}
