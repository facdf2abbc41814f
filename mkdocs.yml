site_name: fsapio
site_description: Safety-assessment-driven collision avoidance for drone formations (FSA-PIO), with a Rust core
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
nav:
  - Home: index.md
  - Tour: tour.md
  - The method: method.md
  - "The zones: measurements": zones.md
  - Scenario files: scenario-format.md
  - Command line: command-line.md
  - Sweeps: sweeps.md
  - Figures: figures.md
  - Determinism: determinism.md
  - Learning environments: envs.md
  - Benchmarks: benchmarks.md
  - API reference: api.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
