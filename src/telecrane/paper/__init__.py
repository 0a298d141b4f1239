"""The paper's facts in one place: its Section 4 set-up and its printed results.

Tuan & Duong, "Neural fractional-order control of telescopic truck cranes", Applied
Mathematical Modelling 108 (2022) 807-824.

setup
    Table 1 (crane data), Table 2 (controller gains), Section 4.1 (initial configuration and
    target), Section 4.2 (wind pulse and faults), Section 4.3 (the two uncertainty cases), as
    plain data that the parameter dataclasses take their defaults from.
published
    The printed results of Tables 3 and 4 and the swing ranges of the text, each with its source.

Plain data only: this package imports nothing of telecrane but its error type, so every layer
may read it.
"""

from telecrane.paper.published import (
    METRICS,
    OUTPUTS,
    PAPER_VALUES,
    TABLE4_FIGURE_LABELS,
    TEXT_SWING_RANGES,
    PaperValue,
    SwingRange,
    paper_table,
    paper_value,
)
from telecrane.paper.setup import (
    SECTION_4_1_INITIAL,
    SECTION_4_1_TARGET,
    SECTION_4_2_FAULTS,
    SECTION_4_2_WIND,
    SECTION_4_3_CASES,
    SIMULATION,
    TABLE1,
    TABLE2,
)

__all__ = [
    "METRICS",
    "OUTPUTS",
    "PAPER_VALUES",
    "SECTION_4_1_INITIAL",
    "SECTION_4_1_TARGET",
    "SECTION_4_2_FAULTS",
    "SECTION_4_2_WIND",
    "SECTION_4_3_CASES",
    "SIMULATION",
    "TABLE1",
    "TABLE2",
    "TABLE4_FIGURE_LABELS",
    "TEXT_SWING_RANGES",
    "PaperValue",
    "SwingRange",
    "paper_table",
    "paper_value",
]
