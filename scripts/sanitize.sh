#!/bin/sh
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), then each
# libFuzzer target for FUZZ_SECONDS (default 20) on its seed corpus (build-fuzz/, clang).
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPANO_SANITIZE=ON \
  -DPANO_BUILD_BENCH=OFF
cmake --build build-asan -j"$(nproc)"
# Mesa's llvmpipe and TBB keep allocations alive until exit: leaks are not checked.
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -LE no-sanitize
./scripts/fuzz.sh "${FUZZ_SECONDS:-20}"
