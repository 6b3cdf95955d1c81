site_name: motionpred
site_description: Optimization-based human upper-body motion prediction
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
# Pages listed here that do not exist (yet) are left out of the navigation by the hook.
hooks:
  - tools/mkdocs_existing_pages.py
nav:
  - Home: index.md
  - Configuration: configuration.md
  - Sweeps and reports: sweeps.md
  - Reach studies: batch.md
  - Solvers: solvers.md
  - Dynamics: dynamics.md
  - Safety of configs: safety.md
  - Viewer: viewer.md
  - Export: export.md
  - Research results: research.md
  - Realism metrics: realism.md
  - Performance: performance.md
  - Writing plugins: plugins.md
  - Troubleshooting: troubleshooting.md
