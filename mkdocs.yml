# The documentation site: `mkdocs build` (full: executes the tutorials) or
# `ANNULUS_DOCS_EXECUTE=false mkdocs build` (fast: the test suite's variant, tests/test_docs.py).
# Needs the `docs` extra: pip install -e '.[docs]'. Strict: any warning (a broken link or
# anchor, a docstring mkdocstrings cannot parse) fails the build.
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
