"""MkDocs hooks of the documentation site (``hooks:`` in ``mkdocs.yml``).

- The README becomes the home page (``index.md``): its ``docs/...`` links are made relative to
  the docs folder, and each ``docs/NAME.md`` in backticks becomes a link to that guide.
- The report of a reproduce run is added as ``reproduce/report.md`` (with its figures) when the
  environment variable ``TELECRANE_DOCS_REPORT`` names the output folder of
  ``telecrane reproduce`` (``docs/build.sh`` sets it after a ``--quick`` run).
- Pages listed in ``extra.optional_pages`` that are absent (a guide another branch adds, the
  report when no run was made) are dropped from the nav with an info line; any other missing
  page stays a strict-mode error. A guide ``docs/*.md`` that the nav does not list is added
  under "More guides" (with the title of its first heading), so a new guide never breaks the
  build and is never left out of the site.
"""

from __future__ import annotations

import logging
import os
import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.telecrane")

ROOT = Path(__file__).resolve().parents[1]
REPORT_ENV = "TELECRANE_DOCS_REPORT"
REPORT_PAGE = "reproduce/report.md"


def _report_dir() -> Path | None:
    d = os.environ.get(REPORT_ENV)
    if not d:
        return None
    p = Path(d)
    return p if (p / "report.md").is_file() else None


def _generated_pages() -> set[str]:
    pages = {"index.md"}
    if _report_dir() is not None:
        pages.add(REPORT_PAGE)
    return pages


def _filter_nav(items: list[Any], present, optional: set[str]) -> list[Any]:
    out: list[Any] = []
    for item in items:
        if isinstance(item, dict):
            ((title, value),) = item.items()
            if isinstance(value, list):
                kept = _filter_nav(value, present, optional)
                if kept:
                    out.append({title: kept})
                continue
            page = value
        else:
            title, page = None, item
        if isinstance(page, str) and page in optional and not present(page):
            log.info("nav: optional page %s is absent; left out of the nav", page)
            continue
        out.append(item)
    return out


def _nav_pages(items: list[Any]) -> set[str]:
    pages: set[str] = set()
    for item in items:
        value = next(iter(item.values())) if isinstance(item, dict) else item
        if isinstance(value, list):
            pages |= _nav_pages(value)
        elif isinstance(value, str):
            pages.add(value)
    return pages


def _title(path: Path) -> str:
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("# "):
            return line[2:].strip().strip("`")
    return path.stem


def on_config(config: Any) -> Any:
    """Drop absent optional pages from the nav; add guides that the nav does not list."""
    docs = Path(config["docs_dir"])
    generated = _generated_pages()
    optional = set(config["extra"].get("optional_pages", []))

    def present(page: str) -> bool:
        return page in generated or (docs / page).is_file()

    if config["nav"]:
        nav = _filter_nav(config["nav"], present, optional)
        listed = _nav_pages(nav)
        extra = [p for p in sorted(docs.glob("*.md")) if p.name not in listed]
        if extra:
            log.info("nav: guides not listed in mkdocs.yml, added: %s", [p.name for p in extra])
            nav.append({"More guides": [{_title(p): p.name} for p in extra]})
        config["nav"] = nav
    return config


def readme_as_index(text: str, docs_dir: Path) -> str:
    """The README with links rewritten for a page at the root of the docs folder."""
    text = text.replace("](docs/", "](")

    def link(m: re.Match[str]) -> str:
        name = m.group(1)
        if (docs_dir / name).is_file():
            return f"[`docs/{name}`]({name})"
        return m.group(0)

    return re.sub(r"`docs/([A-Za-z0-9_\-]+\.md)`", link, text)


def on_files(files: Files, config: Any) -> Files:
    """Add the README as the home page and, when made, the reproduce report."""
    docs = Path(config["docs_dir"])
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    files.append(File.generated(config, "index.md", content=readme_as_index(readme, docs)))
    rdir = _report_dir()
    if rdir is not None:
        files.append(
            File.generated(
                config, REPORT_PAGE, content=(rdir / "report.md").read_text(encoding="utf-8")
            )
        )
        for fig in sorted((rdir / "figures").glob("*")):
            if fig.is_file():  # every file the report may link: PNG, SVG, the GIF animation
                uri = f"reproduce/figures/{fig.name}"
                files.append(File.generated(config, uri, abs_src_path=str(fig)))
    return files
