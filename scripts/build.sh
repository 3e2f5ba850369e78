#!/bin/sh
# Configures and builds everything into ./build (Release, Ninja). Tools land in build/bin/.
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
