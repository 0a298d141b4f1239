"""The paper's facts are written once (telecrane.paper.setup) and every default reads them."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest

from telecrane.controllers import make_config
from telecrane.crane import CraneParams
from telecrane.crane.operating_point import PAPER_TARGET
from telecrane.disturbances import PAPER_UNCERTAINTY_CASES, ActuatorFaults, WindPulse
from telecrane.paper import (
    SECTION_4_1_INITIAL,
    SECTION_4_1_TARGET,
    SECTION_4_2_FAULTS,
    SECTION_4_2_WIND,
    SECTION_4_3_CASES,
    SIMULATION,
    TABLE1,
    TABLE2,
)
from telecrane.scenario import Scenario

SRC = Path(__file__).resolve().parents[1] / "src" / "telecrane"


def test_crane_params_defaults_are_table1_and_section_4_1():
    defaults = {f.name: f.default for f in dataclasses.fields(CraneParams)}
    assert defaults == {**TABLE1, **SECTION_4_1_INITIAL}
    # the printed degrees of Table 1, converted once
    assert TABLE1["gamma"] == pytest.approx(math.pi / 4) and TABLE1["lam"] == pytest.approx(
        math.pi / 36
    )


@pytest.mark.parametrize(
    ("controller", "table"),
    [("nfoc", "nfoc"), ("foc", "nfoc"), ("smc", "smc"), ("pid", "pid")],
)
def test_controller_defaults_are_table2(controller, table):
    cfg = make_config(controller)
    for key, value in TABLE2[table].items():
        if hasattr(cfg, key):
            assert getattr(cfg, key) == value, (controller, key)
    # the fractional laws share lam, rho, eta; the others have every Table 2 entry
    if controller != "foc":
        assert all(hasattr(cfg, k) for k in TABLE2[table])


def test_disturbance_and_scenario_defaults_are_section_4():
    wind = WindPulse()
    assert {k: getattr(wind, k) for k in SECTION_4_2_WIND} == dict(SECTION_4_2_WIND)
    faults = ActuatorFaults()
    assert {k: getattr(faults, k) for k in SECTION_4_2_FAULTS} == dict(SECTION_4_2_FAULTS)
    assert [u.changes for u in PAPER_UNCERTAINTY_CASES] == [
        dict(c) for c in SECTION_4_3_CASES.values()
    ]
    assert PAPER_TARGET == SECTION_4_1_TARGET
    scn = Scenario()
    assert (scn.t_end, scn.Ts) == (SIMULATION["t_end"], SIMULATION["Ts"])


def _tuple_text(values: tuple) -> str:
    """A regex for a printed tuple of numbers, e.g. (0.9, 0.35, 0.6) with any spacing."""
    return r"\(\s*" + r"\s*,\s*".join(re.escape(repr(float(v))) for v in values) + r"\s*\)"


def test_no_module_retypes_table2():
    """Table 2's vectors appear as literals only in telecrane.paper.setup (no retyped copies)."""
    patterns = [
        _tuple_text(v)
        for gains in TABLE2.values()
        for v in gains.values()
        if isinstance(v, tuple) and all(isinstance(x, float) for x in v) and len(v) >= 3
    ]
    assert len(patterns) >= 8
    hits = []
    for f in SRC.rglob("*.py"):
        if f.relative_to(SRC).parts[0] == "paper":
            continue
        text = f.read_text(encoding="utf-8")
        hits += [f"{f.relative_to(SRC)}: {p}" for p in patterns if re.search(p, text)]
    assert not hits, hits
