"""The documentation site's sources: tutorials kept without outputs, nav and hooks consistent.

The site itself is built by ``docs/build.sh`` in CI (``mkdocs build --strict``, the tutorials
executed, links checked); these checks are the fast part that needs no doc tools.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "docs" / "tutorials").glob("*.ipynb"))


def test_there_are_two_tutorials():
    assert [p.name for p in NOTEBOOKS] == ["robustness_study.ipynb", "try_a_controller.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_tutorial_is_stored_without_outputs_and_its_code_compiles(path):
    nb = json.loads(path.read_text())
    assert nb["metadata"]["kernelspec"]["name"] == "python3"
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code
    for cell in code:
        assert cell.get("outputs") == [] and cell.get("execution_count") is None, (
            "commit the tutorials without outputs: the docs build executes them"
        )
        src = "".join(cell["source"])
        compile(src, f"{path.name}", "exec")


def test_every_nav_page_exists_or_is_optional_or_generated():
    text = (ROOT / "mkdocs.yml").read_text()
    nav = text[text.index("\nnav:") :]
    pages = re.findall(r":\s*([\w./-]+\.(?:md|ipynb))\s*$", nav, re.M)
    optional = re.findall(r"^\s+-\s+([\w./-]+\.md)\s*$", text[: text.index("\nnav:")], re.M)
    assert "index.md" in pages and "reproduce/report.md" in optional
    for page in pages:
        if page in optional or page == "index.md":
            continue
        assert (ROOT / "docs" / page).is_file(), f"mkdocs.yml lists a missing page: {page}"


def test_readme_links_become_site_links():
    import importlib.util

    spec = importlib.util.spec_from_file_location("site_hooks", ROOT / "docs" / "site_hooks.py")
    hooks = importlib.util.module_from_spec(spec)
    pytest.importorskip("mkdocs")
    spec.loader.exec_module(hooks)
    text = "![x](docs/figures/a.png) see `docs/gym.md` and `docs/nope.md`"
    out = hooks.readme_as_index(text, ROOT / "docs")
    assert out == "![x](figures/a.png) see [`docs/gym.md`](gym.md) and `docs/nope.md`"


def test_sphinx_roles_become_code_spans():
    import importlib.util

    pytest.importorskip("griffe")
    spec = importlib.util.spec_from_file_location("site_griffe", ROOT / "docs" / "site_griffe.py")
    ext = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ext)
    text = "Use :func:`telecrane.simulate.simulate` or :class:`~telecrane.crane.CraneModel`, so::"
    assert ext.sphinx_to_markdown(text) == "Use `telecrane.simulate.simulate` or `CraneModel`, so:"
    assert ext.sphinx_to_markdown("a\n  ::\n") == "a\n\n"
