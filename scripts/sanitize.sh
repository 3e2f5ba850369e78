#!/bin/sh
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), then each
# libFuzzer target for FUZZ_SECONDS (default 20) on its seed corpus (build-fuzz/, clang).
# The sanitized run leaves out the `slow` label (whole-pipeline and fault-injection runs, half of
# the plain suite's time and 3-4x that under ASan, which kept CI over its hour): the code they
# drive is the code the unit, golden and other integration tests run sanitized, and the plain
# build runs them all. PANO_SANITIZE_SLOW=1 includes them.
set -eu
cd "$(dirname "$0")/.."
EXCLUDE="no-sanitize|slow"
SLOW=OFF
if [ "${PANO_SANITIZE_SLOW:-0}" = "1" ]; then EXCLUDE="no-sanitize"; SLOW=ON; fi
# -O1 -g1 (ASan's recommended optimisation, line tables for the reports) compiles far faster than
# RelWithDebInfo's -O2 -g; the OpenGL relighter (llvmpipe under ASan: slow, and it keeps its
# allocations) is tested by the plain build only.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DPANO_SANITIZE=ON \
  -DPANO_BUILD_BENCH=OFF -DPANO_BUILD_GL=OFF -DPANO_SANITIZE_SLOW=$SLOW
b0=$(date +%s)
cmake --build build-asan -j"$(nproc)"
echo "sanitize.sh: sanitized build $(( $(date +%s) - b0 )) s"
# TBB keeps allocations alive until exit: leaks are not checked.
s0=$(date +%s)
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -LE "$EXCLUDE"
echo "sanitize.sh: sanitized ctest $(( $(date +%s) - s0 )) s"

s1=$(date +%s)
./scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
echo "sanitize.sh: fuzz build and runs $(( $(date +%s) - s1 )) s"
