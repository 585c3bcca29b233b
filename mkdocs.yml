site_name: dgpsolver
site_description: Every geometrico-static equilibrium of an under-constrained cable-driven parallel robot
docs_dir: docs
site_dir: site
use_directory_urls: false
strict: true

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            docstring_style: null
            show_signature_annotations: true
            separate_signature: true
            heading_level: 2

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: [!relative $config_dir]
      check_paths: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Commands:
      - solve: solve.md
      - taut: taut.md
      - igp: igp.md
      - search: realsearch.md
      - study: study.md
      - map: map.md
      - track: track.md
      - Input files: input.md
      - Output folders: output.md
      - Pictures: pictures.md
  - Theory:
      - The model and its root counts: theory/model.md
      - Proofs of completeness: theory/completeness.md
      - Special robots: theory/special.md
      - Quasi-static motion: theory/motion.md
      - How the engine works: theory/engine.md
  - How-to:
      - Design a robot without ambiguity: howto/design-without-ambiguity.md
      - Follow a trajectory: howto/follow-a-trajectory.md
      - Run a study on a Dask cluster: howto/dask-cluster.md
      - Read the records: howto/read-the-records.md
  - Benchmarks: benchmarks.md
  - Known limits: limits.md
  - Gallery: gallery/index.md
  - Changelog: changelog.md
  - Reference:
      - Python API:
          - Overview: api/index.md
          - Robot: api/robot.md
          - Input and output: api/io.md
          - solve: api/solve.md
          - taut: api/taut.md
          - igp: api/igp.md
          - map: api/map.md
          - track: api/track.md
          - search: api/search.md
          - study: api/study.md
          - plotting: api/plotting.md
          - protocols: api/protocols.md
      - Rust crates: rust.md
      - Development: development.md
