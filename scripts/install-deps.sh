#!/bin/sh
# Installs every Debian 12 package that panorelight's build, tests and benchmarks need.
# Run as root (or through sudo) on a fresh Debian 12 machine. chromium and python3 (standard
# library only): the report's page and its WebGL2 viewer in headless Chromium (test_report,
# test_browser). ffmpeg (with libwebp): the report's day-of-sun animation (animated WebP,
# report_day.cpp; test_sun_day).
set -eu
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends \
  build-essential cmake ninja-build pkg-config git ca-certificates \
  libembree-dev libtbb-dev \
  libopenimageio-dev openimageio-tools libopenexr-dev \
  libtinygltf-dev libstb-dev nlohmann-json3-dev libglm-dev libcli11-dev libfmt-dev libeigen3-dev \
  libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libglfw3-dev libgbm1 \
  zlib1g-dev libzstd-dev libqhull-dev libmeshoptimizer-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  assimp-testmodels gnuplot-nox ffmpeg chromium \
  blender python3 python3-numpy \
  clang clang-format libclang-rt-14-dev
# The Khronos glTF-Validator for tests/test_gltf_validator.cpp (pinned by its package-lock.json).
command -v npm > /dev/null || $SUDO apt-get install -y --no-install-recommends nodejs npm
npm ci --prefix "$(dirname "$0")/../tests/validator" --prefer-offline --no-audit --no-fund ||
  echo "install-deps.sh: warning: npm ci failed (offline?): test_gltf_validator will be skipped" >&2
