"""Controller gain tuning: a weighted sum of closed-loop metrics minimised over gain boxes.

Not part of the paper (whose Table 2 gains are hand-picked). Tuning exists so that NFOC, the
sliding-mode controller and the PIDs can be compared *each at its best* over the same cases,
not one at tuned gains against others at defaults (docs/tuning.md). The rooms:

:mod:`telecrane.tuning.paths`
    The tuned quantities' paths into the controller config (``"controller.lam[1]"``,
    ``"controller.rho[0][1]"``, ``"controller.K"`` tied), on the one grammar of
    :mod:`telecrane.config.paths`: :func:`get_param`, :func:`set_param`, :func:`tunable_fields`.
:mod:`telecrane.tuning.problem`
    :class:`Parameter` (a path and its box), :class:`Case` (one scenario of the objective),
    :class:`Objective` (weighted metrics over the cases) and :class:`TuningProblem`.
:mod:`telecrane.tuning.scoring`
    The metric names (:data:`METRICS`), :func:`case_metrics`, :func:`itae` and how the case
    scores combine (sum, worst case, quantile).
:mod:`telecrane.tuning.search`
    :func:`tune`: differential evolution, Nelder-Mead or random search on the unit box, with a
    hard budget, a cache and a process pool (:class:`telecrane.execution.Mapper`).
:mod:`telecrane.tuning.result`
    :class:`TuningResult` (best and baseline gains and objectives, the history as a DataFrame,
    the tuned Scenario) and the files ``telecrane tune`` writes.
:mod:`telecrane.tuning.spec`
    The TOML specification (:class:`TuningSpec`, :func:`load_tuning_spec`).
:mod:`telecrane.tuning.draws`
    Robust tuning: a sweep's uncertainty draws as the cases of the objective.

Examples
--------
>>> from telecrane.scenario import paper_scenario
>>> from telecrane.tuning import Objective, TuningProblem, tune
>>> problem = TuningProblem(
...     paper_scenario("smc", t_end=2.0),
...     {"controller.lam[1]": (0.2, 4.0, "log")},
...     Objective({"IAE_psi": 1.0}),
... )
>>> result = tune(problem, method="random", budget=4, seed=1)  # doctest: +SKIP
"""

from __future__ import annotations

from telecrane.tuning.paths import get_param, set_param, tunable_fields
from telecrane.tuning.problem import (
    AGGREGATES,
    NORMALIZE,
    SCALES,
    Case,
    Objective,
    Parameter,
    TuningProblem,
)
from telecrane.tuning.result import TuningResult
from telecrane.tuning.scoring import METRICS, case_metrics, itae
from telecrane.tuning.search import METHODS, tune
from telecrane.tuning.spec import (
    TuningSpec,
    load_tuning_spec,
    parse_tuning_spec,
    shipped_specs,
)

__all__ = [
    "AGGREGATES",
    "METHODS",
    "METRICS",
    "NORMALIZE",
    "SCALES",
    "Case",
    "Objective",
    "Parameter",
    "TuningProblem",
    "TuningResult",
    "TuningSpec",
    "case_metrics",
    "get_param",
    "itae",
    "load_tuning_spec",
    "parse_tuning_spec",
    "set_param",
    "shipped_specs",
    "tunable_fields",
    "tune",
]
