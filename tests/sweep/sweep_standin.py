"""A small pure stand-in for ``run_case(config, seed) -> dict``, used to test the sweep machinery
without the crane simulator (which the real-run tests in test_real.py exercise).

A second-order system with mass ``plant.mp`` and damping ``plant.bp``, a controller gain
``controller.gain``, a wind amplitude ``wind.qw`` and seeded measurement noise; the metrics are
closed forms of the damped step response, so every value is reproducible to the last bit.
It reports ``status = "diverged"`` when the closed loop has negative damping, raises when
``wind.qw`` is exactly -1 (to exercise the ``error`` status) and sleeps ``sleep`` seconds
(for the interruption test).
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

BASE = {
    "name": "standin",
    "plant": {"mp": 300.0, "bp": 120.0},
    "wind": {"qw": 1.0, "t_on": 20.0},
    "controller": {"name": "a", "gain": 1.0},
    "t_end": 5.0,
    "sleep": 0.0,
    "tags": ["x", 3],
}


def run_case(config: dict, seed: int) -> dict:
    mp = config["plant"]["mp"]
    bp = config["plant"]["bp"]
    k = config["controller"]["gain"]
    qw = config["wind"]["qw"]
    if config.get("sleep"):
        time.sleep(config["sleep"])
    if qw == -1.0:
        raise RuntimeError("stand-in failure for qw = -1")
    log = os.environ.get("STANDIN_LOG")
    if log:  # one line per executed run: lets tests count re-executions across processes
        with Path(log).open("a") as fh:
            fh.write(f"{seed} {config['controller']['name']} {mp!r}\n")
    wn = math.sqrt(k * 1e5 / mp)
    zeta = (bp - 200.0 * (k - 1.0)) / (2.0 * math.sqrt(k * 1e5 * mp)) * 10.0
    if zeta <= 0:
        return {
            "status": "diverged",
            "message": f"negative damping zeta={zeta:.3f}",
            "t_fail": 1.0,
            "wall_time": 0.0,
        }
    zeta = min(zeta, 0.99)
    overshoot = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta * zeta))
    ts = 4.0 / (zeta * wn)
    noise = np.random.default_rng(seed).normal(0.0, 1e-3)
    return {
        "Mp_psi": overshoot,
        "ts_psi": ts,
        "ess_q": abs(noise) + 1e-4 * qw,
        "Aw_q": 0.01 * qw / k,
        "status": "ok",
        "message": "",
        "t_fail": float("nan"),
        "wall_time": 0.0,
    }
