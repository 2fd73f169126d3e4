# The documentation site: `pip install -e '.[docs]'`, then `mkdocs serve` to read
# it while editing or `mkdocs build --strict` (tests/test_docs.py does) to build
# site/ and fail on a broken link or a missing API reference.
site_name: motive
site_description: Represent, store, classify and view articulated human movement symbolically
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

extra_css:
  - stylesheets/extra.css

nav:
  - Home: index.md
  - Conventions: conventions.md
  - The library format: library-format.md
  - The motive command: commands.md
  - Classes: classes.md
  - Capture: capture.md
  - Recognition: recognition.md
  - Store and batch work: store.md
  - Evaluation: evaluation.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Limits and bad input: limits.md
  - Working on motive: development.md
  - API reference: api.md

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: [!relative $config_dir]   # the repository, wherever mkdocs runs from
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: numpy
            # The package's docstrings are numpydoc with prose in their
            # Parameters sections; griffe's guesses at those are not errors.
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            members_order: source
            heading_level: 3

validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
