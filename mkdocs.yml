site_name: dockbot
site_description: >-
  A PyTorch reference implementation of Weber, Wermter, Zochios, "Robot docking with neural vision and
  reinforcement": wake-sleep vision, a what-where associator and TD actor-critic, trained with local rules.
site_dir: site
docs_dir: docs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
exclude_docs: |
  hooks/
  make_figures.py

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      toggle:
        icon: material/weather-night
        name: Dark mode
    - scheme: slate
      toggle:
        icon: material/weather-sunny
        name: Light mode

hooks:
  - docs/hooks/includes.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            # The types are in the signatures, not repeated in the docstrings' Args.
            docstring_options:
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - md_in_html
  - def_list
  - footnotes
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite

nav:
  - Home: index.md
  - Quick start: quickstart.md
  - The main job: main-job.md
  - Phases:
      - Vision: phases/vision.md
      - Where: phases/where.md
      - RL: phases/rl.md
  - The eye in unseen scenes: eye.md
  - Deploy: deploy.md
  - The robot (ROS 2): robot.md
  - Gymnasium environment: env.md
  - Sweeps: sweeps.md
  - Results: results.md
  - Conventions of the world: world.md
  - Paper map: paper-map.md
  - Testing: testing.md
  - API:
      - api/index.md
      - Networks: api/networks.md
      - Data: api/data.md
      - World: api/world.md
      - Environments: api/envs.md
      - Phases: api/phases.md
      - Robots: api/robots.md
      - "Runtime: networks, eye, pilot": api/perception.md
      - Runs, checkpoints, config, errors: api/infrastructure.md
  - Changelog: changelog.md
