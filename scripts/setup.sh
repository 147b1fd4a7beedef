#!/usr/bin/env bash
# Installs geardyn's build dependencies (Debian packages) and builds it in ./build (Release).
# Usage: bash scripts/setup.sh [extra cmake arguments]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(cmake g++ make libsundials-dev libeigen3-dev libboost-program-options-dev libboost-dev
          googletest libgtest-dev libbenchmark-dev libtomlplusplus-dev nlohmann-json3-dev libceres-dev gnuplot-nox
          clang libclang-rt-14-dev   # clang + compiler-rt: the fuzzers (fuzz/run.sh)
          help2man                   # the man pages (build/man)
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib)  # the Python module
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
echo "setup: built ./build/geardyn" >&2
# build/env.sh: `. build/env.sh` makes every command in the README and the manual (docs/) work as written (geardyn and the
# Python module's interpreter first on PATH; see scripts/write-env.sh).
bash scripts/write-env.sh build
echo "setup: run '. build/env.sh' to put geardyn and python3 (the module's interpreter) first on PATH" >&2
