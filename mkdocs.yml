# The documentation site: `mkdocs serve` (live), `mkdocs build` (into target/site, out of git).
# Requirements: docs/requirements.txt. Generated pages (the configuration and CLI references) are
# filled in at build time by docs/hooks.py from the installed package (`pip install ./bindings`).
site_name: bottlegym
site_description: Gymnasium environments of a service robot's Pick-Up and Peg-in-Hole bottle actions
docs_dir: docs
site_dir: target/site
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  not_found: warn
exclude_docs: |
  gen_images.py
  hooks.py
  requirements.txt

theme:
  name: material
  # No web fonts: the site loads nothing from elsewhere (tests/docs/test_site.py checks it).
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks.py

extra_css:
  - stylesheets/extra.css

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [bindings/python]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Environments:
      - envs/index.md
      - PegInHole: envs/peg-in-hole.md
      - PickUp: envs/pick-up.md
      - BottleDeposit: envs/bottle-deposit.md
      - PegInHoleControl: envs/peg-in-hole-control.md
      - PickUpControl: envs/pick-up-control.md
      - BottleDepositControl: envs/bottle-deposit-control.md
      - The UR5 arm: envs/arm.md
      - The scene: envs/scene.md
      - Visual servoing: envs/servo.md
  - Rendering and videos: rendering.md
  - Python: python.md
  - Paper reproduction: reproduction.md
  - Benchmarks: benchmarks.md
  - Scaling out on Ray: ray.md
  - Reliability: reliability.md
  - Reference:
      - Configuration: reference/configuration.md
      - Python API: reference/python-api.md
      - Command line: reference/cli.md
      - Rust API: reference/rust.md
      - Layout and module map: reference/layout.md
  - Version history: version-history.md
