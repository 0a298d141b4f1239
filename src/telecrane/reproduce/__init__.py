"""``telecrane reproduce``: the paper's Section 4, end to end.

What it runs (:func:`build_plan`), each case on the Section 4.1 scenario:

* ``main``: NFOC at alpha = 1, 0.95, 0.9; the extended SMC (60); the PID (59) as printed and
  our stabilised PID; each nominal (``none``), with the wind pulse (``wind``, 20-25 s) and with
  wind and faults (``wf``, onsets 25, 30, 32 s). The triples give the paired runs of Aw and Af.
* ``sensitivity``: Section 4.3 at alpha = 0.95 with wind and faults, case 1 (mp +100 %,
  bp -20 %, bl +10 %, be -10 %) and case 2 (mp -50 %, bp +20 %, bl -20 %, be +5 %): the paper's
  pairs ``mp = [100 -50] %, bp = [-20 20] %, ...`` read column-wise.
* ``estimator``: the NFOC with wind and faults without its estimator (Lhat = 0), to measure
  what the network contributes (docs/model.md#item-18).
* ``literal``: the paper's literal readings, one at a time, against our resolution: printed b2,
  phi_d = 2a/Rh, the 80 % luff fault, literal (43) without the model term, the printed SMC sign
  (+K sgn s), the printed spring references, and a Caputo outer operator.

What it writes (to ``out``): ``runs/<id>/`` (time series CSV + Parquet, ``scenario.json``,
``scenario.toml``, ``metrics.json``), ``figures/`` (PNG + SVG), ``tables/`` (CSV + Markdown),
``report.md`` and ``report.html`` (figures embedded), ``summary.csv`` (one row per run) and
``reproduce.json`` (the resolved configuration of the reproduction itself).

Every number of the tables is computed here from the *saved* time series with
:mod:`telecrane.metrics`; every sentence of the report that states a number takes it from these
computations. Nothing is tuned to the paper's values.

Mp, ts and ess are measured on the undisturbed runs (``none``); Aw and Af on the pairs
(``wind`` - ``none``, t >= 20 s) and (``wf`` - ``wind``, t >= 25 s).

Where each part lives:

``plan``
    The runs as data (:class:`RunSpec` records, :func:`build_plan`, :func:`resolve_scenario`).
``runner``
    The driver :func:`reproduce`: checks, resume, the runs on :mod:`telecrane.execution`'s
    worker processes, then analysis, figures and report (:func:`analyse_and_write`).
``io``
    The output folder: :func:`prepare_output`, ``--ts`` check, resume, ``summary.csv`` and
    table writers.
``closed_form``
    The predictions the report checks the runs against: Mittag-Leffler
    (:func:`closed_form_channel`), the static offset of a model mismatch, the wind estimate.
``analysis``
    Every number of the tables and the report from the saved runs (:func:`analyse`).
``figures``
    The figures as data (:data:`FIGURES`) and their drawing (:func:`make_figures`).
``narrative``
    The text of the report (:func:`telecrane.reproduce.narrative.paper_report`), rendered by
    :mod:`telecrane.report`.
"""

from telecrane.reproduce.analysis import (
    OUTPUTS,
    TABLE_BLOCKS,
    Analysis,
    analyse,
    analyse_closed_form,
    analyse_faults,
    analyse_pairs,
    analyse_swing,
    analyse_wind,
    block_metrics,
    comparison_table,
    load_results,
    metric_unit,
)
from telecrane.reproduce.closed_form import (
    closed_form_channel,
    static_offset_prediction,
    wind_prediction,
)
from telecrane.reproduce.figures import (
    FIGURES,
    FigureSpec,
    draw_figure,
    figure_specs,
    make_figures,
    write_docs_figure,
)
from telecrane.reproduce.io import MARKER, RunOutcome, prepare_output
from telecrane.reproduce.plan import (
    QUICK_TS,
    SENSITIVITY_CASES,
    RunSpec,
    build_plan,
    main_id,
    resolve_scenario,
)
from telecrane.reproduce.runner import ReproduceSummary, analyse_and_write, reproduce

__all__ = [
    "FIGURES",
    "MARKER",
    "OUTPUTS",
    "QUICK_TS",
    "SENSITIVITY_CASES",
    "TABLE_BLOCKS",
    "Analysis",
    "FigureSpec",
    "ReproduceSummary",
    "RunOutcome",
    "RunSpec",
    "analyse",
    "analyse_and_write",
    "analyse_closed_form",
    "analyse_faults",
    "analyse_pairs",
    "analyse_swing",
    "analyse_wind",
    "block_metrics",
    "build_plan",
    "closed_form_channel",
    "comparison_table",
    "draw_figure",
    "figure_specs",
    "load_results",
    "main_id",
    "make_figures",
    "metric_unit",
    "prepare_output",
    "reproduce",
    "resolve_scenario",
    "static_offset_prediction",
    "wind_prediction",
    "write_docs_figure",
]
