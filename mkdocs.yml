site_name: hexopt
site_description: Whole-body trajectories for legged robots on rough terrain
docs_dir: docs
site_dir: site
strict: true
hooks:
  - docs/_hooks/option_tables.py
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
  - The foothold cost map: cost-map.md
  - Reference:
      - Problem files: reference/problem-file.md
      - Output files: reference/trajectory-file.md
      - Command line: reference/cli.md
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
