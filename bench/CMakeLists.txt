# Benchmark programs: every bench_<name>.cpp here becomes one executable linked against all
# stage libraries. They are built by default but never run by ctest or CI.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
set(vos_all_stages vos_core vos_io vos_phantom vos_surface vos_model vos_previs vos_compose vos_render
                   vos_quality vos_view)

# VTK (VOS_WITH_VTK) is found once in the top-level CMakeLists.txt.

foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${vos_all_stages})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  if(VOS_WITH_VTK)
    target_compile_definitions(${name} PRIVATE VOS_HAVE_VTK=1)
    target_link_libraries(${name} PRIVATE ${VTK_LIBRARIES})
    vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
  endif()
endforeach()
