#!/usr/bin/env bash
# Builds the manual (docs/) into BUILD_DIR/docs/html with Sphinx, warnings as errors (so a broken
# internal link or reference fails the build); `cmake --build BUILD_DIR --target docs` runs it.
#
#   bash scripts/build-docs.sh [BUILD_DIR [GEARDYN]]   (default: build, and BUILD_DIR/geardyn, built)
#
# The sources are staged in BUILD_DIR/docs/stage at their places in the source tree (docs/, and
# README.md, BENCHMARKS.md, data/golden/README.md, which the manual includes; benchmarks/results
# inside docs/, as pages), and the command reference is generated there from the built CLI
# (scripts/gen-reference.py): nothing generated is written into the source tree.
# The C++ API comes from the headers through Doxygen and breathe, the Python API from the built
# module (BUILD_DIR/python) through autodoc.
# Needs python3-sphinx, python3-myst-parser, python3-breathe and doxygen (Debian).
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-build}" && pwd)
geardyn=${2:-$build/geardyn}
[[ -x $geardyn ]] || { echo "build-docs.sh: no $geardyn (build it first: cmake --build $build --target geardyn_cli)" >&2; exit 2; }
sphinx=$(command -v sphinx-build) || { echo "build-docs.sh: sphinx-build not found (Debian: python3-sphinx python3-myst-parser)" >&2; exit 2; }

stage=$build/docs/stage
rm -rf "$stage"
mkdir -p "$stage/data/golden"
cp -r "$src/docs" "$stage/docs"
cp "$src/README.md" "$src/BENCHMARKS.md" "$stage/"
cp "$src/data/golden/README.md" "$stage/data/golden/"
# BENCHMARKS.md links its result pages and figures: staged as pages of the manual.
mkdir -p "$stage/docs/benchmarks"
cp -r "$src/benchmarks/results" "$stage/docs/benchmarks/results"
ln -s docs/benchmarks "$stage/benchmarks"   # its images, found relative to BENCHMARKS.md
python3 "$src/scripts/gen-reference.py" "$geardyn" "$stage/docs/reference"

# The C++ API from the public headers' comments: Doxygen XML for breathe (docs/reference/cpp-api.md).
doxygen=$(command -v doxygen) || { echo "build-docs.sh: doxygen not found (Debian: doxygen python3-breathe)" >&2; exit 2; }
mkdir -p "$build/docs/doxygen"
cat >"$build/docs/doxygen/Doxyfile" <<EOF
PROJECT_NAME     = geardyn
INPUT            = $src/include/geardyn
FILE_PATTERNS    = *.hpp
STRIP_FROM_PATH  = $src/include
EXTRACT_ALL      = YES
# No links from words to file pages: the manual renders the namespace, not the files.
AUTOLINK_SUPPORT = NO
GENERATE_HTML    = NO
GENERATE_LATEX   = NO
GENERATE_XML     = YES
XML_OUTPUT       = $build/docs/doxygen/xml
QUIET            = YES
WARN_LOGFILE     = $build/docs/doxygen/warnings.log
EOF
rm -rf "$build/docs/doxygen/xml"
"$doxygen" "$build/docs/doxygen/Doxyfile"
export GEARDYN_DOCS_DOXYGEN_XML=$build/docs/doxygen/xml

# The Python module for autodoc (docs/reference/python-api.md), as this build staged it.
[[ -f $build/python/geardyn/__init__.py ]] || { echo "build-docs.sh: no Python module in $build/python (configure with -DGEARDYN_PYTHON=ON)" >&2; exit 2; }
export GEARDYN_DOCS_PYTHONPATH=$build/python

# -W: warnings are errors; --keep-going: report all of them; -n: nit-picky (every reference resolves).
GEARDYN_DOCS_VERSION=$("$geardyn" --version) "$sphinx" -W --keep-going -n -q -b html -d "$build/docs/doctrees" "$stage/docs" "$build/docs/html"
echo "build-docs.sh: wrote $build/docs/html/index.html"
