site_name: microrts-bt-gp
site_description: MicroRTS-faithful tactical combat environments and Baldwinian GP + Q-learning evolution of behaviour trees
docs_dir: docs
strict: true
exclude_docs: |
  _ext/
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  font: false
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            extensions:
              - docs/_ext/sphinx_roles.py:SphinxRoles
            members_order: source
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 2
            filters: ["!^_"]
nav:
  - Home: index.md
  - Environments: envs.md
  - The gridnet env: gridnet.md
  - Evolution and the gate: evolution.md
  - Experiments and reports: experiments.md
  - Results: results.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Protocol: protocol.md
  - MicroRTS rules: rules.md
  - Trace format: trace-format.md
  - API reference:
      - api/index.md
      - microrts_env: api/microrts_env.md
      - microrts_env.engine: api/engine.md
      - microrts_env.gridnet: api/gridnet.md
      - microrts_env.envs: api/envs.md
      - microrts_env.trace: api/trace.md
      - bt_gp: api/bt_gp.md
      - experiments: api/experiments.md
