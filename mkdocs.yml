# The manual as a site: `make docs` (mkdocs build --strict, into the git-ignored site/).
#
# Why MkDocs + Material + mkdocstrings rather than Sphinx: the README and every page the
# code writes under results/ are Markdown already, and mkdocstrings' griffe reads the
# numpydoc docstrings statically (no import of numba kernels, Hydra or Gurobi), so
# the API pages need no reStructuredText and no working solver to build.
site_name: dicpp
site_description: Divide-et-impera coverage path planning for a UAV
docs_dir: docs
site_dir: site
# Every warning is an error (make docs also passes --strict): a broken link, a nav entry
# to a page that does not exist, a stale API name or a docstring griffe cannot parse.
strict: true
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

# The generated pages stay where the code writes them (results/...). MkDocs cannot link
# outside docs_dir, and a snippet include (pymdownx.snippets) would break those pages'
# relative links to their own charts and tables; the hook adds them to the site at their
# own paths instead, so their links work and a missing page fails the strict build.
hooks:
  - docs/hooks/results.py
exclude_docs: |
  /hooks/
  /generated/
watch:
  - dicpp
  - results
  - README.md

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: ["."]
          options:
            # Read the sources only: building the site imports no dicpp module.
            allow_inspection: false
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  # For a page that includes a file verbatim; a missing file fails the build.
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

nav:
  - Home: index.md
  - Concepts and semantics: concepts.md
  - Maps and importers: maps.md
  - Planners: planners.md
  - Planning at scale: scale.md
  - Campaigns and conf/: campaigns.md
  - "Evidence: family, seeds, timings": evidence.md
  - Beyond the thesis: beyond.md
  - From grid to flight: grid-to-flight.md
  - Troubleshooting: troubleshooting.md
  - Development: development.md
  - Benchmarks and studies: benchmarks.md
  - Results:
      - results.md
      - The report: results/report/README.md
      - Comparison with the thesis: results/report/comparison.md
      - Beyond the thesis (report): results/report/beyond.md
      - Does dividing pay (evidence): results/report/evidence.md
      - Art Gallery covers: results/beyond/agp_gap.md
      - Benchmark: results/bench/README.md
      - Scale: results/bench/scale.md
      - Scale, the thesis maps: results/bench/scale_thesis.md
      - Cell size: results/bench/cell_size.md
      - Revisions: results/bench/revisions.md
      - The raw rows: results/raw/README.md
  - API reference:
      - api/world.md
      - api/geometry.md
      - api/planning.md
      - api/tsp.md
      - api/io.md
      - api/campaign.md
      - api/report.md
      - api/errors.md
