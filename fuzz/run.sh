#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, toml++ header-only) in ./build-fuzz and runs one.
#
# Usage: bash fuzz/run.sh [TARGET] [SECONDS] [extra libFuzzer flags]
#   TARGET   model_file (default) or units
#   SECONDS  total fuzzing time (default 600)
# The working corpus is build-fuzz/corpus/TARGET, seeded from fuzz/seeds/TARGET and, for
# model_file, data/*.toml and tests/data/*.toml. Findings (crash-*, leak-*, timeout-*, oom-*) are
# written to build-fuzz/findings/TARGET/. Reproduce one with:
#   ./build-fuzz/fuzz/fuzz_TARGET build-fuzz/findings/TARGET/crash-...
# Fuzz one target at a time (-jobs=1): the fuzzers are single-threaded.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:-model_file}
seconds=${2:-600}
shift $(( $# > 2 ? 2 : $# ))
case "$target" in
  model_file) max_len=8192 ;;
  units) max_len=256 ;;
  *) echo "fuzz/run.sh: unknown target '$target' (model_file, units)" >&2; exit 2 ;;
esac

cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DGEARDYN_BUILD_FUZZERS=ON -DGEARDYN_BUILD_TESTS=OFF -DGEARDYN_PYTHON=OFF >/dev/null
cmake --build build-fuzz --target "fuzz_$target" -j"$(nproc)"

corpus=build-fuzz/corpus/$target
findings=build-fuzz/findings/$target
mkdir -p "$corpus" "$findings"
cp -n fuzz/seeds/"$target"/* "$corpus"/
if [ "$target" = model_file ]; then
  for f in data/*.toml tests/data/*.toml; do cp -n "$f" "$corpus/seed_$(basename "$f")"; done
fi

# detect_leaks: every leak is a finding; -timeout: a single input taking 10 s is a hang.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "./build-fuzz/fuzz/fuzz_$target" "$corpus" -max_total_time="$seconds" -max_len="$max_len" \
  -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/" "$@"
echo "fuzz: corpus $corpus has $(ls "$corpus" | wc -l) inputs" >&2
