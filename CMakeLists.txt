cmake_minimum_required(VERSION 3.22)
project(vos VERSION 0.2.0 LANGUAGES C CXX)

# vos — Volume on Surface. One static library per pipeline stage (src/vos/<stage>/),
# one test program per stage, the `vos` command in cmd/vos, benchmarks in bench/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VOS_BUILD_BENCH "Build the benchmark programs" ON)
option(VOS_WITH_VTK "Compare against VTK 9 in the benchmarks and the transfer-function tests (optional, needs libvtk9-dev)" OFF)
option(VOS_NATIVE "Tune for the build machine (-march=native)" OFF)
option(VOS_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; see fuzz/README.md)" OFF)
option(VOS_WITH_MPI "vos precompute over MPI ranks (needs libopenmpi-dev: setup.sh --with-mpi)" OFF)
set(VOS_SANITIZE "" CACHE STRING
    "Sanitizers for our code and tests (-fsanitize=...): address,undefined | thread | empty for none")

add_compile_options(-Wall -Wextra -Wpedantic)
# No FMA contraction anywhere: compose(), its reference, the exact references and the DVR
# promise bit-identical results across kernels, thread counts and -march settings, which
# needs every product and sum rounded separately (GCC contracts by default in C++ once
# -march enables FMA; clang contracts within expressions by default).
add_compile_options(-ffp-contract=off)
if(VOS_NATIVE)
  add_compile_options(-march=native)
endif()
if(VOS_SANITIZE)
  # Every report is fatal (no recovery), so a sanitizer finding fails the test that caused it.
  add_compile_options(-fsanitize=${VOS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${VOS_SANITIZE})
endif()
if(VOS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # libFuzzer's coverage feedback in every library
  add_compile_definitions(VOS_FUZZ)  # io/gdcm_guard.h leaves SIGABRT to libFuzzer
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(zstd CONFIG REQUIRED)  # libzstd-dev: compressed .vos sections
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)
# Transfer-function files: jsoncpp (the JSON parser VTK/ParaView read presets with), pugixml (Slicer XML).
find_package(jsoncpp CONFIG REQUIRED)
find_package(pugixml CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)  # mesh export (glTF 2.0)
find_package(CLI11 CONFIG REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
# The NIfTI-1/2 header layouts come from Debian's libnifti2-dev (nifti1.h, nifti2.h); the
# reader itself is ours (see src/vos/io/nifti_reader.cpp for why).
find_path(NIFTI_INCLUDE_DIR nifti1.h PATH_SUFFIXES nifti REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
# DICOM (src/vos/io/dicom_*.cpp) through Debian's libgdcm-dev; GDCM's VTK bindings are not used.
set(GDCM_SKIP_USE_VTK ON)
find_package(GDCM CONFIG REQUIRED)
include(cmake/ImGui.cmake)  # GLFW + Dear ImGui for the viewer (target vos_imgui)

if(VOS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# The pipeline, bottom to top (cmake/VosStages.cmake: each folder's vos.module declares its
# level and dependencies, and a stage can include only what it declares).
include(cmake/VosStages.cmake)
vos_add_stages(core io phantom surface model previs compose render quality exchange view)
target_compile_definitions(vos_core PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
target_include_directories(vos_core SYSTEM PUBLIC ${GLM_INCLUDE_DIR})
target_include_directories(vos_io PRIVATE ${NIFTI_INCLUDE_DIR})
if(VOS_WITH_VTK)
  # One find for every VTK user (the tests below, bench/): Debian's VTK 9.1 config resolves the
  # dependencies (X11, GLEW, MPI) of a module only when that module is requested, yet its
  # targets file names them for every module, so a find with fewer components fails.
  find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel FiltersCore
               FiltersGeneral ImagingCore RenderingCore RenderingOpenGL2 RenderingVolume
               RenderingVolumeOpenGL2 InteractionStyle)
endif()
if(VOS_WITH_VTK AND VOS_BUILD_TESTS)
  # Transfer functions compared with VTK's own vtkColorTransferFunction (skipped without VTK).
  target_link_libraries(vos_compose_tests PRIVATE ${VTK_LIBRARIES})
  target_compile_definitions(vos_compose_tests PRIVATE VOS_HAVE_VTK=1)
  vtk_module_autoinit(TARGETS vos_compose_tests MODULES ${VTK_LIBRARIES})
endif()
if(VOS_BUILD_TESTS)
  add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                                 -P ${CMAKE_SOURCE_DIR}/cmake/check_layering.cmake)
  include(cmake/ViewTests.cmake)  # viewer tests that need a display run under xvfb-run
  include(cmake/FidelityTests.cmake)  # issue #10 through the vos program
endif()

add_subdirectory(cmd/vos)
if(VOS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VOS_FUZZ)
  add_subdirectory(fuzz)
endif()
