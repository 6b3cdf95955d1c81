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
nav:
  - Home: index.md
  - Configuration: configuration.md
  - Sweeps and reports: sweeps.md
  - Reach studies: batch.md
  - Solvers: solvers.md
  - Dynamics: dynamics.md
  - Predicted hand paths: predictive.md
  - Initial postures: initial_postures.md
  - The scene: scene.md
  - Safety of configs: safety.md
  - Viewer: viewer.md
  - Export: export.md
  - Research results: research.md
  - Realism metrics: realism.md
  - Performance: performance.md
  - Writing plugins: plugins.md
  - How a run flows: architecture.md
  - Troubleshooting: troubleshooting.md
