"""Load a scenario file, change it, run it and compare one metric with the paper.

Run: ``MPLBACKEND=Agg python examples/scenario_file.py`` (about 10 s).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from telecrane.config import dump_scenario, load_scenario
from telecrane.metrics import output_metrics
from telecrane.paper_data import paper_value
from telecrane.simulate import simulate

# The shipped Section 4.1 scenario (NFOC alpha = 0.9, wind and faults), as a user would
# write it: a preset plus overrides.
text = """
description = "NFOC alpha = 1 without disturbances, 10 ms controller period"
Ts = 0.01

[preset]
controller = "nfoc"
alpha = 1.0
disturbance = "none"
"""
with tempfile.TemporaryDirectory() as tmp:
    path = Path(tmp) / "my_run.toml"
    path.write_text(text)
    scn = load_scenario(path)
    res = simulate(scn)
    # The fully resolved scenario, as saved beside every result: loading it gives `scn` back.
    resolved = dump_scenario(scn, Path(tmp) / "resolved.toml")
    assert load_scenario(resolved) == scn

m = output_metrics(res)
paper = paper_value("nfoc", "ts", "psi", alpha=1.0)
print(f"{scn.name}: status {res.status}, luff settling time {m.loc['ts', 'psi']:.2f} s")
print(f"paper: {paper.value:g} s ({paper.source})")
