# Documentation site: `mkdocs build --strict` (CI: tests/test_docs.py). Why mkdocs-material
# and mkdocstrings: docs/about-docs.md.
site_name: varistiff
site_description: Modelling, simulation and control of variable stiffness actuators
docs_dir: docs
site_dir: site
strict: true
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# the API reference pages (reference/*.md) are generated at build time, one per module
hooks:
  - scripts/docs_api_pages.py

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight

plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.py"]
      execute: true
      allow_errors: false
      include_source: true
      cache: false  # always execute: the build proves the tutorials run today
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false

nav:
  - Home: index.md
  - Tutorials:
      - Quickstart: tutorials/quickstart.py
      - A custom cam joint: tutorials/custom_cam.py
      - The paper in ten minutes: tutorials/paper_in_ten_minutes.py
      - From bench measurements to a joint: tutorials/identification.py
      - An arm with a VSA in every joint: tutorials/arm.py
      - Stepping from Python, a Gymnasium policy: tutorials/stepping.py
      - VSA joints in MuJoCo, against a box: tutorials/mujoco_contact.py
  - Guide:
      - Architecture: architecture.md
      - Elastic elements: elements.md
      - Parameters: parameters.md
      - Dynamics: dynamics.md
      - Control: control.md
      - Optimal control (throws): optimal-control.md
      - Results: results.md
      - Metrics: metrics.md
      - Reproducing the paper: reproduce.md
      - Robustness: robustness.md
      - Safety (collisions): safety.md
      - Identification: identify.md
      - Reliability: reliability.md
      - Performance: performance.md
      - Stepping from Python: stepping.md
      - Embedding (C ABI): embedding.md
      - MuJoCo plugin: mujoco.md
      - Packaging: packaging.md
  - API reference: reference/index.md
  - About these docs: about-docs.md
