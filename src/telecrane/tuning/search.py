"""The search of :func:`tune`: optimisers on the unit box, the budget, the history.

Search coordinates: every parameter is mapped to ``z in [0, 1]``, linearly in the value or in
its logarithm; the optimisers work on that unit box. Methods:

``"differential_evolution"``
    :func:`scipy.optimize.differential_evolution` with ``polish=False``,
    ``updating="deferred"``, ``tol=atol=0`` (the whole budget is used) and an explicit initial
    population: a Latin hypercube of ``popsize`` points (seeded) whose first row is replaced by
    the baseline gains (clipped into the box), so the result is never worse than the baseline
    point when it lies in the box. ``maxiter = budget // popsize - 1``. Candidates of a
    generation are evaluated through an ordered map (:class:`telecrane.execution.Mapper`: a
    process pool when ``workers > 1``), so ``workers=1`` and ``workers=N`` give identical
    histories.
``"nelder-mead"``
    :func:`scipy.optimize.minimize` (Nelder-Mead with the unit-box bounds) started at the
    baseline gains with an initial simplex of edge 0.15; serial (``workers`` must be 1).
``"random"``
    ``budget`` uniform points of the unit box from ``numpy.random.default_rng(seed)``.

``budget`` counts the evaluations the optimiser requests (history rows of phase ``"search"``);
the baseline evaluation comes on top. Search points are rounded to 1e-12 in ``z``; a point
requested twice is served from a cache (column ``cached``); the search stops hard at ``budget``
rows. Everything is deterministic for a given seed (the simulations are bit-reproducible); only
the ``wall_time`` column varies.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from telecrane.errors import ConfigError
from telecrane.execution import Mapper
from telecrane.tuning.problem import Objective, TuningProblem
from telecrane.tuning.result import TuningResult
from telecrane.tuning.scoring import baseline_scales

if TYPE_CHECKING:  # pragma: no cover
    from numpy.typing import ArrayLike

__all__ = ["METHODS", "tune"]

#: Optimisers of :func:`tune`.
METHODS = ("differential_evolution", "nelder-mead", "random")

#: An ordered map ``mapper(fn, items) -> [fn(x) for x in items]`` (serial or a pool).
MapFn = Callable[[Callable[[Any], Any], Sequence[Any]], list[Any]]


def _snap(z: ArrayLike) -> np.ndarray:
    """A search point clipped to the unit box and rounded to 1e-12 (so that points equal up to
    rounding, e.g. scipy's rescaling of an initial population, share one cache entry)."""
    return np.round(np.clip(np.asarray(z, dtype=float), 0.0, 1.0), 12)


class _BudgetSpent(Exception):
    """Raised inside the optimiser when the evaluation budget is used up."""


class _Evaluator:
    """Picklable ``z -> record`` map for the process pool."""

    def __init__(self, problem: TuningProblem, scales: Mapping[str, float] | None) -> None:
        self.problem = problem
        self.scales = scales

    def values(self, z: Sequence[float]) -> dict[str, float]:
        return {p.path: p.from_unit(zi) for p, zi in zip(self.problem.parameters, z)}

    def __call__(self, z: Sequence[float]) -> dict[str, Any]:
        return self.problem.evaluate(self.values(z), self.scales)


class _Driver:
    """Evaluates batches of unit-box points, keeps the history and enforces the budget."""

    def __init__(self, evaluator: _Evaluator, budget: int, mapper: MapFn) -> None:
        self.evaluator = evaluator
        self.budget = budget
        self.mapper = mapper
        self.rows: list[dict[str, Any]] = []
        self.cache: dict[bytes, dict[str, Any]] = {}

    @staticmethod
    def _key(z: np.ndarray) -> bytes:
        return np.ascontiguousarray(z, dtype=np.float64).tobytes()

    def add(self, rec: dict[str, Any], phase: str, cached: bool) -> None:
        row = {"eval": len(self.rows), "phase": phase, "cached": cached}
        row.update(rec)
        if cached:
            row["wall_time"] = 0.0
        self.rows.append(row)

    def n_search(self) -> int:
        return sum(1 for r in self.rows if r["phase"] == "search")

    def batch(self, Z: Sequence[np.ndarray], phase: str = "search") -> list[float]:
        """Evaluate the points (fresh ones through the map), add their rows, return J."""
        Z = [_snap(z) for z in Z]
        stop = False
        if phase == "search":
            left = self.budget - self.n_search()
            if len(Z) > left:
                Z, stop = Z[: max(left, 0)], True
        keys = [self._key(z) for z in Z]
        fresh: dict[bytes, np.ndarray] = {}
        for k, z in zip(keys, Z):
            if k not in self.cache and k not in fresh:
                fresh[k] = z
        if fresh:
            recs = self.mapper(self.evaluator, [tuple(float(a) for a in z) for z in fresh.values()])
            for k, rec in zip(list(fresh), recs):
                self.cache[k] = rec
        out = []
        for k in keys:
            self.add(self.cache[k], phase, cached=k not in fresh)
            fresh.pop(k, None)
            out.append(float(self.cache[k]["objective"]))
        if stop:
            raise _BudgetSpent
        return out

    def objective_of(self, z: np.ndarray) -> float:
        """The cached objective of a point already evaluated in a batch."""
        return float(self.cache[self._key(_snap(z))]["objective"])


def _rng_kw(fn: Callable, seed: int) -> dict[str, Any]:
    """``rng=`` (scipy >= 1.15) or ``seed=`` (older scipy): the same seeded Generator."""
    import inspect

    key = "rng" if "rng" in inspect.signature(fn).parameters else "seed"
    return {key: np.random.default_rng(seed)}


def _lhs(d: int, n: int, seed: int) -> np.ndarray:
    """A seeded Latin hypercube of n points in [0, 1]^d (the initial population)."""
    from scipy.stats import qmc

    return qmc.LatinHypercube(d=d, **_rng_kw(qmc.LatinHypercube, seed)).random(n)


def _check_int(name: str, v: object, minimum: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < minimum:
        raise ConfigError(f"tune: {name} expected an integer >= {minimum}, got {v!r}.")
    return int(v)


def _check_tune(
    problem: TuningProblem,
    method: str,
    budget: int,
    seed: int,
    workers: int,
    popsize: int | None,
) -> tuple[int, int, int, int | None]:
    """Validate the arguments of :func:`tune`; return budget, seed, workers and the DE popsize."""
    if not isinstance(problem, TuningProblem):
        raise ConfigError(f"tune: expected a TuningProblem, got {problem!r}.")
    if method not in METHODS:
        raise ConfigError(f"tune: method expected one of {list(METHODS)}, got {method!r}.")
    budget = _check_int("budget", budget, 1)
    seed = _check_int("seed", seed, 0)
    workers = _check_int("workers", workers, 1)
    if method == "nelder-mead" and workers != 1:
        raise ConfigError(
            "tune: nelder-mead evaluates one point at a time, so workers must be 1 (got "
            f"{workers}); use differential_evolution or random for a process pool."
        )
    if popsize is not None and method != "differential_evolution":
        raise ConfigError(
            f"tune: popsize (= {popsize!r}) applies to method 'differential_evolution' only; "
            f"method {method!r} would ignore it. Drop popsize or use differential_evolution."
        )
    if method == "nelder-mead" and seed != 0:
        raise ConfigError(
            f"tune: seed (= {seed}) applies to methods 'differential_evolution' and 'random' "
            "only; nelder-mead is deterministic (it starts at the baseline gains) and would "
            "ignore it. Drop the seed or use another method."
        )
    if method != "differential_evolution":
        return budget, seed, workers, None
    n = len(problem.parameters)
    npop = popsize if popsize is not None else max(5, min(4 * n, budget // 4))
    npop = _check_int("popsize", npop, 5)
    if budget < 2 * npop:
        raise ConfigError(
            f"tune: differential_evolution needs budget >= 2 * popsize = {2 * npop} (one "
            f"initial population and one generation), got budget = {budget}; raise the "
            "budget or lower popsize (>= 5)."
        )
    return budget, seed, workers, npop


def _start(problem: TuningProblem, notes: list[str]) -> tuple[dict[str, float], np.ndarray, bool]:
    """The baseline gains, their search point clipped into the box, and whether it was inside."""
    base_vals = problem.baseline_values()
    z0_raw = np.array([p.to_unit(base_vals[p.path]) for p in problem.parameters])
    z0 = np.clip(z0_raw, 0.0, 1.0)
    if np.any(z0 != z0_raw):
        outside = [p.path for p, a, b in zip(problem.parameters, z0, z0_raw) if a != b]
        notes.append(
            f"baseline gains outside the box for {outside}: the baseline is evaluated at its "
            "true values; the search starts from them clipped into the box."
        )
    return base_vals, z0, bool(np.array_equal(z0, z0_raw))


def _differential_evolution(drv: _Driver, z0: np.ndarray, seed: int, npop: int) -> None:
    import scipy.optimize

    n = z0.size
    maxiter = drv.budget // npop - 1
    init = _lhs(n, npop, seed)
    init[0] = z0

    def de_map(func: Callable[[np.ndarray], float], iterable: Iterable[Any]) -> list[float]:
        pts = [np.asarray(x, dtype=float) for x in iterable]
        drv.batch(pts)
        return [func(x) for x in pts]

    try:
        scipy.optimize.differential_evolution(
            drv.objective_of,
            bounds=[(0.0, 1.0)] * n,
            maxiter=maxiter,
            popsize=npop,
            init=init,
            tol=0.0,
            atol=0.0,
            polish=False,
            updating="deferred",
            workers=de_map,
            **_rng_kw(scipy.optimize.differential_evolution, seed),
        )
    except _BudgetSpent:
        pass


def _nelder_mead(drv: _Driver, z0: np.ndarray, notes: list[str]) -> None:
    import scipy.optimize

    n = z0.size
    simplex = [z0.copy()]
    for i in range(n):
        v = z0.copy()
        v[i] = v[i] + 0.15 if v[i] + 0.15 <= 1.0 else v[i] - 0.15
        simplex.append(v)

    def nm_f(z: np.ndarray) -> float:
        return drv.batch([z])[0]

    try:
        scipy.optimize.minimize(
            nm_f,
            z0,
            method="Nelder-Mead",
            bounds=[(0.0, 1.0)] * n,
            options={
                "maxfev": drv.budget,
                "initial_simplex": np.array(simplex),
                "xatol": 1e-6,
                "fatol": 0.0,
            },
        )
    except _BudgetSpent:
        pass
    if drv.n_search() < drv.budget:
        notes.append(f"nelder-mead converged after {drv.n_search()} of {drv.budget} evaluations.")


def _random(drv: _Driver, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    try:
        drv.batch(list(rng.random((drv.budget, n))))
    except _BudgetSpent:  # pragma: no cover - exactly budget points
        pass


def tune(
    problem: TuningProblem,
    method: str = "differential_evolution",
    budget: int = 100,
    seed: int = 0,
    workers: int = 1,
    popsize: int | None = None,
) -> TuningResult:
    """Minimise the problem's objective over its parameter box.

    Parameters
    ----------
    problem
        The :class:`TuningProblem`.
    method
        ``"differential_evolution"``, ``"nelder-mead"`` or ``"random"`` (module docstring).
    budget
        Number of evaluations the optimiser may request (the baseline evaluation is extra).
    seed
        Seed of the search (initial population, mutations, random points). Same seed, same
        history (except ``wall_time``). Nelder-Mead is deterministic: a seed other than 0 is a
        ConfigError there (it would be ignored).
    workers
        1: evaluate in this process; N > 1: a process pool of N (differential evolution and
        random search; Nelder-Mead is serial and needs 1), :class:`telecrane.execution.Mapper`.
    popsize
        Differential evolution's population (absolute number of points, >= 5); default
        ``max(5, min(4 * n_parameters, budget // 4))``. Given with another method it is a
        ConfigError (it would be ignored).

    Returns
    -------
    TuningResult
    """
    budget, seed, workers, npop = _check_tune(problem, method, budget, seed, workers, popsize)
    notes: list[str] = []
    base_vals, z0, inside = _start(problem, notes)

    # the baseline, at its true (unclipped) values; scales from it when normalising
    base_raw = problem.measure(base_vals)
    scales: dict[str, float] = {}
    obj = problem.objective
    if isinstance(obj, Objective) and obj.normalize == "baseline":
        scales, more = baseline_scales(obj, base_raw)
        notes.extend(more)
    base_rec = problem.score(base_raw, scales or None)

    with Mapper(workers) as mapper:
        drv = _Driver(_Evaluator(problem, scales or None), budget, mapper)
        drv.add(base_rec, "baseline", cached=False)
        if inside:
            drv.cache[drv._key(_snap(z0))] = base_rec
        if method == "differential_evolution":
            assert npop is not None  # _check_tune gives the population for this method
            _differential_evolution(drv, z0, seed, npop)
        elif method == "nelder-mead":
            _nelder_mead(drv, z0, notes)
        else:
            _random(drv, z0.size, seed)
    return _result(problem, drv, base_rec, base_vals, method, seed, scales, notes)


def _result(
    problem: TuningProblem,
    drv: _Driver,
    base_rec: Mapping[str, Any],
    base_vals: Mapping[str, float],
    method: str,
    seed: int,
    scales: Mapping[str, float],
    notes: list[str],
) -> TuningResult:
    """The :class:`TuningResult` of a finished search (history, best point, improvement)."""
    import pandas as pd

    hist = pd.DataFrame(drv.rows).set_index("eval", drop=False)
    hist.index.name = None
    search = hist[hist["phase"] == "search"]
    if search.empty:  # pragma: no cover - budget >= 1 always gives a row
        raise RuntimeError("tune: the optimiser requested no evaluation")
    objs = hist["objective"].to_numpy(dtype=float)
    hist["best_so_far"] = np.minimum.accumulate(objs)
    ib = int(search["objective"].to_numpy(dtype=float).argmin())
    best_row = search.iloc[ib]
    best_eval = int(best_row["eval"])
    best_params = {p: float(best_row[p]) for p in problem.paths}
    j_best = float(best_row["objective"])
    j_base = float(base_rec["objective"])
    improvement = 1.0 - j_best / j_base if math.isfinite(j_base) and j_base != 0 else float("nan")
    if not improvement > 0:
        notes.append(
            f"the search found nothing better than the baseline (J_best = {j_best:.6g}, "
            f"J_baseline = {j_base:.6g})."
        )
    return TuningResult(
        best_params=best_params,
        best_objective=j_best,
        baseline_params=dict(base_vals),
        baseline_objective=j_base,
        improvement=float(improvement),
        history=hist,
        scenario=problem.scenario(best_params),
        method=method,
        budget=drv.budget,
        seed=seed,
        scales=dict(scales),
        notes=tuple(notes),
        best_eval=best_eval,
        n_simulated=1 + sum(1 for r in drv.rows if r["phase"] == "search" and not r["cached"]),
    )
