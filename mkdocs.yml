site_name: pegsn
site_description: Pursuit-evasion games with sensor networks (Schenato, Oh, Sastry, Bose, ICRA 2005)
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Layers:
      - Sensor network: layers/network.md
      - Tracking: layers/tracking.md
      - Assignment: layers/assignment.md
      - Capture control: layers/control.md
      - Planning and following: layers/planning-following.md
      - The game and its pictures: layers/game.md
  - "Tutorial: plug in an algorithm": tutorial.md
  - Configuration: configuration.md
  - API reference: api.md
  - Errata to the paper: errata.md
markdown_extensions:
  - admonition
  - tables
  - toc: {permalink: true}
  - pymdownx.arithmatex: {generic: true}
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets: {base_path: ["."], check_paths: true}
extra_javascript:
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
