# The documentation site: `bash docs/build.sh` (what CI runs) or, for a live preview,
# `mkdocs serve` (the README page and the API pages build without the reproduce report; the
# build script adds it). Install the tools with `pip install -e ".[docs]"`.
site_name: telecrane
site_description: >-
  Telescopic boom crane simulation and neural fractional-order robust adaptive control
  (Tuan & Duong 2022), with baselines, disturbances, metrics and robustness sweeps.
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - content.code.copy
  palette:
    primary: indigo

# Warnings are errors (strict above); internal links and their #anchors are checked.
validation:
  nav:
    omitted_files: warn  # docs/site_hooks.py adds unlisted guides under "More guides"
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

exclude_docs: |
  build.sh
  site_hooks.py
  site_griffe.py
  __pycache__/

hooks:
  - docs/site_hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: true
      allow_errors: false
      include_source: true
      cache: false  # run the tutorials against the current code at every build
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/site_griffe.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]

# Pages that may be missing: another branch adds them, or the build script generates them.
# The hook in docs/site_hooks.py drops an absent one from the nav (and says so); any other
# missing page stays a strict-mode error.
extra:
  optional_pages:
    - export.md
    - animation.md
    - explore.md
    - reliability.md
    - compare.md
    - reproduce/report.md

nav:
  - Home: index.md
  - Guides:
      - The crane model: model.md
      - Fractional calculus: fractional.md
      - Controllers: controllers.md
      - Simulation: simulation.md
      - Reproducing the paper: reproduce.md
      - Robustness sweeps: sweeps.md
      - Gain tuning: tuning.md
      - Gymnasium environment: gym.md
      - python-control: control.md
      - Export: export.md
      - Animation: animation.md
      - Explorer: explore.md
      - Reliability: reliability.md
      - Comparing controllers: compare.md
      - Architecture: architecture.md
  - Tutorials:
      - Try a controller on the crane: tutorials/try_a_controller.ipynb
      - A robustness study: tutorials/robustness_study.ipynb
  - Reproduce report (quick run): reproduce/report.md
  - API reference:
      - telecrane: api/telecrane.md
      - telecrane.fractional: api/telecrane.fractional.md
      - telecrane.crane: api/telecrane.crane.md
      - telecrane.controllers: api/telecrane.controllers.md
      - telecrane.simulation: api/telecrane.simulation.md
      - telecrane.config: api/telecrane.config.md
      - telecrane.paper: api/telecrane.paper.md
      - telecrane.results: api/telecrane.results.md
      - telecrane.metrics: api/telecrane.metrics.md
      - telecrane.pycontrol: api/telecrane.pycontrol.md
