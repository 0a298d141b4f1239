"""The import rules of docs/architecture.md, enforced on the source tree.

Every ``import telecrane...`` / ``from telecrane... import`` of every module is read with
:mod:`ast` (imports inside functions included), so a lazy import cannot hide a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"


def _imports() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {}
    for f in sorted((SRC / "telecrane").rglob("*.py")):
        parts = f.relative_to(SRC).with_suffix("").parts
        mod = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        tree = ast.parse(f.read_text(encoding="utf-8"), filename=str(f))
        deps: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                if node.module.split(".")[0] == "telecrane":
                    deps.add(node.module)
            elif isinstance(node, ast.ImportFrom) and node.level > 0:
                base = mod.split(".")[
                    : len(mod.split(".")) - node.level + (parts[-1] == "__init__")
                ]
                deps.add(".".join([*base, node.module] if node.module else base))
            elif isinstance(node, ast.Import):
                deps.update(a.name for a in node.names if a.name.split(".")[0] == "telecrane")
        graph[mod] = deps
    return graph


GRAPH = _imports()


def _within(name: str, packages: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


#: package -> the telecrane packages its modules may import (itself always allowed)
ALLOWED = {
    "telecrane.fractional": ("telecrane.errors",),
    "telecrane.paper": ("telecrane.errors",),  # the paper's facts: plain data, read by all
    "telecrane.crane": ("telecrane.errors", "telecrane.paper"),
    "telecrane.signals": ("telecrane.errors",),
    "telecrane.controllers": (
        "telecrane.errors",
        "telecrane.paper",
        "telecrane.crane",
        "telecrane.fractional",
        "telecrane.disturbances",  # the FOC oracle is handed the true disturbances
        "telecrane.signals",
        "telecrane.validation",  # the one type check (no string or boolean as a number)
    ),
}


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_layer_imports(package):
    bad = {
        (mod, dep)
        for mod, deps in GRAPH.items()
        if _within(mod, (package,))
        for dep in deps
        if not _within(dep, (package, *ALLOWED[package]))
    }
    assert not bad, f"{package} may import only {ALLOWED[package]}; found {sorted(bad)}"


def test_metrics_reads_results_and_knows_no_controller():
    deps = GRAPH["telecrane.metrics"]
    assert not any(_within(d, ("telecrane.controllers", "telecrane.simulation")) for d in deps)


def _package(mod: str) -> str:
    return ".".join(mod.split(".")[:2])


def test_one_place_where_plant_and_controllers_meet():
    """Only the simulation package imports both the disturbed plant and the controllers."""
    plant, ctrl = set(), set()
    for mod, deps in GRAPH.items():
        if any(_within(d, ("telecrane.simulation.plant",)) for d in deps):
            plant.add(_package(mod))
        if any(_within(d, ("telecrane.controllers",)) for d in deps):
            ctrl.add(_package(mod))
    assert plant & ctrl == {"telecrane.simulation"}, sorted(plant & ctrl)


def test_nothing_imports_the_deprecated_shims():
    """Old module paths kept for one release (they warn) are not used inside telecrane."""
    shims = (
        "telecrane.simulate",
        "telecrane.plant",
        "telecrane.paper_data",
        "telecrane.report_html",
        "telecrane.tuning_draws",
        "telecrane.crane.scenario",
    )
    bad = sorted(
        (mod, d) for mod, deps in GRAPH.items() for d in deps if d in shims and mod not in shims
    )
    assert not bad, bad


def test_the_graph_was_read():
    """The rules above are not vacuous: the packages exist and import something."""
    assert len(GRAPH) > 40
    assert "telecrane.errors" in GRAPH["telecrane.fractional.stream"]
    assert any(d.startswith("telecrane.crane") for d in GRAPH["telecrane.controllers.nfoc"])


#: The core modules drawn in docs/architecture.md's dependency diagram.
CORE = (
    "fractional", "crane", "controllers", "disturbances", "signals", "paper",
    "simulation", "results", "metrics", "scenario", "mismatch", "robust",
)  # fmt: skip


def _core_edges() -> set[tuple[str, str]]:
    edges = set()
    for mod, deps in GRAPH.items():
        a = mod.split(".")[1] if "." in mod else None
        for d in deps:
            b = d.split(".")[1] if "." in d else None
            if a in CORE and b in CORE and a != b:
                edges.add((a, b))
    return edges


def test_architecture_diagram_matches_the_imports():
    """docs/architecture.md's diagram lists exactly the imports between the core modules."""
    doc = (SRC.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
    start, end = "<!-- import-graph:start -->", "<!-- import-graph:end -->"
    assert start in doc and end in doc
    block = doc[doc.index(start) + len(start) : doc.index(end)]
    drawn = set()
    for line in block.splitlines():
        if "-->" in line:
            a, b = (p.strip() for p in line.split("-->"))
            drawn.add((a, b))
    code = _core_edges()
    fresh = "\n".join(f"  {a} --> {b}" for a, b in sorted(code))
    assert drawn == code, f"update the diagram in docs/architecture.md to:\n{fresh}"


def _write_diagram() -> None:
    """Rewrite the diagram block of docs/architecture.md from the source tree."""
    path = SRC.parent / "docs" / "architecture.md"
    doc = path.read_text(encoding="utf-8")
    start, end = "<!-- import-graph:start -->", "<!-- import-graph:end -->"
    lines = "\n".join(f"  {a} --> {b}" for a, b in sorted(_core_edges()))
    block = f"{start}\n```mermaid\ngraph TD\n{lines}\n```\n"
    path.write_text(doc[: doc.index(start)] + block + doc[doc.index(end) :], encoding="utf-8")


if __name__ == "__main__":  # python tests/test_architecture.py: redraw the diagram
    _write_diagram()
