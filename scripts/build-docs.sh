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
# Needs python3-sphinx and python3-myst-parser (Debian).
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

# -W: warnings are errors; --keep-going: report all of them; -n: nit-picky (every reference resolves).
GEARDYN_DOCS_VERSION=$("$geardyn" --version) "$sphinx" -W --keep-going -n -q -b html -d "$build/docs/doctrees" "$stage/docs" "$build/docs/html"
echo "build-docs.sh: wrote $build/docs/html/index.html"
