#!/bin/sh
# Fails when any C++ file in the project differs from .clang-format (run by ctest: format).
set -eu
cd "$(dirname "$0")/.."
files=$(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find lib tools tests bench scenes fuzz -name '*.[ch]pp')
[ -n "$files" ] || exit 0
clang-format --dry-run -Werror $files
