"""Load a scenario file, change it, run it and compare one metric with the paper.

The file below is the shipped Section 4.1 scenario (``scenarios/paper.toml``: NFOC at
alpha = 0.9 with the wind pulse and the actuator faults, controller period Ts = 1 ms) written
as a user would: a preset. Like ``telecrane reproduce``, the example compares Table 3's
settling time ts with the run *without* disturbances, so it also runs the same file with
``disturbance = "none"`` and compares that run's luff ts with Table 3 (FO = 0.9); both runs
use the scenario's Ts = 1 ms. (Why the two differ: ``telecrane reproduce``'s report, section
"Settling times".)

Run: ``MPLBACKEND=Agg python examples/scenario_file.py`` (about 3 s).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from telecrane.config import dump_scenario, load_scenario
from telecrane.metrics import output_metrics
from telecrane.paper import paper_value
from telecrane.simulation import simulate

SECTION_41 = """
description = "Section 4.1: NFOC alpha = 0.9 with wind and faults"

[preset]
controller = "nfoc"
alpha = 0.9
disturbance = "wind+faults"
"""

with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "my_run.toml"
    path.write_text(SECTION_41)
    scn = load_scenario(path)
    assert scn == load_scenario("paper")  # the same scenario as the shipped file
    # The change: the same file without disturbances (the run Table 3's ts is compared with).
    path_none = Path(tmp) / "my_run_none.toml"
    path_none.write_text(SECTION_41.replace('"wind+faults"', '"none"'))
    scn_none = load_scenario(path_none)
    res, res_none = simulate(scn), simulate(scn_none)
    # The fully resolved scenario, as saved beside every result: loading it gives `scn` back.
    resolved = dump_scenario(scn, Path(tmp) / "resolved.toml")
    assert load_scenario(resolved) == scn

m = output_metrics(res)
m_none = output_metrics(res_none)
paper = paper_value("nfoc", "ts", "psi", alpha=0.9)
print(
    f"{scn.name} (Ts = {scn.Ts * 1e3:g} ms): status {res.status}, final luff error "
    f"{m.loc['ess', 'psi']:.3g} deg"
)
print(
    f"{scn_none.name} (Ts = {scn_none.Ts * 1e3:g} ms, no disturbance): status "
    f"{res_none.status}, luff settling time {m_none.loc['ts', 'psi']:.2f} s"
)
print(f"paper, same case (NFOC alpha = 0.9, no disturbance): {paper.value:g} s ({paper.source})")
