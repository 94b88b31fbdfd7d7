# The documentation site: `mkdocs build` (full: executes the tutorials) or
# `ANNULUS_DOCS_EXECUTE=false mkdocs build` (fast: the test suite's variant, tests/test_docs.py).
# Needs the `docs` extra: pip install -e '.[docs]'. Strict: any warning (a broken link or
# anchor, a page missing from nav, a docstring mkdocstrings cannot parse) fails the build.
site_name: annulus
site_description: >-
  Faceted wrinkling of a contracted annulus: a Föppl–von Kármán reference solver on
  scikit-fem, with the cone-triangle model of Pal, Pocivavsek & Witten.
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  make_model_figures.py
  _hooks.py
  _griffe.py
hooks:
  - docs/_hooks.py

nav:
  - Getting started: index.md
  - Tutorials:
      - tutorials/README.md
      - tutorials/01_kirchhoff_plate.py
      - tutorials/02_fvk_forms.py
      - tutorials/03_cylinder_newton.py
      - tutorials/04_buckling.py
      - tutorials/05_inner_lame.py
      - tutorials/06_paper_figures.py
      - tutorials/07_dynamic_wavenumber.py
      - tutorials/08_work_precision.py
  - Theory:
      - The FvK model and its solver: theory.md
      - Bending elements: elements.md
      - Exact kinematics: exact.md
      - Exact kinematics in every scene: exact_scenes.md
      - FvK and exact side by side: exact_comparison.md
      - The cone model: model.md
      - Observables: observables.md
      - Glossary: glossary.md
  - Reproducing the paper:
      - Claims and gallery: reproducing.md
      - The residual hoop strain (Fig. 4b): hoop_strain.md
      - Wavenumber selection: wavenumber.md
      - The dynamic wavenumber study: wavenumber_study.md
      - The wavenumber over (t, w): wavenumber_grid.md
      - Does the wavenumber arrest?: wavenumber_arrest.md
      - Unequal wrinkles and the energy: wavelength_spread.md
  - User guide:
      - Runs: inner_lame.md
      - Scene keys: scene_keys.md
      - Rim variants and the Lamé problem: scenes.md
      - Results: results.md
      - Sweeps: sweeps.md
      - Figures: figures.md
      - The dynamic protocol: dynamics.md
  - Verification:
      - Validation cases: validation.md
      - Robustness: robustness.md
  - Performance:
      - Run time against error: performance.md
      - The tangent kernel: assembly.md
      - Linear solvers: linear_solvers.md
  - API: api.md
  - Contributing:
      - Architecture and extending: contributing.md
      - Testing: contributing_tests.md

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.py"]
      execute: !ENV [ANNULUS_DOCS_EXECUTE, true]
      allow_errors: false
      cache: false
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            merge_init_into_class: true
            extensions:
              - dataclasses  # first: OwnDefaults needs the dataclasses' __init__ signatures
              - docs/_griffe.py:OwnDefaults
