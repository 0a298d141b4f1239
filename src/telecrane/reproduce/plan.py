"""The runs of the reproduction, as data.

The plan is four groups of :class:`RunSpec` records (see :mod:`telecrane.reproduce`):

* ``main``: every controller of Tables 3-4 (:data:`NFOC_ORDERS`, :data:`BASELINES`) under every
  disturbance of :data:`telecrane.disturbances.DISTURBANCES`;
* ``sensitivity``: Section 4.3's cases (:data:`SENSITIVITY_CASES`, from
  :data:`telecrane.paper.SECTION_4_3_CASES`) at :data:`SENSITIVITY_ALPHA`;
* ``estimator``: the NFOC without its estimator at :data:`NO_ESTIMATOR_ORDERS`;
* ``literal``: the paper's literal readings (:data:`LITERAL_READINGS`, written out record by
  record with the item of ``docs/model.md`` each one reads literally).

:func:`build_plan` only assembles these tables; :func:`resolve_scenario` turns one record into
the scenario it runs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from telecrane.disturbances import DISTURBANCES
from telecrane.paper import SECTION_4_3_CASES

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.scenario import Scenario

__all__ = [
    "BASELINES",
    "LITERAL_READINGS",
    "MAIN_CONTROLLERS",
    "NFOC_ORDERS",
    "NO_ESTIMATOR_ORDERS",
    "QUICK_TS",
    "SENSITIVITY_ALPHA",
    "SENSITIVITY_CASES",
    "RunSpec",
    "build_plan",
    "main_id",
    "resolve_scenario",
]

#: Controller period of ``--quick`` (the full run uses the scenario's 1 ms).
QUICK_TS = 1e-2

#: The NFOC orders of Table 3 (docs/model.md#item-16).
NFOC_ORDERS: tuple[float, ...] = (1.0, 0.95, 0.9)
#: The controllers of Table 4 beside the NFOC: (controller name, title).
BASELINES: tuple[tuple[str, str], ...] = (
    ("smc", "SMC (60)"),
    ("pid", "PID (59) as printed"),
    ("pid-stabilised", "stabilised PID (ours)"),
)
#: Every controller of the main group as (controller name, alpha or None), in table order.
MAIN_CONTROLLERS: tuple[tuple[str, float | None], ...] = (
    *(("nfoc", a) for a in NFOC_ORDERS),
    *((ctrl, None) for ctrl, _ in BASELINES),
)
#: Section 4.3's two cases (relative changes of the true plant): the paper's pairs
#: ``mp = [100 -50] %, bp = [-20 20] %, ...`` read column-wise.
SENSITIVITY_CASES: dict[str, dict[str, float]] = {
    case: dict(changes) for case, changes in SECTION_4_3_CASES.items()
}
#: The NFOC order of the sensitivity study (run with wind and faults).
SENSITIVITY_ALPHA = 0.95
#: The NFOC orders run without their estimator (Lhat = 0), with wind and faults.
NO_ESTIMATOR_ORDERS: tuple[float, ...] = (1.0, 0.95)

#: Short tags of the disturbances in run ids.
_DIST_TAG = {"none": "none", "wind": "wind", "wind+faults": "wf"}


@dataclass(frozen=True)
class RunSpec:
    """One run of the reproduction.

    Attributes
    ----------
    id : str
        Folder name under ``runs/`` and key of every table.
    group : str
        ``"main"``, ``"sensitivity"``, ``"estimator"`` or ``"literal"``.
    title : str
        Human-readable label for figures and tables.
    controller, alpha, disturbance, uncertainty
        Arguments of :func:`telecrane.scenario.paper_scenario`.
    overrides : tuple of (dotted key, value)
        Changes to the resolved ``Scenario.to_dict()`` (validated strictly).
    reference : str or None
        Id of the run this one is compared with (literal readings, sensitivity, ablation).
    """

    id: str
    group: str
    title: str
    controller: str
    alpha: float | None
    disturbance: str
    uncertainty: tuple[tuple[str, float], ...] = ()
    overrides: tuple[tuple[str, Any], ...] = ()
    reference: str | None = None


def main_id(ctrl: str, alpha: float | None, dist: str) -> str:
    """Id of a run of the ``main`` group, e.g. ``nfoc-a0.95-wf`` or ``smc-none``."""
    a = "" if alpha is None else f"-a{alpha:g}"
    return f"{ctrl}{a}-{_DIST_TAG[dist]}"


def _literal(
    rid: str, title: str, ctrl: str, alpha: float | None, dist: str, key: str, value: Any
) -> RunSpec:
    """A literal reading: one override of the main run it is compared with."""
    return RunSpec(
        rid,
        "literal",
        title,
        ctrl,
        alpha,
        dist,
        overrides=((key, value),),
        reference=main_id(ctrl, alpha, dist),
    )


#: The paper's literal readings, one at a time, against our resolution (the bracket in each
#: title names the item of docs/model.md, e.g. docs/model.md#item-1).
LITERAL_READINGS: tuple[RunSpec, ...] = (
    _literal("lit-b2-printed", "printed b2 (2 mt + mp) q [item 1]",
             "nfoc", 1.0, "none", "model_options.b2_corrected", False),
    _literal("lit-phid-paper-nfoc", "phi_d = 2a/Rh, NFOC [item 5]",
             "nfoc", 1.0, "none", "phi_d_mode", "paper"),
    _literal("lit-phid-paper-smc", "phi_d = 2a/Rh, SMC [item 5]",
             "smc", None, "none", "phi_d_mode", "paper"),
    _literal("lit-eff80-nfoc", "80 % luff-efficiency fault, NFOC [item 8]",
             "nfoc", 1.0, "wind+faults", "faults.luff_fault_mode", "efficiency80"),
    _literal("lit-eff80-smc", "80 % luff-efficiency fault, SMC [item 8]",
             "smc", None, "wind+faults", "faults.luff_fault_mode", "efficiency80"),
    _literal("lit-eq43", "literal (43), no model term [item 18]",
             "nfoc", 1.0, "none", "controller.use_model", False),
    _literal("lit-smc-plus", "SMC with +K sgn s as printed [item 22]",
             "smc", None, "none", "controller.sign", "+"),
    _literal("lit-springref", "printed spring references [items 3-4]",
             "nfoc", 1.0, "none", "model_options.spring_ref", "nominal"),
    _literal("lit-caputo-outer", "Caputo outer D^{2(1-alpha)}, alpha = 0.9 [item 17]",
             "nfoc", 0.9, "none", "controller.outer", "caputo"),
)  # fmt: skip


def _main_runs() -> list[RunSpec]:
    runs = [
        RunSpec(main_id("nfoc", a, d), "main", f"NFOC alpha = {a:g}, {d}", "nfoc", a, d)
        for a in NFOC_ORDERS
        for d in DISTURBANCES
    ]
    runs += [
        RunSpec(main_id(ctrl, None, d), "main", f"{title}, {d}", ctrl, None, d)
        for ctrl, title in BASELINES
        for d in DISTURBANCES
    ]
    return runs


def _sensitivity_runs() -> list[RunSpec]:
    a, ref = SENSITIVITY_ALPHA, main_id("nfoc", SENSITIVITY_ALPHA, "wind+faults")
    runs = []
    for case, unc in SENSITIVITY_CASES.items():
        desc = ", ".join(f"{k} {100 * v:+g} %" for k, v in unc.items())
        title = f"NFOC alpha = {a:g}, wf, {case}: {desc}"
        runs.append(
            RunSpec(f"sens-{case}", "sensitivity", title, "nfoc", a, "wind+faults",
                    tuple(unc.items()), reference=ref)
        )  # fmt: skip
    return runs


def _estimator_runs() -> list[RunSpec]:
    return [
        RunSpec(
            f"noest-a{a:g}-wf",
            "estimator",
            f"NFOC alpha = {a:g}, wf, without estimator (Lhat = 0)",
            "nfoc",
            a,
            "wind+faults",
            overrides=(("controller.use_estimator", False),),
            reference=main_id("nfoc", a, "wind+faults"),
        )
        for a in NO_ESTIMATOR_ORDERS
    ]


def build_plan() -> list[RunSpec]:
    """The list of runs of the reproduction, in order: main, sensitivity, estimator, literal."""
    return [*_main_runs(), *_sensitivity_runs(), *_estimator_runs(), *LITERAL_READINGS]


def resolve_scenario(spec: RunSpec, Ts: float | None = None) -> Scenario:
    """The resolved :class:`~telecrane.scenario.Scenario` of one run (strictly validated)."""
    from telecrane.config import merge_overrides
    from telecrane.scenario import Scenario, paper_scenario

    kw: dict[str, Any] = {}
    if spec.alpha is not None:
        kw["alpha"] = spec.alpha
    scn = paper_scenario(
        controller=spec.controller,
        disturbance=spec.disturbance,
        uncertainty=dict(spec.uncertainty) or None,
        name=spec.id,
        **kw,
    )
    d = scn.to_dict()
    ov = dict(spec.overrides)
    if Ts is not None:
        ov["Ts"] = float(Ts)
    if ov:
        d = merge_overrides(d, ov, source=f"run {spec.id}")
    return Scenario.from_dict(d)
