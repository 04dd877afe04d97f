# The documentation site: `make docs` builds it into site/ (strict: a warning fails the build).
site_name: monolayer
site_description: Physics of spreading epithelial monolayers (Trenado, Bonilla & Martínez-Calvo)
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.suggest

exclude_docs: |
  hooks/

hooks:
  - docs/hooks/generate.py

nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Tutorials:
      - Linear stability in five minutes: tutorials/linear_stability.py
      - A free-boundary run from Python: tutorials/free_boundary_run.py
      - A disc and its critical radius: tutorials/disc_critical_radius.py
      - A sweep on Dask: tutorials/dask_sweep.py
  - The model:
      - Model, base flow, critical contractility: model.md
      - Linear stability of the front: linear.md
      - Discs and rings: radial.md
      - Free-boundary solver: freeboundary.md
  - User guide:
      - Command line: reference/cli.md
      - Configuration (TOML): reference/configuration.md
      - Outputs: outputs.md
      - Parameter sweeps: sweeps.md
      - Morphology diagram: morphology.md
  - Validation:
      - Validation scripts: validation.md
      - The paper's long runs: paper_runs.md
      - Failure modes: freeboundary_open_problems.md
  - Gallery:
      - The paper's figures: gallery.md
      - The gallery run: gallery_run.md
  - API reference:
      - monolayer: reference/api.md
      - monolayer.radial: reference/api/radial.md
      - monolayer.freeboundary: reference/api/freeboundary.md
      - monolayer.sweep: reference/api/sweep.md
      - monolayer.examples: reference/api/examples.md
      - monolayer.levelset: reference/api/levelset.md
      - monolayer.analysis: reference/api/analysis.md
  - Changelog: changelog.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.py"]
      # make docs executes the tutorials (outputs in the pages); the test build does not
      # (the notebooks run in tests/test_tutorials.py)
      execute: !ENV [MONOLAYER_DOCS_EXECUTE, false]
      allow_errors: false
      include_source: true
      cache: false   # the outputs depend on the library, not only on the notebook
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_if_no_docstring: false
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            separate_signature: true
