"""The driver: :func:`simulate` one scenario, :func:`run_case` for sweeps and tuning."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from telecrane.budget import check_run
from telecrane.errors import ConfigError
from telecrane.results import SimulationResult
from telecrane.scenario import Scenario
from telecrane.simulation.buffers import EngineRun, n_stored, trim
from telecrane.simulation.compiled import run_sampled_compiled
from telecrane.simulation.divergence import Divergence, run_message
from telecrane.simulation.numpy_engine import run_continuous, run_sampled_numpy
from telecrane.simulation.prepared import Prepared, prepare

__all__ = ["ENGINES", "run_case", "simulate"]

#: Engines of :func:`simulate`.
ENGINES = ("compiled", "numpy")


def _check_engine(scn: Scenario, engine: str | None) -> str:
    """The engine to use (``None`` -> the mode's default), or a ConfigError that says why not."""
    if engine is None:
        engine = "compiled" if scn.mode == "sampled" else "numpy"
    if engine not in ENGINES:
        raise ConfigError(f"simulate: engine expected one of {list(ENGINES)}, got {engine!r}.")
    if scn.mode == "continuous" and engine == "compiled":
        raise ConfigError(
            "simulate: the continuous mode runs on the NumPy engine only (the controllers' "
            "continuous forms are NumPy functions); pass engine='numpy' or engine=None."
        )
    return engine


def simulate(
    scn: Scenario,
    engine: str | None = None,
    *,
    max_memory: int | str | None = None,
    mismatch: bool = True,
) -> SimulationResult:
    """Run one closed-loop scenario and return its labelled result.

    Parameters
    ----------
    scn : Scenario
        The fully resolved run (:func:`telecrane.scenario.paper_scenario` builds the paper's).
    engine : {"compiled", "numpy"} or None
        ``"compiled"``: the fused numba loop (sampled mode only). ``"numpy"``: the readable
        reference loop. None (default): ``"compiled"`` for ``mode="sampled"``, ``"numpy"`` for
        ``mode="continuous"`` (the only engine of that mode).
    max_memory : int, str or None
        Refuse the run (:class:`telecrane.budget.RunTooLargeError`, before anything is
        allocated) when its estimated memory exceeds this many bytes (or a size such as
        ``"8GiB"``). None: ``$TELECRANE_MAX_MEMORY``, else 2 GiB. ``scn.store_every`` keeps every
        N-th sample only, for long runs.
    mismatch : bool
        Fill ``result.H``, the lumped mismatch that ``Lhat`` estimates
        (:mod:`telecrane.mismatch`, one compiled pass over the samples, about 7 % of a run);
        False leaves it NaN, for callers that keep only metrics (:func:`run_case`).

    Returns
    -------
    SimulationResult
        ``status="diverged"`` (not an exception) if a divergence check tripped; the samples
        before it are kept and ``message`` names the time and the state.
    """
    if not isinstance(scn, Scenario):
        raise ConfigError(
            f"simulate: expected a telecrane.scenario.Scenario, got {type(scn).__name__}; build "
            "one with paper_scenario(...) or Scenario.from_dict(...)."
        )
    engine = _check_engine(scn, engine)
    check_run(scn, engine, max_memory)
    st = prepare(scn)
    t0 = time.perf_counter()
    if scn.mode == "continuous":
        run = run_continuous(st)
    elif engine == "numpy":
        run = run_sampled_numpy(st)
    else:
        run = run_sampled_compiled(st)
    total = time.perf_counter() - t0
    return _result(st, run, engine, total, mismatch)


def _result(
    st: Prepared, run: EngineRun, engine: str, total: float, mismatch: bool
) -> SimulationResult:
    """The labelled result of an engine's run (trimmed at a divergence)."""
    scn = st.scn
    if run.code == Divergence.OK:
        status, message, t_fail = "ok", f"reached t_end = {scn.t_end:g} s", math.nan
        keep = n_stored(st.n, scn.store_every)
    else:
        t_fail = run.k_fail * scn.Ts
        keep = n_stored(run.k_fail, scn.store_every)
        u_bad = "non-finite" if run.code == Divergence.NONFINITE_U else None
        status = "diverged"
        x_fail = np.asarray(run.x_fail)
        message = run_message(run.code, t_fail, x_fail, scn.bounds, u_bad, run.extra)
    out = run.out
    t_k, x_k, u_k = trim(out.t, keep), trim(out.x, keep), trim(out.u, keep)
    H = None  # NaN in the result
    if mismatch and t_k.shape[0]:
        from telecrane.mismatch import mismatch_along

        H = mismatch_along(scn, t_k, x_k, u_k)
    return SimulationResult(
        t=t_k,
        x=x_k,
        u=u_k,
        ref=st.ref,
        e=out.info[:keep, :3].copy(),
        Lhat=out.info[:keep, 3:].copy(),
        H=H,
        status=status,
        message=message,
        t_fail=t_fail,
        scenario=scn.to_dict(),
        engine=engine,
        mode=scn.mode,
        wall_time=run.wall,
        setup_time=total - run.wall,
    )


def run_case(config: dict, seed: int) -> dict[str, object]:
    """Run one scenario given as a dict and return a flat dict of its metrics. Pure.

    Builds the scenario with :meth:`Scenario.from_dict` (strict), sets its sensor-noise seed,
    runs it on the compiled engine (NumPy for the continuous mode) and returns
    :func:`telecrane.metrics.summary` (``Mp_psi``, ``ts_q``, ``ess_s``, ``IAE_theta``, ...; NaN
    for a diverged run) plus ``status``, ``message``, ``t_fail`` (NaN when ok), ``wall_time``
    (seconds of the whole ``simulate`` call, set-up and any JIT/cache load included) and
    ``seed``. The sweep helper maps this function over draws.
    """
    from telecrane.metrics import summary

    scn = Scenario.from_dict(config)
    scn = dataclasses.replace(scn, seed=int(seed))
    t0 = time.perf_counter()
    res = simulate(scn, mismatch=False)  # only metrics are returned
    wall = time.perf_counter() - t0
    out: dict[str, object] = dict(summary(res))
    out["status"] = res.status
    out["message"] = res.message
    out["t_fail"] = float(res.t_fail)
    out["wall_time"] = wall
    out["seed"] = int(seed)
    return out
