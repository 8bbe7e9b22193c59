# The API reference and design notes: `mkdocs build --strict` writes site/ (not in git).
site_name: gantry
site_description: L2-gain (H-infinity) and gain-scheduled control of a flexible gantry-robot beam (Rieber 2001)
docs_dir: docs
site_dir: site
theme: readthedocs
strict: true
validation:
  links:
    absolute_links: ignore
    unrecognized_links: ignore
nav:
  - Home: index.md
  - API reference: api.md
  - Design notes:
      - Architecture: architecture.md
      - Model: model.md
      - Motion profiles: motion.md
      - Synthesis: synthesis.md
      - LTI design: lti_design.md
      - GS design: gs_design.md
      - Simulation: simulation.md
      - Sampling study: sampling.md
      - Weight tuning: tuning.md
      - Foxglove logs: foxglove.md
      - Report format: report.md
      - Uncertainty and ensembles: uncertainty.md
      - Robustness: robustness.md
      - Namerikawa benchmarks: namerikawa.md
      - Reliability: reliability.md
      - Performance: performance.md
      - GS investigation: gs_investigation.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
