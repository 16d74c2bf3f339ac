site_name: hexopt
site_description: Whole-body trajectories for legged robots on rough terrain
docs_dir: docs
site_dir: site
strict: true
hooks:
  - docs/_hooks/option_tables.py
  - docs/_hooks/unit_brackets.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 3
            members_order: source
            separate_signature: true
            show_signature_annotations: true
            merge_init_into_class: true
            filters: ["!^_"]
exclude_docs: |
  _hooks/
theme:
  name: readthedocs
  navigation_depth: 3
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - fenced_code
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - 1. Train a foothold cost model: tutorials/01-foothold-cost-model.md
      - 2. Footsteps on your own map: tutorials/02-footsteps-on-your-map.md
      - 3. Optimise and verify a trajectory: tutorials/03-optimise-and-verify.md
      - 4. Bring your own robot: tutorials/04-bring-your-own-robot.md
      - 5. Compare solvers: tutorials/05-compare-solvers.md
      - "6. Does it walk? Replay in MuJoCo": tutorials/06-does-it-walk.md
      - 7. Compare solvers on your problems: tutorials/07-compare-solvers-at-scale.md
      - 8. Learn the foothold cost from simulated walks: tutorials/08-learn-by-reinforcement.md
      - 9. Script a parameter sweep: tutorials/09-script-a-sweep.md
  - Solver comparison: solver-comparison.md
  - The foothold cost map: cost-map.md
  - Reference:
      - Problem files: reference/problem-file.md
      - Output files: reference/trajectory-file.md
      - The NLP's formulation: reference/nlp-formulation.md
      - Command line: reference/cli.md
      - Replay results: reference/replay-results.md
      - Python API:
          - The front door: reference/api/index.md
          - Each stage alone: reference/api/stages.md
          - Errors: reference/api/errors.md
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
