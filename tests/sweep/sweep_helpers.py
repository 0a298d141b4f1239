"""Shared builders for the sweep tests (a stand-in spec around ``sweep_standin.run_case``)."""

from __future__ import annotations

import copy
from typing import Any

import pandas as pd

from telecrane.sweep import parse_spec
from telecrane.sweep.spec import register_runner

from . import sweep_standin

#: The stand-in runner, named by its package path (``tests.sweep.sweep_standin:run_case``): process
#: pools import it in their workers, so the repository root is on ``sys.path`` (pytest
#: ``pythonpath``) and on ``PYTHONPATH`` of the command-line subprocesses.
RUNNER = f"{sweep_standin.__name__}:run_case"

# The stand-in runner is trusted like a plug-in (spec files may name it without --allow-runner).
register_runner(RUNNER)

#: Columns that legitimately differ between two executions of the same sweep (timing only).
TIMING = ("wall_time",)


def standin_doc(draws: int = 20, design: str = "lhs", **sweep: Any) -> dict[str, Any]:
    """A parsed-TOML-like document: 2 controllers, 4 uncertain quantities, the stand-in runner."""
    return {
        "sweep": {
            "name": "standin",
            "draws": draws,
            "seed": 7,
            "design": design,
            "runner": RUNNER,
            **sweep,
        },
        "base": {"scenario": "inline", "config": copy.deepcopy(sweep_standin.BASE)},
        "controllers": {
            "a": {"set": {"controller.name": "a"}},
            "b": {"set": {"controller.name": "b", "controller.gain": 2.0}},
        },
        "params": {
            "plant.mp": {"dist": "uniform", "low": -0.5, "high": 1.0, "scale": "relative"},
            "plant.bp": {"dist": "loguniform", "low": 50.0, "high": 500.0},
            "wind.qw": {"dist": "normal", "mean": 1.0, "std": 0.3, "low": 0.0},
            "t_end": {"dist": "choice", "values": [2.0, 3.0]},
        },
    }


def standin_spec(draws: int = 20, **kw: Any):
    return parse_spec(standin_doc(draws, **kw))


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    """The table without timing columns, for exact comparisons between executions."""
    return df.drop(columns=list(TIMING)).reset_index(drop=True)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f'"{k}" = {_toml_value(x)}' for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} as TOML")


def to_toml(doc: dict[str, Any]) -> str:
    """Write a two-level document (tables of tables, as the sweep specs are) as TOML text.

    Nested tables below the second level become inline tables. (The test extra has no TOML
    writer; ``tomllib`` reads the result back, which the tests check.)
    """
    lines: list[str] = []
    for name, table in doc.items():
        as_table = {
            k: v
            for k, v in table.items()
            if isinstance(v, dict) and (name in ("controllers", "params") or k == "config")
        }
        lines.append(f"[{name}]")
        lines += [f'"{k}" = {_toml_value(v)}' for k, v in table.items() if k not in as_table]
        for k, sub in as_table.items():
            lines.append(f'[{name}."{k}"]')
            lines += [f'"{kk}" = {_toml_value(vv)}' for kk, vv in sub.items()]
        lines.append("")
    return "\n".join(lines)
