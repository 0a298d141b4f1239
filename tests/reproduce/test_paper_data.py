"""The transcription of Tables 3 and 4."""

from __future__ import annotations

from pathlib import Path

import pytest

from telecrane.errors import ConfigError
from telecrane.paper import (
    METRICS,
    OUTPUTS,
    PAPER_VALUES,
    TEXT_SWING_RANGES,
    paper_table,
    paper_value,
)

PAPER_TEXT = Path("/work/shared/paper/000_04ce09b0766f0018.txt")


def test_every_cell_is_present_once():
    keys = [(v.controller, v.alpha, v.metric, v.output) for v in PAPER_VALUES]
    assert len(keys) == len(set(keys)) == 5 * 4 * 5
    for alpha in (1.0, 0.95, 0.9):
        block = paper_table("nfoc", alpha)
        assert set(block) == set(METRICS)
        assert all(set(row) == set(OUTPUTS) for row in block.values())


def test_selected_values():
    assert paper_value("nfoc", "ess", "theta", 1.0).value == pytest.approx(5e-3)
    assert paper_value("nfoc", "Af", "psi", 0.9).value == 0.33
    assert paper_value("nfoc", "ts", "q", 0.9).value == 19.0
    assert paper_value("smc", "Af", "psi").value == 0.9
    assert paper_value("pid", "Mp", "theta").value == 19.73
    assert paper_value("pid", "Aw", "psi").value is None  # printed "X", not zero
    assert "Table 3, FO = 0.9, row Af" in paper_value("nfoc", "Af", "psi", 0.9).source
    assert TEXT_SWING_RANGES["smc"].theta_max == 0.8


def test_bad_cells_are_clear_errors():
    with pytest.raises(ConfigError, match=r"alpha.*\[1.0, 0.95, 0.9\]"):
        paper_value("nfoc", "Mp", "psi", 0.8)
    with pytest.raises(ConfigError, match="metric"):
        paper_value("smc", "IAE", "psi")
    with pytest.raises(ConfigError, match="output"):
        paper_value("smc", "Mp", "phi")


@pytest.mark.skipif(not PAPER_TEXT.exists(), reason="the paper's text is not in this checkout")
def test_transcription_matches_the_paper_text():
    lines = PAPER_TEXT.read_text(encoding="utf-8").splitlines()
    by_row: dict[tuple, list] = {}
    for v in PAPER_VALUES:
        by_row.setdefault((v.line, v.metric), []).append(v)
    for (line, metric), vals in by_row.items():
        text = lines[line - 1].replace("\u2212", "-")
        tokens = text.split()
        assert metric in tokens, f"line {line}: {text!r} lacks the row label {metric}"
        after = tokens[tokens.index(metric) + 1 :]
        printed = [v.printed for v in sorted(vals, key=lambda v: OUTPUTS.index(v.output))]
        assert after[-4:] == printed, f"line {line}: {text!r}"
    for rng in TEXT_SWING_RANGES.values():
        # the quoted range may wrap onto the next line of the extraction
        text = " ".join(lines[rng.line - 1 : rng.line + 1]).replace("\u2212", "-")
        assert f"{rng.theta_min:g}" in text and f"{rng.theta_max:g}" in text, text
