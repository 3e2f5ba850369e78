# Scene generators (added by the scenes work).
# pano-scenegen: deterministic glTF 2.0 scenes (scenes/gen/). The committed default scene
# lives in scenes/attic/ (regenerate with `pano-scenegen attic -o scenes/attic/attic.gltf`;
# tests/test_scenegen.cpp checks it never drifts); the large benchmark scene is generated at
# build time into <build>/scenes/large.glb; the outdoor courtyard (~15 MB) by Makefile.assets
# into scenes/courtyard/courtyard.glb (git-ignored), where the make-driven build looks for it.
file(GLOB PANO_SCENEGEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen/*.cpp)
list(REMOVE_ITEM PANO_SCENEGEN_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/gen/main.cpp)
add_library(pano_scenegen STATIC ${PANO_SCENEGEN_SOURCES})
target_include_directories(pano_scenegen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gen)
# Same arguments -> same bytes, whatever the compiler's contraction defaults.
target_compile_options(pano_scenegen PRIVATE -ffp-contract=off)
target_link_libraries(pano_scenegen PUBLIC panorelight
  PRIVATE pano_warnings OpenImageIO::OpenImageIO)

add_executable(pano-scenegen gen/main.cpp)
target_link_libraries(pano-scenegen PRIVATE pano_scenegen pano_cli pano_warnings)

set(PANO_LARGE_SCENE ${CMAKE_BINARY_DIR}/scenes/large.glb)
add_custom_command(OUTPUT ${PANO_LARGE_SCENE}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/scenes
  COMMAND pano-scenegen -q large -o ${PANO_LARGE_SCENE}
  DEPENDS pano-scenegen
  COMMENT "Generating the large benchmark scene ${PANO_LARGE_SCENE}"
  VERBATIM)
add_custom_target(scene-large ALL DEPENDS ${PANO_LARGE_SCENE})
