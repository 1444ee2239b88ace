# libFuzzer targets (fuzz/README.md): one fuzz_<name>.cpp per input format, each linked with
# -fsanitize=fuzzer on top of the build-wide sanitizers; make_seeds writes their seed corpora
# from the shared scans. Configure with the `fuzz` preset (clang 14, VOS_FUZZ=ON,
# VOS_SANITIZE=address,undefined); `--target vos_fuzz` builds only what fuzzing needs.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "VOS_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
set(fuzz_libs vos_core vos_io vos_model vos_compose)
add_custom_target(vos_fuzz)
foreach(src ${fuzz_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${fuzz_libs})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(vos_fuzz ${name})
endforeach()
# fuzz_cli parses the real command line, so it links the program's library (every stage).
target_link_libraries(fuzz_cli PRIVATE vos_cli)

add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE ${fuzz_libs} vos_cli ZLIB::ZLIB gdcmMSFF)
target_include_directories(make_seeds PRIVATE ${NIFTI_INCLUDE_DIR})
set_target_properties(make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
add_dependencies(vos_fuzz make_seeds)
