"""The figures of the report, as data, and their drawing from the saved runs.

:data:`FIGURES` lists every figure (the equivalents of the paper's Figs. 2-13 and ours): what
to draw (``kind``, one of :data:`KINDS`, each a function of :mod:`telecrane.plotting`) from
which runs. :func:`figure_specs` keeps those whose runs are present, :func:`make_figures`
draws them (in parallel on :mod:`telecrane.execution`'s processes when asked).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from telecrane.errors import ConfigError
from telecrane.reproduce.plan import NFOC_ORDERS, SENSITIVITY_ALPHA, main_id

if TYPE_CHECKING:  # pragma: no cover
    from telecrane.reproduce.analysis import Analysis
    from telecrane.results import SimulationResult

__all__ = [
    "FIGURES",
    "KINDS",
    "FigureSpec",
    "draw_figure",
    "figure_specs",
    "make_figures",
    "write_docs_figure",
]

#: What a figure can draw (the functions of :mod:`telecrane.plotting` behind each).
KINDS = ("output_cases", "inputs", "lhat", "grid", "deviation", "closed_form")


@dataclass(frozen=True)
class FigureSpec:
    """One figure: what to draw (``kind``) from which runs (label -> run id)."""

    stem: str
    caption: str
    kind: str
    runs: tuple[tuple[str, str], ...]
    baselines: tuple[tuple[str, str], ...] = ()
    reference: str | None = None
    names: tuple[str, ...] = ()
    signal: str = ""
    title: str = ""


def _nfoc_orders(dist: str) -> tuple[tuple[str, str], ...]:
    return tuple((f"alpha = {a:g}", main_id("nfoc", a, dist)) for a in NFOC_ORDERS)


_WF = _nfoc_orders("wind+faults")
_NONE = _nfoc_orders("none")
_OUTPUTS4 = ("psi", "q", "s", "theta")
_OUTPUTS5 = ("phi", "psi", "q", "s", "theta")
_CASES = (
    ". NFOC at three orders with wind (shaded) and faults (dotted onsets); lower panel: "
    "deviation from the undisturbed run."
)
_INPUTS = " (NFOC, wind and faults); right: the start-up."
_SENS = (
    ("nominal parameters", main_id("nfoc", SENSITIVITY_ALPHA, "wind+faults")),
    ("case 1 (mp +100 %, bp -20 %, bl +10 %, be -10 %)", "sens-case1"),
    ("case 2 (mp -50 %, bp +20 %, bl -20 %, be +5 %)", "sens-case2"),
)


def _cases(stem: str, caption: str, signal: str) -> FigureSpec:
    return FigureSpec(stem, caption + _CASES, "output_cases", _WF, baselines=_NONE, signal=signal)


def _inputs(stem: str, caption: str, signal: str) -> FigureSpec:
    return FigureSpec(stem, caption + _INPUTS, "inputs", _WF, signal=signal)


#: Every figure of the report, in the order drawn.
FIGURES: tuple[FigureSpec, ...] = (
    _cases("fig02_drum_rotation", "Fig. 2 equivalent: rotation of the hoisting drum", "phi"),
    _cases("fig03_boom_luff", "Fig. 3 equivalent: luffing angle of the boom", "psi"),
    _cases("fig04_boom_extension", "Fig. 4 equivalent: extension of the telescopic boom", "q"),
    _cases("fig05_rope_length", "Fig. 5 equivalent: lifting the payload (rope length)", "s"),
    _cases("fig06_payload_swing", "Fig. 6 equivalent: payload swing", "theta"),
    _inputs("fig07_drum_torque", "Fig. 7 equivalent: drum torque", "Mh"),
    _inputs("fig08_luff_force", "Fig. 8 equivalent: luff-cylinder force", "Fl"),
    _inputs("fig09_telescopic_force", "Fig. 9 equivalent: telescopic-cylinder force", "Fe"),
    FigureSpec(
        "fig10_estimator",
        "Fig. 10 equivalent: estimator output Lhat (NFOC, wind and faults).",
        "lhat",
        _WF,
    ),
    FigureSpec(
        "fig11_robustness",
        "Fig. 11 equivalent: robustness of the outputs "
        "to parameter changes (NFOC alpha = 0.95, wind and faults).",
        "grid",
        _SENS,
        names=_OUTPUTS4,
        title="Robustness of outputs (Section 4.3)",
    ),
    FigureSpec(
        "fig11b_robustness_deviation",
        "Fig. 11 complement: difference of each varied plant from the nominal one.",
        "deviation",
        _SENS[1:],
        reference=_SENS[0][1],
        names=_OUTPUTS4,
        title="Output change under parameter variation (alpha = 0.95)",
    ),
    FigureSpec(
        "fig12_pid",
        "Fig. 12 equivalent: crane responses under the PID (59) as printed and our "
        "stabilised PID (a diverged run is drawn up to its divergence).",
        "grid",
        (
            ("PID (59) as printed", "pid-none"),
            ("stabilised PID (ours)", "pid-stabilised-none"),
            ("stabilised PID, wind + faults", "pid-stabilised-wf"),
        ),
        names=_OUTPUTS5,
        title="Crane responses using the extended PID",
    ),
    FigureSpec(
        "fig13_smc",
        "Fig. 13 equivalent: crane responses under the extended SMC (60).",
        "grid",
        (
            ("SMC, no disturbance", "smc-none"),
            ("SMC, wind", "smc-wind"),
            ("SMC, wind + faults", "smc-wf"),
        ),
        names=_OUTPUTS5,
        title="Crane responses using the extended SMC",
    ),
    FigureSpec(
        "fig14_literal_readings",
        "Ours: the paper's literal readings (NFOC alpha = 1, no "
        "disturbance) against our resolution.",
        "grid",
        (
            ("our resolution", "nfoc-a1-none"),
            ("printed b2", "lit-b2-printed"),
            ("phi_d = 2a/Rh", "lit-phid-paper-nfoc"),
            ("literal (43)", "lit-eq43"),
            ("printed spring references", "lit-springref"),
        ),
        names=_OUTPUTS5,
        title="Literal readings vs resolution",
    ),
    FigureSpec(
        "fig15_fault_readings",
        "Ours: the two readings of the luff fault (8) under wind and faults.",
        "grid",
        (
            ("NFOC, literal Delta", "nfoc-a1-wf"),
            ("NFOC, 80 % luff fault", "lit-eff80-nfoc"),
            ("SMC, literal Delta", "smc-wf"),
            ("SMC, 80 % luff fault", "lit-eff80-smc"),
        ),
        names=_OUTPUTS4,
        title="Luff fault: literal Delta vs 80 % efficiency loss",
    ),
    FigureSpec(
        "fig16_closed_form",
        "Ours: measured sliding variables and tracking errors against the "
        "closed-form Mittag-Leffler prediction (undisturbed runs).",
        "closed_form",
        _NONE,
    ),
)


def figure_specs(available: set[str]) -> tuple[list[FigureSpec], list[str]]:
    """The figures of :data:`FIGURES` that can be drawn from the runs ``available``.

    Returns the specs (each limited to its runs present) and a note for each figure that
    cannot be drawn or is drawn without some of its runs.
    """
    ok, missing = [], []
    for sp in FIGURES:
        present = tuple((lab, rid) for lab, rid in sp.runs if rid in available)
        if not present or (sp.reference is not None and sp.reference not in available):
            missing.append(f"{sp.stem}: its runs are missing")
            continue
        absent = [rid for _, rid in sp.runs if rid not in available]
        if absent:
            missing.append(f"{sp.stem}: drawn without {absent}")
        base = tuple(b for b in sp.baselines if b[1] in available)
        ok.append(replace(sp, runs=present, baselines=base))
    return ok, missing


def draw_figure(
    spec: FigureSpec,
    runs_dir: str | Path,
    fig_dir: str | Path,
    results: Mapping[str, SimulationResult] | None = None,
    closed_form: Sequence[dict] | None = None,
) -> tuple[str, str, Path, Path]:
    """Draw one figure from the saved runs (loaded unless ``results`` holds them).

    ``closed_form`` passes rows of :func:`telecrane.reproduce.analyse_closed_form` already
    computed. Returns ``(stem, caption, png, svg)``.
    """
    from telecrane import plotting as P
    from telecrane.reproduce.analysis import analyse_closed_form, load_results

    ids = {rid for _, rid in spec.runs} | {rid for _, rid in spec.baselines}
    if spec.reference:
        ids.add(spec.reference)
    R = dict(results) if results is not None else load_results(Path(runs_dir), sorted(ids))
    runs = {lab: R[rid] for lab, rid in spec.runs if rid in R}
    base = {lab: R[rid] for lab, rid in spec.baselines if rid in R}
    if spec.kind == "output_cases":
        fig = P.figure_output_cases(runs, spec.signal, baselines=base or None)
    elif spec.kind == "inputs":
        fig = P.figure_inputs(runs, spec.signal)
    elif spec.kind == "lhat":
        fig = P.figure_lhat(runs)
    elif spec.kind == "grid":
        fig = P.figure_outputs_grid(runs, spec.names, spec.title)
    elif spec.kind == "deviation":
        fig = P.figure_deviation_overlay(runs, R[spec.reference], spec.names, spec.title)
    elif spec.kind == "closed_form":
        rows = closed_form if closed_form is not None else analyse_closed_form(R)
        fig = P.figure_closed_form(rows, R)
    else:
        raise ConfigError(
            f"draw_figure: unknown kind {spec.kind!r} of figure {spec.stem!r}; "
            f"expected one of {', '.join(KINDS)}"
        )
    png, svg = P.save_figure(fig, fig_dir, spec.stem)
    return spec.stem, spec.caption, png, svg


#: What drawing a figure gives: (stem, caption, png, svg), or (stem, error, None, None).
Drawn = tuple[str, str, Path | None, Path | None]


def _draw(
    spec: FigureSpec,
    runs_dir: str | Path,
    fig_dir: str | Path,
    results: Mapping[str, SimulationResult] | None,
    cf: Sequence[dict] | None,
) -> Drawn:
    """:func:`draw_figure`, a failure reported as ``(stem, error, None, None)``."""
    try:
        return draw_figure(spec, runs_dir, fig_dir, results, closed_form=cf)
    except Exception as exc:  # a failed figure is reported, the others go on
        return (spec.stem, f"{type(exc).__name__}: {exc}", None, None)


def _draw_call(call: tuple[FigureSpec, str, str, Sequence[dict] | None]) -> Drawn:
    """One figure in a worker process (it loads the runs it needs from ``runs_dir``)."""
    spec, runs_dir, fig_dir, cf = call
    return _draw(spec, runs_dir, fig_dir, None, cf)


def make_figures(an: Analysis, fig_dir: Path, workers: int = 1) -> None:
    """Draw every figure of :func:`figure_specs` into ``fig_dir`` (in parallel if asked).

    The figures go to ``an.figures``, the notes on those not drawn to ``an.missing_figures``.
    """
    from telecrane.execution import map_calls

    specs, missing = figure_specs(set(an.results))
    an.missing_figures.extend(missing)
    runs_dir = an.out / "runs"
    if workers <= 1 or len(specs) < 2:
        done = [_draw(sp, runs_dir, fig_dir, an.results, an.closed_form) for sp in specs]
    else:
        calls = [
            (sp, str(runs_dir), str(fig_dir), an.closed_form if sp.kind == "closed_form" else None)
            for sp in specs
        ]
        done = map_calls(_draw_call, calls, workers, chunksize=1)
    for stem, caption, png, svg in done:
        if png is None:
            an.missing_figures.append(f"{stem}: failed ({caption})")
        else:
            an.figures.append((stem, caption, Path(png), Path(svg)))


def write_docs_figure(an: Analysis, directory: str | Path) -> Path | None:
    """Write ``luff_orders.png`` (the Fig. 3 equivalent) for the README; None if impossible."""
    from telecrane import plotting as P

    wf = {lab: an.results[rid] for lab, rid in _WF if rid in an.results}
    none = {lab: an.results[rid] for lab, rid in _NONE if rid in an.results}
    if not wf:
        return None
    fig = P.figure_output_cases(
        wf, "psi", baselines=none, title="Boom luff under the neural fractional-order controller"
    )
    return P.save_figure(fig, directory, "luff_orders", formats=("png",))[0]
