# The docs site: `bash .ci/docs` installs the docs extra and builds it strictly into site/.
site_name: graspforce
site_description: Grasping force optimization for multi-fingered, anthropomorphic hands
docs_dir: docs
site_dir: site
strict: true
# the scripts beside the pages are tools, not pages (docs/hooks.py, docs/gallery_conf.py, ...)
exclude_docs: |
  /*.py
  /generated/gallery/*.pickle
  /generated/gallery/*.json
# the gallery's timing table is built but not listed in the navigation
not_in_nav: |
  /generated/gallery/mg_execution_times.md
hooks:
  - docs/hooks.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
extra_css:
  - stylesheets/extra.css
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
plugins:
  - search
  - gallery:
      conf_script: docs/gallery_conf.py
      examples_dirs: examples
      gallery_dirs: docs/generated/gallery
      # every example runs at build time with its default arguments, except paper_grasps.py,
      # which compares every method on the three grasps (270 s here: over the 60 s budget)
      filename_pattern: "/(?!paper_grasps\\.py$)[^/]+\\.py$"
      ignore_pattern: "build_hands\\.py$"
      abort_on_example_error: false
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            # most docstrings are Google style (Args:, Attributes:), a few numpydoc
            # (Parameters / ----------): griffe tells them apart per docstring
            docstring_style: auto
            extensions:
              - docs/griffe_docstrings.py:NumpydocDialect
            docstring_options:
              default: google
              per_style_options:
                # the docstrings name units and shapes in prose and the signatures carry
                # few annotations: a parameter without a type is not an error here
                google: {warn_unknown_params: false, warn_missing_types: false}
                numpy: {warn_unknown_params: false, warn_missing_types: false}
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            show_submodules: false
            heading_level: 2
nav:
  - Home: index.md
  - Guide:
      - Getting started: guide/getting-started.md
      - Problems and solutions: guide/problems.md
      - Methods: guide/methods.md
      - Options and margins: guide/options.md
      - Real time and many grasps: guide/realtime.md
      - Grasp analysis: guide/analysis.md
      - Robustness: guide/robustness.md
      - The study and its report: guide/study.md
      - Beyond the paper: guide/beyond.md
  - Theory:
      - The problem: theory.md
      - Certificates and tolerances: certificates.md
      - The real-time kernel: realtime-kernel.md
  - The paper:
      - The paper and where we differ: paper.md
      - Fidelity, cell by cell: fidelity.md
      - Full study report: full-study/report.md
      - Robustness report: robustness/robustness.md
      - Neural network benchmark: neural.md
      - Barrier benchmark: barrier.md
  - Your own hand (MuJoCo):
      - hands.md
      - Shadow Dexterous Hand: hands/shadow.md
      - Adroit hand: hands/adroit.md
      - An underactuated tendon gripper: hands/tendon-gripper.md
      - Paper grasps verified: mujoco/verify_paper.md
  - Performance: performance.md
  - Command line: cli.md
  - API reference:
      - api/index.md
      - Top level: api/graspforce.md
      - graspforce.analysis: api/analysis.md
      - graspforce.mujoco: api/mujoco.md
      - graspforce.scenarios: api/scenarios.md
      - graspforce.robustness: api/robustness.md
      - graspforce.manipulation: api/manipulation.md
      - graspforce.errors: api/errors.md
  - Examples: generated/gallery
  - Development: development.md
  - Changelog: changelog.md
