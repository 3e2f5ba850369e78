cmake_minimum_required(VERSION 3.20)
project(panorelight VERSION 0.1.0 LANGUAGES C CXX)

# ---- options (all PANO_-prefixed, OFF unless they are the normal build) ------------------
option(PANO_BUILD_TESTS "Build the googletest suite" ON)
option(PANO_BUILD_BENCH "Build pano-bench" ON)
option(PANO_BUILD_GL "Build the OpenGL relighter (pano-glview)" ON)
option(PANO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PANO_SANITIZE_SLOW "With PANO_SANITIZE: also build the slow-label test executables" OFF)
option(PANO_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(PANO_CCACHE ccache)
if(PANO_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${PANO_CCACHE})
endif()

# ---- dependencies (Debian 12 packages; scripts/install-deps.sh) ---------------------------
find_package(Threads REQUIRED)
find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO 2.4 REQUIRED)
# Debian's OIIO 2.4 config lists /usr/include/opencv4 (an optional plugin's headers) among its
# include directories; we never include OpenCV, so drop it rather than install OpenCV.
foreach(_t OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    list(FILTER _inc EXCLUDE REGEX "opencv")
    set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_inc}")
  endif()
endforeach()
find_package(OpenEXR 3.1 REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)
find_package(glm 0.9.9 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)  # PNG container checks in the glTF texture loader
find_package(zstd 1.4 REQUIRED)  # the arrays of blob.hpp files (pointlight.bin)
find_package(Qhull 8 REQUIRED)  # convex hulls of point light grids (grid_interp.cpp)
find_package(meshoptimizer 0.18 REQUIRED)  # the occluder proxy's simplifier and codecs

# ---- warnings and flags: one interface target ---------------------------------------------
# Precise floating point everywhere (no -ffast-math): the bake, fit and metrics are
# reference paths whose values the tests pin. SIMD (AVX2) and FMA are fine.
add_library(pano_warnings INTERFACE)
target_compile_options(pano_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wno-missing-field-initializers)
# GCC 12 reports impossible overlaps in inlined std::string concatenation (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(pano_warnings INTERFACE -Wno-restrict)
endif()
add_library(pano_flags INTERFACE)
target_compile_options(pano_flags INTERFACE -march=x86-64-v3 -fno-fast-math)
if(PANO_SANITIZE)
  target_compile_options(pano_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(pano_flags INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(lib)
add_subdirectory(tools)
add_subdirectory(scenes)
# `tools`: what the make-driven asset build runs (every CLI tool and the scene generator),
# without the tests and benchmarks (README's first command builds this; run-tests.sh the rest).
add_custom_target(tools)
add_dependencies(tools ${PANO_TOOL_TARGETS} pano-scenegen)
if(PANO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PANO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PANO_FUZZ)
  add_subdirectory(fuzz)
endif()
