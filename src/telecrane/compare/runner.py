"""The pure run functions of a comparison: ``f(config, seed) -> dict`` for the sweep engine.

:func:`run_with_deviations` runs one draw three times with the same plant and sensor-noise seed:
with wind and faults (the run whose metrics are reported), without faults and without either,
and adds the disturbance deviations Aw, Af (docs/model.md#item-27;
:func:`telecrane.metrics.disturbance_deviation`):

- ``Aw_<out> = max_{t >= t_w} |y_wind - y_none|`` with ``t_w`` the wind pulse's onset
  (the paper's 20 s),
- ``Af_<out> = max_{t >= t_f} |y_wind+faults - y_wind|`` with ``t_f`` the earliest fault
  onset (the paper's 25 s),

in deg for psi and theta and m for q and s; NaN when a run of the pair diverged.

For a controller with an estimator switched on (``use_estimator = true``) it also compares the
estimate ``Lhat`` with what it should learn, the lumped mismatch ``L = L_true - L_nom`` of
:mod:`telecrane.mismatch`, recorded by the simulator as ``result.H``, after the transient
(``t >= T_EST_FRACTION * t_end``), per channel ``Mh, Fl, Fe``:

- ``Lmis_rms_<u>`` and ``Lhat_rms_<u>``: RMS of L and of Lhat (N m or N),
- ``Lhat_err_<u> = RMS(Lhat - L) / RMS(L)`` (dimensionless; 0 is perfect tracking, 1 is as
  good as Lhat = 0).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from typing import Any

import numpy as np

__all__ = [
    "INPUTS",
    "T_EST_FRACTION",
    "estimator_metrics",
    "run_single",
    "run_with_deviations",
]

#: The estimator is judged on ``t >= T_EST_FRACTION * t_end`` (after the transient).
T_EST_FRACTION = 1.0 / 3.0
#: The actuated channels.
INPUTS = ("Mh", "Fl", "Fe")


def estimator_metrics(t: np.ndarray, lhat: np.ndarray, lmis: np.ndarray, t_from: float) -> dict:
    """RMS of the mismatch and of the estimate, and the relative tracking error, per channel.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Sample times [s].
    lhat, lmis : ndarray, shape (n, 3)
        Estimate and true lumped mismatch (N m, N, N).
    t_from : float
        Start of the judged window [s].
    """
    sel = t >= t_from
    out: dict[str, float] = {}
    for j, name in enumerate(INPUTS):
        a, b = lhat[sel, j], lmis[sel, j]
        if a.size == 0:
            out.update({f"Lmis_rms_{name}": math.nan, f"Lhat_rms_{name}": math.nan})
            out[f"Lhat_err_{name}"] = math.nan
            continue
        rms_l = float(np.sqrt(np.mean(b**2)))
        out[f"Lmis_rms_{name}"] = rms_l
        out[f"Lhat_rms_{name}"] = float(np.sqrt(np.mean(a**2)))
        err = float(np.sqrt(np.mean((a - b) ** 2)))
        out[f"Lhat_err_{name}"] = err / rms_l if rms_l > 0 else math.nan
    return out


def _simulate(config: dict, seed: int):
    from telecrane.scenario import Scenario
    from telecrane.simulation import simulate

    scn = dataclasses.replace(Scenario.from_dict(config), seed=int(seed))
    return simulate(scn), scn


def _metrics(res: Any, scn: Any, config: dict) -> dict[str, Any]:
    from telecrane.metrics import summary

    out: dict[str, Any] = dict(summary(res))
    out["status"] = res.status
    out["message"] = res.message
    out["t_fail"] = float(res.t_fail)
    if (config.get("controller") or {}).get("use_estimator") is True and res.ok:
        # res.H: the lumped mismatch the simulator records (telecrane.mismatch)
        out.update(estimator_metrics(res.t, res.Lhat, res.H, T_EST_FRACTION * scn.t_end))
    return out


def run_single(config: dict, seed: int) -> dict:
    """Run the draw once (its configuration as given) and return its metrics. Pure."""
    t0 = time.perf_counter()
    res, scn = _simulate(config, seed)
    out = _metrics(res, scn, config)
    out["wall_time"] = time.perf_counter() - t0
    out["seed"] = int(seed)
    return out


def run_with_deviations(config: dict, seed: int) -> dict:
    """Run the draw with wind and faults, without faults, and without both; add Aw and Af. Pure.

    The configuration must hold a wind pulse and faults (``base.disturbance = "wind+faults"``).
    """
    from telecrane.metrics import disturbance_deviation
    from telecrane.results import OUTPUT_NAMES

    t0 = time.perf_counter()
    if config.get("wind") is None or config.get("faults") is None:
        raise ValueError(
            "run_with_deviations: the configuration has no wind or no faults; Aw and Af need "
            "both (use deviations = false for other disturbances)."
        )
    res, scn = _simulate(config, seed)
    out = _metrics(res, scn, config)
    wind_only = copy.deepcopy(config)
    wind_only["faults"] = None
    calm = copy.deepcopy(wind_only)
    calm["wind"] = None
    res_w, _ = _simulate(wind_only, seed)
    res_n, _ = _simulate(calm, seed)
    t_w = float(config["wind"]["t_on"])
    t_f = float(min(config["faults"]["t_on"]))
    pairs = (("Aw", res_w, res_n, t_w), ("Af", res, res_w, t_f))
    for label, a, b, t_from in pairs:
        if a.ok and b.ok:
            dev = disturbance_deviation(a, b, t_from, label)
            for o in OUTPUT_NAMES:
                out[f"{label}_{o}"] = float(dev[o])
        else:
            for o in OUTPUT_NAMES:
                out[f"{label}_{o}"] = math.nan
    out["failed_wind_only"] = 0.0 if res_w.ok else 1.0
    out["failed_calm"] = 0.0 if res_n.ok else 1.0
    out["wall_time"] = time.perf_counter() - t0
    out["seed"] = int(seed)
    return out
