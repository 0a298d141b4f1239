"""Draw the Fig. 3 equivalent (boom luff at three fractional orders) from fresh runs.

Run: ``MPLBACKEND=Agg python examples/plot_luff_orders.py [OUT_DIR]`` (about 15 s). The full
reproduction (``telecrane reproduce``) draws this and every other figure of Section 4.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from telecrane.plotting import figure_output_cases, save_figure
from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
runs, baselines = {}, {}
for alpha in (1.0, 0.95, 0.9):
    label = f"alpha = {alpha:g}"
    runs[label] = simulate(paper_scenario("nfoc", alpha=alpha, disturbance="wind+faults", Ts=1e-2))
    baselines[label] = simulate(paper_scenario("nfoc", alpha=alpha, disturbance="none", Ts=1e-2))
fig = figure_output_cases(runs, "psi", baselines=baselines)
for p in save_figure(fig, out, "luff_orders"):
    print("wrote", p)
