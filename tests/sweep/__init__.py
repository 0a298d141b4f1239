"""Tests of the robustness sweeps (a stand-in runner and real runs)."""
