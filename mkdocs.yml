# The smqtool documentation site: MkDocs + Material + mkdocstrings (docs/index.md states the choice).
# Build it with `python -m smqtool.docs build` (offline; it stages docs/, draws the gallery, then runs
# MkDocs with --strict). Plain `mkdocs build` lacks the generated gallery page.
site_name: smqtool
site_description: Analysis and design of SmQ aerial platforms
docs_dir: docs
site_dir: smqtool-out/site
use_directory_urls: false
strict: true
theme:
  name: material
  font: false          # no Google Fonts: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
      slugify: !!python/object/apply:pymdownx.slugs.slugify {kwds: {case: lower}}   # keeps β, J̄: GitHub's anchors
  - pymdownx.superfences
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started:
      - Installation: install.md
      - Tutorial (Python): tutorial.md
      - Gallery: gallery.md
  - User guide:
      - Commands and conventions: usage.md
      - check-design: check-design.md
      - feasible-set: feasible-set.md
      - allocate: allocate.md
      - certify-trajectory: certify-trajectory.md
      - simulate: simulate.md
      - Campaigns (simulate --runs): campaigns.md
      - plan: planning.md
      - run: run.md
      - compare: compare.md
      - design sweep / optimize: design.md
      - The design studio (sweep files): studio.md
      - export mjcf: export.md
      - File formats: file-formats.md
      - Plants: plants.md
      - Simulation reports: reports.md
      - Interactive 3-D views: interactive.md
      - The MuJoCo model: mujoco.md
      - Robustness and faults: robust.md
  - Theory:
      - Conventions and errata: conventions.md
      - Derivations: derivations.md
      - Architecture: architecture.md
      - Measured performance: performance.md
      - Development: development.md
  - API reference:
      - Overview (smqtool): api/index.md
      - smqtool.io: api/io.md
      - smqtool.allocation: api/allocation.md
      - smqtool.wrenchset: api/wrenchset.md
      - smqtool.trajectory: api/trajectory.md
      - smqtool.robust: api/robust.md
      - smqtool.planning: api/planning.md
      - smqtool.simulation: api/simulation.md
      - smqtool.campaign: api/campaign.md
      - smqtool.studio: api/studio.md
