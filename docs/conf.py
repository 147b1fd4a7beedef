# Sphinx configuration of the geardyn manual (scripts/build-docs.sh, `cmake --build build --target docs`).
# scripts/build-docs.sh stages these sources in the build tree with the generated reference pages
# (scripts/gen-reference.py) and passes the version of the built CLI (`geardyn --version`).
import os

project = "geardyn"
author = "the geardyn authors"
release = version = os.environ.get("GEARDYN_DOCS_VERSION", "").rpartition(" ")[2] or "unknown"

extensions = ["myst_parser"]
source_suffix = {".md": "markdown"}
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "figures", "benchmarks/results/*/**"]
# The benchmark harness's result pages (benchmarks/results/*.md, staged) skip heading levels.
suppress_warnings = ["myst.header"]
html_theme = "alabaster"
html_theme_options = {"page_width": "1100px"}
html_static_path = []
