# The documentation site: python -m mkdocs serve (a live preview) or python -m mkdocs build --strict.
# It builds and reads offline: no web fonts, no analytics, no script or stylesheet from elsewhere.
site_name: viscospring
site_description: A sphere on a spring in a viscous fluid, solved by several numerical methods against the exact solution.
docs_dir: docs
site_dir: site
dev_addr: 127.0.0.1:8001  # mkdocs serve beside the service, which takes 8000
use_directory_urls: false  # plain .html files: the built site also reads from the file system
strict: true

theme:
  name: material
  font: false  # the system's fonts: nothing is fetched from Google Fonts
  language: en
  features:
    - navigation.sections
    - navigation.footer
    - toc.follow
    - search.highlight
  palette:
    - media: "(prefers-color-scheme: light)"
      scheme: default
      toggle:
        icon: material/weather-night
        name: Dark scheme
    - media: "(prefers-color-scheme: dark)"
      scheme: slate
      toggle:
        icon: material/weather-sunny
        name: Light scheme

plugins:
  - search

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

markdown_extensions:
  - admonition
  - tables
  - attr_list
  - md_in_html
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight:
      use_pygments: true

nav:
  - Overview: index.md
  - Using it:
      - The API: api.md
      - The page: page.md
      - Measure a fluid: measure.md
      - Sweeps and uncertainty: sweeps.md
      - The fluids: fluids.md
  - How it works:
      - Physics: physics.md
      - Methods: methods.md
      - Validation: validation.md
      - Speed: speed.md
  - Running it:
      - Serving: serving.md
      - Settings: settings.md
  - The code:
      - Development: development.md
      - Architecture: architecture.md
      - Dependencies: dependencies.md
