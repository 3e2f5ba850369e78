# The library: all real work lives here (no argv, no exit()). One concern per file.
# Sources by pipeline stage, headers mirrored under include/panorelight/<stage>/; headers
# internal to a stage beside its sources.
set(PANO_STAGES core io math shade scene bake tiles fit pack relight report)
set(PANO_LIB_SOURCES)
foreach(stage ${PANO_STAGES})
  file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${stage}/*.cpp)
  list(APPEND PANO_LIB_SOURCES ${stage_sources})
endforeach()
file(GLOB PANO_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/*.cpp)
# The GLSL snippets (src/gl/*_glsl.cpp, glsl_version.cpp) are text and make no GL call: they are
# in the core library, so the report writes the WebGL2 viewer's shaders from them without GL.
file(GLOB PANO_GLSL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/*_glsl.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gl/glsl_version.cpp)
list(REMOVE_ITEM PANO_GL_SOURCES ${PANO_GLSL_SOURCES})
list(APPEND PANO_LIB_SOURCES ${PANO_GLSL_SOURCES})

add_library(panorelight STATIC ${PANO_LIB_SOURCES})
target_include_directories(panorelight PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(panorelight PUBLIC PANO_VERSION="${PROJECT_VERSION}"
  GLM_FORCE_XYZW_ONLY)
target_link_libraries(panorelight
  PUBLIC glm::glm nlohmann_json::nlohmann_json fmt::fmt Threads::Threads pano_flags
  PRIVATE pano_warnings embree TBB::tbb OpenImageIO::OpenImageIO OpenEXR::OpenEXR
          TinyGLTF::TinyGLTF Eigen3::Eigen ZLIB::ZLIB zstd::libzstd_shared Qhull::qhull_r
          meshoptimizer::meshoptimizer)

if(PANO_BUILD_GL AND PANO_GL_SOURCES)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
  pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
  find_package(glfw3 3.3 REQUIRED)
  add_library(panorelight_gl STATIC ${PANO_GL_SOURCES})
  target_link_libraries(panorelight_gl PUBLIC panorelight PkgConfig::EPOXY PkgConfig::EGL glfw
    PRIVATE pano_warnings)
endif()
