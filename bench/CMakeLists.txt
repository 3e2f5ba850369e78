# pano-bench: our figures against the machine's limits measured in the same run.
find_package(benchmark QUIET)
file(GLOB PANO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(PANO_BENCH_SOURCES)
  add_executable(pano-bench ${PANO_BENCH_SOURCES})
  target_link_libraries(pano-bench PRIVATE pano_cli pano_warnings OpenImageIO::OpenImageIO)
endif()
