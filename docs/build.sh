#!/usr/bin/env bash
# Build the documentation site into site/ with warnings as errors (what CI runs).
#
#   bash docs/build.sh            # runs `telecrane reproduce --quick` for the report page
#   TELECRANE_DOCS_REPORT=results bash docs/build.sh   # reuse an existing reproduction
#
# Needs `pip install -e ".[docs]"`. The tutorials (docs/tutorials/*.ipynb) are executed by
# mkdocs-jupyter during the build; internal links and anchors are checked (mkdocs.yml).
set -euo pipefail
cd "$(dirname "$0")/.."
export MPLBACKEND=Agg
start=$(date +%s)

tmp=""
cleanup() { if [ -n "$tmp" ]; then rm -rf "$tmp"; fi; }
trap cleanup EXIT
if [ -z "${TELECRANE_DOCS_REPORT:-}" ] || [ ! -f "${TELECRANE_DOCS_REPORT}/report.md" ]; then
  tmp=$(mktemp -d)
  echo "docs: telecrane reproduce --quick (the report page) ..."
  telecrane reproduce --quick --out "$tmp/reproduce" --no-progress
  export TELECRANE_DOCS_REPORT="$tmp/reproduce"
fi
t_report=$(date +%s)
echo "docs: mkdocs build --strict ..."
mkdocs build --strict --site-dir "${SITE_DIR:-site}"
end=$(date +%s)
echo "docs: built ${SITE_DIR:-site}/ in $((end - start)) s (report $((t_report - start)) s," \
  "mkdocs $((end - t_report)) s)"
