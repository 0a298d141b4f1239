"""One run of a sweep, re-simulated so that it can be animated.

A sweep folder keeps the metrics of every run but no time series (a sweep of 400 runs of
45 000 samples would be gigabytes). What it does keep is enough to rebuild any run exactly:
``sweep.json`` holds the resolved base configuration of every controller (``bases``) and the
runner, and ``parts/<run_id>.json`` holds each run's draw, controller, seed and the value
written at every uncertain path (``inputs``). :func:`sweep_case` applies those values to the
base (:func:`telecrane.sweep.spec.apply_path`, as the sweep did), sets the seed and simulates,
so the worst case listed in ``worst_cases.csv`` can be looked at:
``telecrane animate SWEEP_DIR --draw 17 --controller smc --out worst.gif``.
"""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path
from typing import Any

from telecrane.errors import ConfigError

__all__ = ["SweepCase", "sweep_case"]


@dataclasses.dataclass(frozen=True)
class SweepCase:
    """A re-simulated sweep run and what the sweep recorded for it.

    Attributes
    ----------
    result : SimulationResult
        The new simulation.
    record : dict
        The sweep's part record (``run_id``, ``draw``, ``controller``, ``seed``, ``inputs``,
        ``outputs``, ``status``).
    """

    result: Any
    record: dict[str, Any]

    @property
    def label(self) -> str:
        """A title: the controller label, the draw and the folder's run id."""
        r = self.record
        return f"{r['controller']}, sweep draw {r['draw']} ({r['run_id']})"


def _meta(folder: Path) -> dict[str, Any]:
    try:
        meta = json.loads((folder / "sweep.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{folder / 'sweep.json'}: cannot be read ({exc}).") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("bases"), dict):
        raise ConfigError(
            f"{folder}: sweep.json holds no base configurations ('bases'; written by an older "
            "telecrane), so its runs cannot be rebuilt; re-run the sweep with this version."
        )
    return meta


def _records(folder: Path) -> list[dict[str, Any]]:
    out = []
    for p in sorted((folder / "parts").glob("*.json")):
        try:
            rec = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(rec, dict) and {"draw", "controller", "seed", "inputs"} <= set(rec):
            out.append(rec)
    return out


def sweep_case(folder: str | Path, draw: int, controller: str | None = None) -> SweepCase:
    """Rebuild run ``draw`` of ``controller`` of the sweep in ``folder`` and simulate it.

    Parameters
    ----------
    folder : path
        A sweep folder (``telecrane sweep SPEC --out DIR``).
    draw : int
        The draw index (``draw`` column of ``results.csv`` and ``worst_cases.csv``).
    controller : str, optional
        The controller label; may be omitted when the sweep has one controller.

    Raises
    ------
    ConfigError
        Not a sweep of the simulator's runner, an unknown controller or draw, or a folder
        without the base configurations; the message lists what is valid.
    """
    from telecrane.config.paths import assign as apply_path
    from telecrane.scenario import Scenario
    from telecrane.simulation import simulate
    from telecrane.sweep.spec import _DEFAULT_RUNNER

    src = Path(folder)
    meta = _meta(src)
    runner = (meta.get("spec") or {}).get("runner", _DEFAULT_RUNNER)
    if runner != _DEFAULT_RUNNER:
        raise ConfigError(
            f"{src}: the sweep ran {runner!r}, not the simulator ({_DEFAULT_RUNNER}); its runs "
            "are not simulations that can be animated."
        )
    bases: dict[str, Any] = meta["bases"]
    labels = sorted(bases)
    if controller is None:
        if len(labels) != 1:
            raise ConfigError(
                f"--controller: the sweep in {src} has {len(labels)} controllers; name one "
                f"of {', '.join(labels)}."
            )
        controller = labels[0]
    if controller not in bases:
        raise ConfigError(
            f"--controller: expected one of {', '.join(labels)} (the sweep's labels), got "
            f"{controller!r}."
        )
    recs = [r for r in _records(src) if r["controller"] == controller]
    match = [r for r in recs if r["draw"] == draw]
    if not match:
        draws = sorted(r["draw"] for r in recs)
        span = f"{draws[0]} to {draws[-1]}" if draws else "none finished"
        raise ConfigError(
            f"--draw: draw {draw} of {controller!r} is not in {src / 'parts'} (draws: {span})."
        )
    rec = match[0]
    cfg = copy.deepcopy(bases[controller])
    try:
        for path, value in rec["inputs"].items():
            apply_path(cfg, path, value)
        scn = dataclasses.replace(Scenario.from_dict(cfg), seed=int(rec["seed"]))
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"{src}: run {rec.get('run_id')} cannot be rebuilt ({exc}).") from None
    return SweepCase(simulate(scn), rec)
