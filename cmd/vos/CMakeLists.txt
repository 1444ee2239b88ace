# The `vos` program: one file per sub-command (cmd_<name>.cpp), registered in main.cpp. It sits
# above every stage and may use all of them.
file(GLOB cmd_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(vos ${cmd_srcs})
target_link_libraries(vos PRIVATE vos_core vos_io vos_phantom vos_surface vos_model vos_previs vos_compose
                                  vos_render vos_quality vos_view CLI11::CLI11)
target_compile_definitions(vos PRIVATE VOS_VERSION="${PROJECT_VERSION}")
set_target_properties(vos PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
