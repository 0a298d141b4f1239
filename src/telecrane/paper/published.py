"""The published numbers of Tuan & Duong (2022), Section 4, transcribed as data.

Every value carries its source: the table, the row block (controller and fractional order),
the row (metric) and the column (output), plus the line of the paper's text extraction
(``shared/paper/000_04ce09b0766f0018.txt``) it was read from. Nothing here is computed; the
reproduction (:mod:`telecrane.reproduce`) puts these values beside the numbers it measures.

Conventions of the transcription
--------------------------------
* Outputs are named as in :data:`telecrane.paper.OUTPUTS`: ``psi`` (boom luff, Fig. 3),
  ``q`` (boom extension, Fig. 4), ``s`` (load hoist, Fig. 5), ``theta`` (load swing, Fig. 6).
* Metrics are ``Mp``, ``ts``, ``ess``, ``Aw``, ``Af``. The paper defines none of them and states
  no units; the reading used by telecrane (docs/model.md#item-27) is: ``Mp`` in % of the step
  for psi, q and s and the peak ``|theta|`` in degrees for the swing; ``ts`` in s; ``ess``,
  ``Aw``, ``Af`` in degrees for angles and metres for lengths.
* The printed ``5.10-3`` (Table 3, swing ess) is read as ``5e-3``.
* Table 4 prints ``X`` for the PID's Aw and Af ("no validation for winds and faults"); these are
  stored as ``None`` (not a number), never as zero.
* Table 4 labels the SMC block "(Fig. 12)" and the PID block "(Fig. 13)", while the text of
  Section 4.4 says Fig. 12 shows the PID and Fig. 13 the SMC. The text is trusted
  (docs/model.md#item-25);
  :data:`TABLE4_FIGURE_LABELS` keeps both readings.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "METRICS",
    "OUTPUTS",
    "PAPER_VALUES",
    "TABLE4_FIGURE_LABELS",
    "TEXT_SWING_RANGES",
    "PaperValue",
    "SwingRange",
    "paper_table",
    "paper_value",
]

#: The outputs of Tables 3 and 4, in column order: boom luff, boom extension, load hoist, swing.
OUTPUTS: tuple[str, ...] = ("psi", "q", "s", "theta")
#: The metrics of Tables 3 and 4, in row order.
METRICS: tuple[str, ...] = ("Mp", "ts", "ess", "Aw", "Af")

#: Column headings of the paper for each output.
OUTPUT_TITLES: dict[str, str] = {
    "psi": "Boom luff (Fig. 3)",
    "q": "Boom extension (Fig. 4)",
    "s": "Load hoist (Fig. 5)",
    "theta": "Load swing (Fig. 6)",
}


@dataclass(frozen=True)
class PaperValue:
    """One published number with its source.

    Attributes
    ----------
    table : int
        Table number in the paper (3 or 4).
    controller : str
        ``"nfoc"`` (Table 3), ``"smc"`` or ``"pid"`` (Table 4).
    alpha : float or None
        Fractional order of the row block (Table 3, "FO = ..."); ``None`` for Table 4.
    metric : str
        Row label: one of :data:`METRICS`.
    output : str
        Column: one of :data:`OUTPUTS`.
    value : float or None
        The printed number; ``None`` where the paper prints ``X``.
    printed : str
        The value exactly as it appears in the text extraction.
    line : int
        Line of ``000_04ce09b0766f0018.txt`` holding the row.
    """

    table: int
    controller: str
    alpha: float | None
    metric: str
    output: str
    value: float | None
    printed: str
    line: int

    @property
    def source(self) -> str:
        """A human-readable citation, e.g. ``"Table 3, FO = 0.9, row ess, column theta"``."""
        block = f"FO = {self.alpha:g}" if self.alpha is not None else self.controller.upper()
        return (
            f"Table {self.table}, {block}, row {self.metric}, column {OUTPUT_TITLES[self.output]}"
            f" (text line {self.line})"
        )


def _parse(printed: str) -> float | None:
    if printed == "X":
        return None
    # "5.10-3" in the extraction is the typeset 5 x 10^-3.
    if ".10-" in printed:
        mant, exp = printed.split(".10-")
        return float(mant) * 10.0 ** (-int(exp))
    return float(printed)


# Rows as printed: (table, controller, alpha, metric, line, four printed values).
_ROWS: tuple[tuple[int, str, float | None, str, int, tuple[str, str, str, str]], ...] = (
    (3, "nfoc", 1.0, "Mp", 793, ("0.00", "0.00", "0.00", "1.56")),
    (3, "nfoc", 1.0, "ts", 796, ("12", "15", "13", "14")),
    (3, "nfoc", 1.0, "ess", 797, ("0", "0", "0", "5.10-3")),
    (3, "nfoc", 1.0, "Aw", 798, ("0.240", "0.007", "0.036", "0.144")),
    (3, "nfoc", 1.0, "Af", 799, ("0.090", "0.006", "0.055", "0.030")),
    (3, "nfoc", 0.95, "Mp", 800, ("0.28", "0.00", "0.00", "1.44")),
    (3, "nfoc", 0.95, "ts", 801, ("13", "16", "14", "16")),
    (3, "nfoc", 0.95, "ess", 802, ("0", "0", "0", "7.10-3")),
    (3, "nfoc", 0.95, "Aw", 803, ("0.150", "0.008", "0.035", "0.139")),
    (3, "nfoc", 0.95, "Af", 804, ("0.170", "0.007", "0.058", "0.06")),
    (3, "nfoc", 0.9, "Mp", 805, ("0.29", "0.00", "0.00", "1.34")),
    (3, "nfoc", 0.9, "ts", 806, ("14", "19", "18", "17")),
    (3, "nfoc", 0.9, "ess", 807, ("0", "0", "0", "8.10-3")),
    (3, "nfoc", 0.9, "Aw", 808, ("0.030", "0.009", "0.031", "0.110")),
    (3, "nfoc", 0.9, "Af", 809, ("0.330", "0.008", "0.061", "0.135")),
    (4, "smc", None, "Mp", 869, ("0.0", "0.0", "0.0", "1.7")),
    (4, "smc", None, "ts", 872, ("15", "13", "14", "18")),
    (4, "smc", None, "ess", 873, ("0", "0", "0", "0")),
    (4, "smc", None, "Aw", 874, ("0.260", "0.095", "0.000", "0.110")),
    (4, "smc", None, "Af", 875, ("0.90", "0.10", "0.00", "0.13")),
    (4, "pid", None, "Mp", 876, ("6.28", "0.01", "0.00", "19.73")),
    (4, "pid", None, "ts", 877, ("12", "10", "11", "19")),
    (4, "pid", None, "ess", 878, ("0.05", "0.06", "0.00", "0.06")),
    (4, "pid", None, "Aw", 879, ("X", "X", "X", "X")),
    (4, "pid", None, "Af", 880, ("X", "X", "X", "X")),
)

#: Every published value of Tables 3 and 4 (3 x 5 x 4 + 2 x 5 x 4 = 100 entries).
PAPER_VALUES: tuple[PaperValue, ...] = tuple(
    PaperValue(tab, ctrl, alpha, metric, out, _parse(p), p, line)
    for tab, ctrl, alpha, metric, line, printed in _ROWS
    for out, p in zip(OUTPUTS, printed, strict=True)
)

#: Figure labels of Table 4's blocks: as printed in the table and as stated in the text.
TABLE4_FIGURE_LABELS: dict[str, dict[str, str]] = {
    "smc": {"table": "Fig. 12", "text": "Fig. 13"},
    "pid": {"table": "Fig. 13", "text": "Fig. 12"},
}


@dataclass(frozen=True)
class SwingRange:
    """A payload-swing range quoted in the text (degrees).

    Attributes
    ----------
    controller : str
        ``"nfoc"``, ``"smc"`` or ``"pid"``.
    theta_min, theta_max : float
        Smallest and largest swing angle theta quoted, in degrees.
    approximate : bool
        The text writes "approximately" (``≈``) rather than ``=``.
    section : str
        Section of the paper quoting it.
    line : int
        Line of the text extraction.
    """

    controller: str
    theta_min: float
    theta_max: float
    approximate: bool
    section: str
    line: int


#: Swing ranges stated in the text of Sections 4.2 and 4.4 (docs/model.md#item-26: the SMC's Table 4
#: Mp of 1.7 deg is inconsistent with the text's theta_max = 0.8 deg; both are reported).
TEXT_SWING_RANGES: dict[str, SwingRange] = {
    "nfoc": SwingRange("nfoc", -0.7, 1.4, True, "4.2", 779),
    "pid": SwingRange("pid", -20.0, 19.0, True, "4.4", 886),
    "smc": SwingRange("smc", -0.2, 0.8, False, "4.4", 888),
}

_KEYS = {(v.controller, v.alpha, v.metric, v.output): v for v in PAPER_VALUES}


def _check_choice(name: str, value: object, valid: tuple) -> None:
    from telecrane.errors import ConfigError

    if value not in valid:
        raise ConfigError(
            f"paper_data: {name} must be one of {list(valid)}, got {value!r}; "
            "pick one of the listed values."
        )


def paper_value(controller: str, metric: str, output: str, alpha: float | None = None):
    """Return the published :class:`PaperValue` of one cell of Table 3 or 4.

    Parameters
    ----------
    controller : {"nfoc", "smc", "pid"}
        ``"nfoc"`` selects Table 3 (then ``alpha`` in {1, 0.95, 0.9} is required).
    metric : {"Mp", "ts", "ess", "Aw", "Af"}
    output : {"psi", "q", "s", "theta"}
    alpha : float, optional
        Fractional order of the Table 3 block.

    Raises
    ------
    telecrane.errors.ConfigError
        If the cell does not exist; the message lists the valid choices.
    """
    _check_choice("controller", controller, ("nfoc", "smc", "pid"))
    _check_choice("metric", metric, METRICS)
    _check_choice("output", output, OUTPUTS)
    if controller == "nfoc":
        _check_choice(
            "alpha (Table 3 block)", None if alpha is None else float(alpha), (1.0, 0.95, 0.9)
        )
        alpha = float(alpha)
    else:
        alpha = None
    return _KEYS[(controller, alpha, metric, output)]


def paper_table(controller: str, alpha: float | None = None) -> dict[str, dict[str, float | None]]:
    """Return one block of Table 3 or 4 as ``{metric: {output: value}}`` (``None`` = ``X``)."""
    return {m: {o: paper_value(controller, m, o, alpha).value for o in OUTPUTS} for m in METRICS}
