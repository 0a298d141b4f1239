"""``telecrane simulate``: run one closed-loop case and write its time series and metrics.

Examples::

    telecrane simulate --controller nfoc --alpha 0.9 --disturbance wind+faults --out runs/a09
    telecrane simulate my_scenario.toml --out runs/mine --t-end 20

Writes into ``--out DIR``: ``timeseries.parquet`` (zstd; columns ``t``, ``phi, psi, q, s,
theta``, their rates with a ``_dot`` suffix, ``Mh, Fl, Fe``, then ``e_*`` and ``Lhat_*``; SI
units, angles in rad, units in the schema), ``timeseries.csv`` with ``--csv``, ``result.json``
(status, message, units, provenance, checksums of every file), ``metrics.json``,
and the resolved configuration ``scenario.json`` and ``scenario.toml``. A non-empty DIR is
refused unless ``--force``. The folder is checked before the run and the files are written into
a staged folder moved into place at the end, so Ctrl-C leaves nothing half-written. Exit
status (:mod:`telecrane.exit_codes`): 0 if the run reached its end, 1 if it diverged (the files
are written all the same), 2 for a usage, configuration or file-system error, 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

from telecrane.scenarios import shipped

#: Files this command writes (removed first under --force).
OUTPUT_FILES = (
    "timeseries.csv",
    "timeseries.nc",
    "timeseries.parquet",
    "result.json",
    "metrics.json",
    "scenario.json",
    "scenario.toml",
)


def add_case_options(p: argparse.ArgumentParser, disturbance_help: str = "") -> None:
    """``--controller``, ``--alpha``, ``--disturbance``: the paper case of a command.

    Shared by ``simulate``, ``export c`` and ``export fmu``; :func:`_build_scenario` reads them.
    """
    p.add_argument(
        "--controller",
        default=None,
        help="nfoc (default), nfoc-robust, foc, smc, pid or pid-stabilised",
    )
    p.add_argument("--alpha", type=float, default=None, help="fractional order, 0 < alpha <= 1")
    p.add_argument(
        "--disturbance",
        default=None,
        help=f"none (default), wind or wind+faults{disturbance_help}",
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "simulate",
        help="run one closed-loop case (paper scenario or a TOML file) and save its results",
        description=(
            "Run one closed-loop simulation of the Section 4.1 scenario (or of SCENARIO.toml) "
            "and write timeseries.csv/.parquet, metrics.json and the resolved scenario "
            "(scenario.json, scenario.toml) into --out DIR. Exit status 0: ok, 1: diverged, "
            "2: usage or configuration error."
        ),
        epilog="shipped scenarios (give the name instead of a file): " + ", ".join(shipped()),
    )
    p.add_argument(
        "scenario",
        nargs="?",
        default=None,
        metavar="SCENARIO.toml",
        help="a scenario file (telecrane.config.load_scenario); omit to use the paper's",
    )
    add_case_options(p)
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--t-end", dest="t_end", type=float, default=None, help="horizon [s] (45)")
    p.add_argument("--ts", dest="Ts", type=float, default=None, help="controller period [s] (1e-3)")
    p.add_argument("--substeps", type=int, default=None, help="RK4 steps per period (1)")
    p.add_argument(
        "--engine", default=None, help="compiled (default for sampled) or numpy (the reference)"
    )
    p.add_argument("--mode", default=None, help="sampled (default) or continuous (alpha = 1)")
    p.add_argument("--seed", type=int, default=None, help="sensor-noise seed (0)")
    p.add_argument(
        "--store-every",
        dest="store_every",
        type=int,
        default=None,
        metavar="N",
        help="keep every N-th sample only (long runs; the kept values are unchanged) (1)",
    )
    p.add_argument(
        "--csv", action="store_true", help="also write timeseries.csv (Parquet is always written)"
    )
    p.add_argument(
        "--netcdf",
        action="store_true",
        help="also write timeseries.nc (needs the netcdf extra: pip install 'telecrane[netcdf]')",
    )
    p.add_argument(
        "--max-memory",
        dest="max_memory",
        default=None,
        metavar="SIZE",
        help="refuse runs estimated above SIZE, e.g. 8GiB ($TELECRANE_MAX_MEMORY, else 2GiB)",
    )
    p.add_argument(
        "--force", action="store_true", help="overwrite the output files in a non-empty DIR"
    )
    p.set_defaults(func=run)


def _valid(name: str, value: Any, choices: tuple[str, ...]) -> None:
    from telecrane.errors import ConfigError

    if value is not None and value not in choices:
        raise ConfigError(f"--{name}: expected one of {', '.join(choices)}, got {value!r}.")


def _build_scenario(args: argparse.Namespace):
    from telecrane.controllers import CONTROLLERS
    from telecrane.errors import ConfigError
    from telecrane.scenario import DISTURBANCES, MODES, paper_scenario
    from telecrane.simulation import ENGINES

    _valid("controller", args.controller, CONTROLLERS)
    _valid("disturbance", args.disturbance, DISTURBANCES)
    _valid("engine", args.engine, ENGINES)
    _valid("mode", args.mode, MODES)
    if args.alpha is not None and not (math.isfinite(args.alpha) and 0 < args.alpha <= 1):
        raise ConfigError(
            f"--alpha: expected 0 < alpha <= 1 (the paper uses 0.9, 0.95, 1), got {args.alpha!r}."
        )
    if args.Ts is not None and not (math.isfinite(args.Ts) and args.Ts > 0):
        raise ConfigError(f"--ts: expected a controller period > 0 s (e.g. 1e-3), got {args.Ts!r}.")
    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise ConfigError(f"--t-end: expected a horizon > 0 s, got {args.t_end!r}.")
    if args.substeps is not None and args.substeps < 1:
        raise ConfigError(f"--substeps: expected an integer >= 1, got {args.substeps!r}.")

    overrides = {
        k: getattr(args, k)
        for k in ("t_end", "Ts", "substeps", "mode", "seed", "store_every")
        if getattr(args, k) is not None
    }
    if args.scenario is not None:
        given = [
            f"--{n}" for n in ("controller", "alpha", "disturbance") if getattr(args, n) is not None
        ]
        if given:
            raise ConfigError(
                f"{' and '.join(given)} cannot be combined with a scenario file "
                f"({args.scenario}); set them in the file ([preset] table) instead."
            )
        from telecrane.config import load_scenario

        scn = load_scenario(args.scenario)
        if overrides:
            try:
                scn = dataclasses.replace(scn, **overrides)
            except ConfigError as exc:
                raise ConfigError(f"command-line override: {exc}") from None
        return scn
    controller = args.controller or "nfoc"
    if args.alpha is not None and args.alpha != 1:
        from telecrane.controllers import make_config

        if not hasattr(make_config(controller), "alpha"):
            raise ConfigError(
                f"--alpha: controller {controller!r} is integer-order; only nfoc and foc take "
                f"an alpha (got --alpha {args.alpha})."
            )
    return paper_scenario(
        controller=controller,
        alpha=args.alpha,
        disturbance=args.disturbance or "none",
        **overrides,
    )


def _prepare_out(out: Path, force: bool) -> None:
    """Check ``--out`` before the run (nothing is created or deleted here)."""
    from telecrane.outdir import check_writable, is_empty

    check_writable(out, "--out")
    if not is_empty(out) and not force:
        raise FileExistsError(
            f"--out {out}: the folder is not empty; choose another folder or pass --force "
            "to overwrite its result files"
        )


def _write_outputs(res, scn, out: Path, formats: tuple[str, ...] = ("parquet",)) -> None:
    """Write every output file into ``out`` in one atomic commit (:meth:`SimulationResult.save`).

    ``metrics.json`` and ``scenario.toml`` go in as extra files of the same commit, so Ctrl-C
    or an error while writing leaves ``out`` as it was (no header-only CSV, no folder
    without result.json). Under ``--force`` the old result files are replaced and other files
    of ``out`` are left alone.
    """
    doc = json.dumps(_metrics_doc(res), indent=2, allow_nan=False)
    res.save(
        out,
        formats=formats,
        extra_files={
            "metrics.json": doc,
            "scenario.toml": lambda path: _write_toml(scn, path),
        },
    )


def _finite_or_none(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def _metrics_doc(res) -> dict[str, Any]:
    from telecrane import metrics

    doc: dict[str, Any] = {
        "status": res.status,
        "message": res.message,
        "t_fail": _finite_or_none(res.t_fail),
        "engine": res.engine,
        "mode": res.mode,
        "wall_time": res.wall_time,
        "setup_time": res.setup_time,
        "note": "non-finite values (e.g. ts = inf: not settled) are written as null",
    }
    flat = metrics.summary(res)
    doc["metrics"] = {k: _finite_or_none(v) for k, v in flat.items()}
    if res.ok:
        om = metrics.output_metrics(res)
        im = metrics.input_metrics(res)
        doc["outputs"] = {
            m: {o: _finite_or_none(float(om.loc[m, o])) for o in om.columns} for m in om.index
        }
        doc["inputs"] = {
            m: {i: _finite_or_none(float(im.loc[m, i])) for i in im.columns} for m in im.index
        }
        doc["units"] = {**om.attrs["units"], **im.attrs["units"]}
    doc["definitions"] = dict(metrics.DEFINITIONS)
    return doc


def _write_toml(scn, path: Path) -> None:
    from telecrane.config import dump_scenario

    dump_scenario(scn, path, description=f"resolved scenario of `telecrane simulate` ({scn.name})")


def run(args: argparse.Namespace) -> int:
    from telecrane import metrics
    from telecrane.errors import ConfigError
    from telecrane.simulation import simulate

    scn = _build_scenario(args)
    if scn.mode == "continuous" and args.engine == "compiled":
        # checked before the output folder is made, so a refused run leaves nothing behind
        raise ConfigError(
            "--engine compiled: the continuous mode runs on the NumPy engine only (the "
            "controllers' continuous forms are NumPy functions); omit --engine or pass numpy."
        )
    notes = []
    if args.seed is not None and not bool((scn.sensor_noise.std > 0).any()):
        notes.append(
            f"--seed {args.seed} has no effect: the scenario has no sensor noise (the seed "
            "only draws the noise of sensor_noise)"
        )
    formats = ("parquet", *(["csv"] if args.csv else []), *(["netcdf"] if args.netcdf else []))
    if args.netcdf:
        from telecrane._result_views import import_xarray

        try:
            import_xarray()  # before the run, not after it
        except ImportError as exc:
            raise ConfigError(f"--netcdf: {exc}") from None
    out = Path(args.out)
    _prepare_out(out, args.force)
    res = simulate(scn, engine=args.engine, max_memory=args.max_memory)
    _write_outputs(res, scn, out, formats)

    print(f"telecrane simulate: {scn.name}: {res.status} ({res.message})")
    print(
        f"  engine {res.engine}, mode {res.mode}, Ts {scn.Ts:g} s, substeps {scn.substeps}, "
        f"t_end {scn.t_end:g} s, loop {res.wall_time:.3f} s (+ {res.setup_time:.3f} s set-up)"
    )
    if res.ok:
        print(metrics.format_table(metrics.output_metrics(res)))
    files = [f for f in OUTPUT_FILES if (out / f).exists()]
    print(f"  wrote {', '.join(files)} to {out}")
    for note in notes:
        print(f"  note: {note}")
    return 0 if res.ok else 1
