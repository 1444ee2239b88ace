# The `vos` program: one file per sub-command (cmd_<name>.cpp), registered in cli.cpp; main.cpp
# turns errors into exit codes. It sits above every stage and may use all of them. Everything
# but main.cpp is the library vos_cli, so fuzz/fuzz_cli.cpp can link the real parser.
file(GLOB cmd_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM cmd_srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(vos_cli STATIC ${cmd_srcs})
target_include_directories(vos_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vos_cli PUBLIC vos_core vos_io vos_phantom vos_surface vos_model vos_previs vos_compose
                                     vos_render vos_quality vos_exchange vos_view CLI11::CLI11
                                     nlohmann_json::nlohmann_json)
target_compile_definitions(vos_cli PRIVATE VOS_VERSION="${PROJECT_VERSION}")
add_executable(vos main.cpp)
target_link_libraries(vos PRIVATE vos_cli)
set_target_properties(vos PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Optional MPI (Open MPI from Debian, `setup.sh --with-mpi`): `mpirun -np N vos precompute`
# splits the cast over ranks (cmd/vos/mpi_world.h, docs/scale.md). Only the program links MPI.
if(VOS_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(vos_cli PUBLIC MPI::MPI_C)
  target_compile_definitions(vos_cli PRIVATE VOS_WITH_MPI=1)
  if(VOS_BUILD_TESTS)
    find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec REQUIRED)
    add_test(NAME mpi_precompute
             COMMAND bash ${CMAKE_SOURCE_DIR}/tests/mpi_precompute_test.sh ${MPIEXEC_PROGRAM} $<TARGET_FILE:vos>)
  endif()
endif()
if(VOS_BUILD_TESTS)
  add_subdirectory(tests)  # vos_cli_tests: the built program run as a subprocess
endif()
