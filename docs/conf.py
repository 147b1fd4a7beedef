# Sphinx configuration of the geardyn manual (scripts/build-docs.sh, `cmake --build build --target docs`).
# scripts/build-docs.sh stages these sources in the build tree with the generated reference pages
# (scripts/gen-reference.py) and passes the version of the built CLI (`geardyn --version`), the
# Doxygen XML of the public headers (for breathe) and the folder of the built Python module.
import os
import re
import sys

project = "geardyn"
author = "the geardyn authors"
release = version = os.environ.get("GEARDYN_DOCS_VERSION", "").rpartition(" ")[2] or "unknown"

extensions = ["myst_parser", "breathe", "sphinx.ext.autodoc"]
breathe_projects = {"geardyn": os.environ.get("GEARDYN_DOCS_DOXYGEN_XML", "doxygen-xml-not-built")}
breathe_default_project = "geardyn"
sys.path.insert(0, os.environ.get("GEARDYN_DOCS_PYTHONPATH", "python-module-not-built"))
autodoc_member_order = "bysource"
# Names the manual does not document, so nit-picky mode cannot resolve them: other libraries'
# types, nested private types (Impl, a law's OutputColumn seen from a derived law) and Doxygen's
# file pages (the API page renders the namespace).
nitpick_ignore_regex = [
    ("cpp:identifier", r"(Eigen|nlohmann|std|toml|ceres)(::.*)?"),
    ("cpp:identifier", r"Impl|OutputColumn"),
    ("ref", r".*_8hpp"),
    ("py:class", r"(os|pathlib|numpy|np)\..*"),
]
source_suffix = {".md": "markdown"}
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "figures", "benchmarks/results/*/**"]
# The benchmark harness's result pages (benchmarks/results/*.md, staged) skip heading levels.
suppress_warnings = ["myst.header"]
html_theme = "alabaster"
html_theme_options = {"page_width": "1100px"}
html_static_path = []


# The Python module's docstrings are reStructuredText with two habits of plain text, adapted here:
# absolute values written |c_ij| and |H| (reST substitutions: the bars are escaped), and a
# "name: meaning" paragraph whose continuation lines are indented (reST: a definition list that
# ends without a blank line; the continuation joins its paragraph). Literal blocks are kept.
def _adapt_docstring(app, what, name, obj, options, lines):
    out, literal = [], False
    for line in lines:
        indented = line[:1].isspace()
        if literal and line.strip() and not indented:
            literal = False
        if not literal:
            line = re.sub(r"\|(\w+)\|", r"\\|\1\\|", line)
            if indented and out and out[-1].strip() and not out[-1][:1].isspace():
                line = line.lstrip()
        out.append(line)
        if line.rstrip().endswith("::"):
            literal = True
    lines[:] = out


def setup(app):
    app.connect("autodoc-process-docstring", _adapt_docstring)
