"""Labelled simulation results and their storage in open formats.

A :class:`SimulationResult` is what :func:`telecrane.simulate.simulate` returns: the sampled
time series of one closed-loop run with the names and units of every column, the status of the
run (``"ok"`` or ``"diverged"``), and the fully resolved scenario that produced it (a plain dict,
:meth:`telecrane.scenario.Scenario.to_dict`), so that any number can be traced back to its
configuration.

Storage (:meth:`SimulationResult.save` / :meth:`SimulationResult.load`) writes, into one folder:

``timeseries.csv``
    one row per control sample; columns ``t``, the ten states ``phi, psi, q, s, theta`` and their
    rates with a ``_dot`` suffix, the inputs ``Mh, Fl, Fe``, then the controller's sliding
    variables ``e_phi, e_psi, e_q`` and the estimator output ``Lhat_phi, Lhat_psi, Lhat_q``.
    SI units, angles in rad; numbers are written with 17 significant digits so a round trip is
    exact. For a person (and a spreadsheet).
``timeseries.parquet``
    the same table for tools (written when pyarrow is importable; it is a dependency).
``result.json``
    status, message, failure time, target ``ref``, engine, mode, wall time, names and units.
``scenario.json``
    the resolved scenario dict (``Infinity`` is written for an infinite time, as Python's
    ``json`` does, so that it round-trips through :meth:`telecrane.scenario.Scenario.from_dict`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from telecrane.crane.model import INPUT_NAMES, INPUT_UNITS, STATE_NAMES, STATE_UNITS

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "INPUT_NAMES",
    "INPUT_UNITS",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "STATE_UNITS",
    "TIMESERIES_COLUMNS",
    "SimulationResult",
]

# The state and input names and units are the plant's (re-exported here for result readers).
#: Sliding variables e (25) of the actuated channels and the estimator output Lhat (46).
E_NAMES: tuple[str, ...] = ("e_phi", "e_psi", "e_q")
E_UNITS: tuple[str, ...] = ("rad/s^alpha", "rad/s^alpha", "m/s^alpha")
LHAT_NAMES: tuple[str, ...] = ("Lhat_phi", "Lhat_psi", "Lhat_q")
LHAT_UNITS: tuple[str, ...] = ("N m", "N m", "N")
#: The outputs of the paper's Tables 3-4.
OUTPUT_NAMES: tuple[str, ...] = ("psi", "q", "s", "theta")
#: Every column of ``timeseries.csv``, in order.
TIMESERIES_COLUMNS: tuple[str, ...] = ("t", *STATE_NAMES, *INPUT_NAMES, *E_NAMES, *LHAT_NAMES)
_COLUMN_UNITS: tuple[str, ...] = ("s", *STATE_UNITS, *INPUT_UNITS, *E_UNITS, *LHAT_UNITS)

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

    #: Names of the state columns of ``x``, in order.
    names: ClassVar[tuple[str, ...]] = STATE_NAMES
    #: Unit of every column of :meth:`to_frame` (read-only).
    units: ClassVar[Mapping[str, str]] = MappingProxyType(
        dict(zip(TIMESERIES_COLUMNS, _COLUMN_UNITS))
    )

    def __post_init__(self) -> None:
        self.t = np.asarray(self.t, dtype=np.float64)
        n = self.t.shape[0]
        for name, width in (("x", 10), ("u", 3), ("e", 3), ("Lhat", 3)):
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
        """The time series as a :class:`pandas.DataFrame` (columns of ``timeseries.csv``).

        The units are in ``frame.attrs["units"]``.
        """
        import pandas as pd

        data = np.column_stack([self.t, self.x, self.u, self.e, self.Lhat])
        frame = pd.DataFrame(data, columns=list(TIMESERIES_COLUMNS))
        frame.attrs["units"] = dict(self.units)
        return frame

    def _meta(self) -> dict:
        return {
            "status": self.status,
            "message": self.message,
            "t_fail": float(self.t_fail),
            "ref": [float(v) for v in self.ref],
            "engine": self.engine,
            "mode": self.mode,
            "wall_time": float(self.wall_time),
            "setup_time": float(self.setup_time),
            "n_samples": self.n,
            "columns": list(TIMESERIES_COLUMNS),
            "units": dict(self.units),
        }

    # --------------------------------------------------------------- storage
    def save(self, directory: str | Path, parquet: bool = True) -> Path:
        """Write the result into ``directory`` (created if needed); return its path.

        Files: ``timeseries.csv`` (17 significant digits: the round trip is exact),
        ``timeseries.parquet`` (if ``parquet``), ``result.json`` and ``scenario.json``.
        Existing files of these names are overwritten; refusing a non-empty folder is the
        caller's decision (the command line does it unless ``--force``).
        """
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        frame = self.to_frame()
        frame.to_csv(out / "timeseries.csv", index=False, float_format="%.17g")
        if parquet:
            frame.attrs = {}
            frame.to_parquet(out / "timeseries.parquet", index=False)
        with open(out / "result.json", "w", encoding="utf-8") as fh:
            json.dump(_json_safe(self._meta()), fh, indent=2, allow_nan=False)
        with open(out / "scenario.json", "w", encoding="utf-8") as fh:
            # Infinity is kept (e.g. a fault that never ends): Python's json reads it back, so
            # Scenario.from_dict(json.load(...)) round-trips exactly.
            json.dump(self.scenario, fh, indent=2)
        return out

    @classmethod
    def load(cls, directory: str | Path) -> SimulationResult:
        """Read a result written by :meth:`save`.

        The time series comes from ``timeseries.parquet`` when present, else from
        ``timeseries.csv``; a missing or malformed file raises with the path and what was
        expected.
        """
        import pandas as pd

        src = Path(directory)
        if not src.is_dir():
            raise FileNotFoundError(f"no result folder at {src}")
        pq = src / "timeseries.parquet"
        csv = src / "timeseries.csv"
        if pq.exists():
            frame = pd.read_parquet(pq)
        elif csv.exists():
            frame = pd.read_csv(csv)
        else:
            raise FileNotFoundError(f"{src}: expected timeseries.parquet or timeseries.csv")
        missing = [c for c in TIMESERIES_COLUMNS if c not in frame.columns]
        if missing:
            raise ValueError(f"{src}: the time series lacks the columns {missing}")
        meta_path = src / "result.json"
        meta = json.loads(meta_path.read_text(encoding="utf-8")) if meta_path.exists() else {}
        scn_path = src / "scenario.json"
        scenario = json.loads(scn_path.read_text(encoding="utf-8")) if scn_path.exists() else {}

        def _num(v):
            return float("nan") if v is None else float(v)

        ref = meta.get("ref")
        return cls(
            t=frame["t"].to_numpy(),
            x=frame[list(STATE_NAMES)].to_numpy(),
            u=frame[list(INPUT_NAMES)].to_numpy(),
            ref=np.full(5, np.nan) if ref is None else np.asarray(ref, dtype=float),
            e=frame[list(E_NAMES)].to_numpy(),
            Lhat=frame[list(LHAT_NAMES)].to_numpy(),
            status=meta.get("status", "ok"),
            message=meta.get("message", ""),
            t_fail=_num(meta.get("t_fail")),
            scenario=scenario,
            engine=meta.get("engine", ""),
            mode=meta.get("mode", ""),
            wall_time=_num(meta.get("wall_time")),
            setup_time=_num(meta.get("setup_time")),
        )

    def __repr__(self) -> str:
        name = self.scenario.get("name", "?") if isinstance(self.scenario, dict) else "?"
        t_last = self.t[-1] if self.n else float("nan")
        return (
            f"SimulationResult(name={name!r}, status={self.status!r}, n={self.n}, "
            f"t=[0, {t_last:g}] s, engine={self.engine!r}, mode={self.mode!r})"
        )
