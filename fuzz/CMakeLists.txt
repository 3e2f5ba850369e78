# libFuzzer targets (configure with CC=clang CXX=clang++ -DPANO_FUZZ=ON). Each target is
# built with ASan+UBSan and -fsanitize=fuzzer; seed corpora are under fuzz/corpus/<target>.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PANO_FUZZ needs clang (CC=clang CXX=clang++)")
endif()
target_compile_options(pano_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined)
target_link_options(pano_flags INTERFACE -fsanitize=address,undefined)
file(GLOB PANO_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${PANO_FUZZERS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE panorelight pano_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
