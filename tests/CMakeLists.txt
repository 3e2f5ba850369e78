# One googletest executable per tests/test_*.cpp; integration tests run the tools from
# <build>/bin as subprocesses (PANO_BIN_DIR) on data under tests/data (PANO_TEST_DATA).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(pano_testutil STATIC testutil.cpp golden.cpp lambert.cpp)
target_include_directories(pano_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pano_testutil PUBLIC panorelight GTest::gtest OpenImageIO::OpenImageIO
  PRIVATE pano_warnings)
target_compile_definitions(pano_testutil PUBLIC
  PANO_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  PANO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PANO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PANO_BUILD_DIR="${CMAKE_BINARY_DIR}")

# ctest labels, one kind per test file, so a developer can run a set (ctest -L unit):
#   unit         the library called in-process, seconds in all;
#   integration  the tools run as subprocesses (and make, and pano-bench --quick);
#   golden       images compared with references in tests/data/golden;
#   slow         a file whose tests take over ~30 s here, or over ~60 s under ASan (added to
#                its kind; scripts/sanitize.sh leaves them out: test_relight_attic,
#                test_shfit_chain and test_cpca_stream take 8, 3 and 25 s plain but 173, 129
#                and 125 s sanitized, a third of the sanitized run);
#   no-sanitize  the comparisons with Blender (its export and Cycles renders, minutes of
#                Blender time): the plain build only (scripts/sanitize.sh excludes the label);
#                the pano-bake paths they drive run under the sanitizers in the other bake tests.
# A test file in no list below is integration.
set(PANO_UNIT_TESTS test_bake_analytic test_cpca_relight test_envmap test_floor test_gl_es
  test_gl_nearfield test_gl_relight test_gl_sh
  test_blob test_grid_interp test_image test_lightgrid test_metrics test_pointlight test_raytrace
  test_enums test_occluders test_rect_light test_relight
  test_relight_view test_scene test_scene_bad test_scene_models test_sh test_shading test_shfit
  test_sun_path
  test_tiles)
set(PANO_GOLDEN_TESTS test_golden)
set(PANO_SLOW_TESTS test_bake_cli test_bake_gi test_blender test_cpca test_cpca_stream test_cycles
  test_faults test_make test_occluders_scenes test_relight_attic test_relight_cli test_report
  test_scenegen
  test_shfit_chain)
set(PANO_NO_SANITIZE_TESTS test_blender test_cycles)
#   browser      the report's WebGL2 viewer in headless Chromium (test_browser: about 2.5 minutes;
#                needs chromium, scripts/install-deps.sh; fails when it is missing); plain build
#                only (no-sanitize: the tools it runs are tested under the sanitizers elsewhere).
set(PANO_BROWSER_TESTS test_browser)

file(GLOB PANO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${PANO_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_gl" AND NOT TARGET panorelight_gl)
    continue()
  endif()
  # The sanitized build (scripts/sanitize.sh) runs all but the slow label: it does not build
  # those executables either (PANO_SANITIZE_SLOW=ON builds them).
  if(PANO_SANITIZE AND NOT PANO_SANITIZE_SLOW AND name IN_LIST PANO_SLOW_TESTS)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pano_testutil GTest::gtest_main pano_warnings)
  if(name MATCHES "^test_gl")
    target_link_libraries(${name} PRIVATE panorelight_gl)
  endif()
  if(name IN_LIST PANO_UNIT_TESTS)
    set(labels unit)
  elseif(name IN_LIST PANO_GOLDEN_TESTS)
    set(labels golden)
  elseif(name IN_LIST PANO_BROWSER_TESTS)
    set(labels browser no-sanitize)
  else()
    set(labels integration)
  endif()
  if(name IN_LIST PANO_SLOW_TESTS)
    list(APPEND labels slow)
  endif()
  if(name IN_LIST PANO_NO_SANITIZE_TESTS)
    list(APPEND labels no-sanitize)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR} TEST_LIST ${name}_TESTS)
  # gtest_discover_tests' PROPERTIES cannot carry a list (two labels): set the labels from a
  # script ctest includes after the discovered tests' own.
  set(label_script ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${label_script} "if(${name}_TESTS)\n"
    "  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${labels}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_script})
endforeach()

# The README's benchmark command works: pano-bench --quick (about 20 s here; its figures are
# not checked, the full run is `pano-bench --json`).
if(PANO_BUILD_BENCH)
  add_test(NAME bench_quick COMMAND ${CMAKE_BINARY_DIR}/bin/pano-bench --quick
    --work ${CMAKE_BINARY_DIR}/bench-quick-work)
  set_tests_properties(bench_quick PROPERTIES LABELS integration TIMEOUT 300
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endif()

# Formatting is a file (.clang-format), checked like a test.
find_program(PANO_CLANG_FORMAT clang-format)
if(PANO_CLANG_FORMAT)
  add_test(NAME format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-format.sh)
  set_tests_properties(format PROPERTIES LABELS unit)
endif()
