#!/bin/sh
# Builds (if needed) and runs the whole test suite with ctest; then, unless PANO_QUICK=1, the
# suite again under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/) and each
# libFuzzer target briefly (build-fuzz/).
set -eu
cd "$(dirname "$0")/.."
./scripts/build.sh
ctest --test-dir build --output-on-failure -j2
if [ "${PANO_QUICK:-0}" != "1" ]; then
  ./scripts/sanitize.sh
fi
