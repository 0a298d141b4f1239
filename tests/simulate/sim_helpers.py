"""Shared helper of the closed-loop tests: one cached run per distinct scenario per session."""

from __future__ import annotations

from telecrane.scenario import paper_scenario
from telecrane.simulation import simulate

_CACHE: dict = {}


def run_paper(engine: str | None = None, **kw):
    """``simulate(paper_scenario(**kw), engine)``, computed once per session per arguments."""
    key = (engine, tuple(sorted((k, repr(v)) for k, v in kw.items())))
    if key not in _CACHE:
        _CACHE[key] = simulate(paper_scenario(**kw), engine=engine)
    return _CACHE[key]
