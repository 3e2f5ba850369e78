# One googletest executable per tests/test_*.cpp; integration tests run the tools from
# <build>/bin as subprocesses (PANO_BIN_DIR) on data under tests/data (PANO_TEST_DATA).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(pano_testutil STATIC testutil.cpp golden.cpp)
target_include_directories(pano_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pano_testutil PUBLIC panorelight GTest::gtest OpenImageIO::OpenImageIO
  PRIVATE pano_warnings)
target_compile_definitions(pano_testutil PUBLIC
  PANO_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  PANO_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PANO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PANO_BUILD_DIR="${CMAKE_BINARY_DIR}")

file(GLOB PANO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${PANO_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_gl" AND NOT TARGET panorelight_gl)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pano_testutil GTest::gtest_main pano_warnings)
  if(name MATCHES "^test_gl")
    target_link_libraries(${name} PRIVATE panorelight_gl)
  endif()
  # Integration tests need the tools built first. The comparisons with Blender (its export
  # and Cycles renders, minutes of Blender time) run in the plain build only: label
  # no-sanitize (scripts/sanitize.sh excludes it); the pano-bake paths they drive run under
  # the sanitizers in the other bake tests.
  set(labels "")
  if(name MATCHES "^test_(cycles|blender)$")
    set(labels no-sanitize)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS "${labels}"
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()

# Formatting is a file (.clang-format), checked like a test.
find_program(PANO_CLANG_FORMAT clang-format)
if(PANO_CLANG_FORMAT)
  add_test(NAME format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-format.sh)
endif()
