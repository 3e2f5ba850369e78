#!/bin/sh
# Configures and builds into ./build (Release, Ninja): everything, or the CMake target given
# (`tools`: the CLI tools and the scene generator that Makefile.assets runs). Tools land in
# build/bin/.
set -eu
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" ${1:+--target "$1"}
