#!/bin/sh
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for $1 seconds
# (default 60) on a copy of its seed corpus. Crashes are saved as build-fuzz/crash-*.
# -O0: the build (the whole library again, with clang) is most of this script's time; each
# target runs for a fixed time either way.
set -eu
cd "$(dirname "$0")/.."
SECS="${1:-60}"
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O0 -gline-tables-only -DNDEBUG" \
  -DPANO_FUZZ=ON -DPANO_BUILD_TESTS=OFF -DPANO_BUILD_BENCH=OFF -DPANO_BUILD_GL=OFF
cmake --build build-fuzz -j"$(nproc)" --target fuzz_lights fuzz_spec fuzz_gltf fuzz_artifacts fuzz_occluders
for t in lights spec gltf artifacts occluders; do
  # A missing seed corpus is an error, not an empty run.
  if [ ! -d fuzz/corpus/$t ]; then echo "fuzz.sh: error: fuzz/corpus/$t: no seed corpus" >&2; exit 1; fi
  mkdir -p build-fuzz/corpus-$t
  cp -r fuzz/corpus/$t/. build-fuzz/corpus-$t/
  # The JSON readers get the nesting / type-confusion dictionary.
  DICT=""
  if [ "$t" != spec ]; then DICT="-dict=fuzz/json.dict"; fi
  echo "== fuzz_$t for ${SECS}s"
  ASAN_OPTIONS=detect_leaks=0 ./build-fuzz/bin/fuzz_$t -max_total_time="$SECS" -rss_limit_mb=2048 \
    -timeout=10 $DICT -artifact_prefix=build-fuzz/crash-$t- -print_final_stats=1 build-fuzz/corpus-$t
done
