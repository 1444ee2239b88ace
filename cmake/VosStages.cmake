# Pipeline stages: one static library `vos_<stage>` per folder src/vos/<stage>/ (every .cpp
# except *_test.cpp) and one GoogleTest program `vos_<stage>_tests` (every *_test.cpp).
#
# Each folder declares itself in a vos.module file (the idea of VTK's vtk.module):
#   NAME          the stage (= folder name)
#   LEVEL         its place in the pipeline; DEPENDS may only name stages of a lower level
#   DEPENDS       vos stages the library uses (transitive dependencies need not be repeated)
#   TEST_DEPENDS  further vos stages its tests use (a level no higher than the stage's own)
#   LIBRARIES     external CMake targets the library links (publicly)
#
# Layering is enforced by the compiler, not by convention: a stage does not see src/ as an
# include root. It sees only an include root of its own, ${CMAKE_BINARY_DIR}/include_roots/
# <target>/vos/, holding a symbolic link per stage it may use (itself and its declared
# dependencies, transitively). An #include of any other stage fails to compile with
# "No such file or directory". Tests get the same plus their TEST_DEPENDS and tests/.
# scripts/check_layering.py reads the same vos.module files and checks every #include of
# src/, cmd/ and bench/ (CI runs it), which also catches headers that only higher stages
# include.

if(NOT VOS_STAGE_ROOT)
  set(VOS_STAGE_ROOT ${CMAKE_SOURCE_DIR}/src/vos)
endif()

# Reads src/vos/<stage>/vos.module into VOS_STAGE_<stage>_{LEVEL,DEPENDS,TEST_DEPENDS,LIBRARIES}.
function(vos_read_module stage)
  set(file ${VOS_STAGE_ROOT}/${stage}/vos.module)
  if(NOT EXISTS ${file})
    message(FATAL_ERROR "stage ${stage}: ${file} is missing")
  endif()
  if(NOT CMAKE_SCRIPT_MODE_FILE)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  endif()
  file(STRINGS ${file} lines ENCODING UTF-8)
  foreach(key NAME LEVEL DEPENDS TEST_DEPENDS LIBRARIES)
    set(${key} "")
  endforeach()
  foreach(line IN LISTS lines)
    if(line MATCHES "^[ \t]*#" OR line STREQUAL "")
      continue()
    endif()
    if(NOT line MATCHES "^(NAME|LEVEL|DEPENDS|TEST_DEPENDS|LIBRARIES)([ \t].*)?$")
      message(FATAL_ERROR "${file}: unknown line '${line}'")
    endif()
    set(key ${CMAKE_MATCH_1})
    string(STRIP "${CMAKE_MATCH_2}" value)
    separate_arguments(value UNIX_COMMAND "${value}")
    set(${key} ${value})
  endforeach()
  if(NOT NAME STREQUAL stage)
    message(FATAL_ERROR "${file}: NAME is '${NAME}', expected '${stage}'")
  endif()
  if(NOT LEVEL MATCHES "^[0-9]+$")
    message(FATAL_ERROR "${file}: LEVEL must be a number")
  endif()
  foreach(key LEVEL DEPENDS TEST_DEPENDS LIBRARIES)
    set(VOS_STAGE_${stage}_${key} "${${key}}" PARENT_SCOPE)
  endforeach()
endfunction()

# The stages `stage` may use: itself and its DEPENDS, transitively (into `out`).
function(vos_stage_closure stage out)
  set(result ${stage})
  set(todo ${VOS_STAGE_${stage}_DEPENDS})
  while(todo)
    list(POP_FRONT todo s)
    if(NOT s IN_LIST result)
      list(APPEND result ${s})
      list(APPEND todo ${VOS_STAGE_${s}_DEPENDS})
    endif()
  endwhile()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# An include root holding links to the given stages only.
function(vos_include_root name out)
  set(root ${CMAKE_BINARY_DIR}/include_roots/${name})
  file(REMOVE_RECURSE ${root})
  file(MAKE_DIRECTORY ${root}/vos)
  foreach(s ${ARGN})
    file(CREATE_LINK ${VOS_STAGE_ROOT}/${s} ${root}/vos/${s} SYMBOLIC)
  endforeach()
  set(${out} ${root} PARENT_SCOPE)
endfunction()

# Declares every stage listed, in order. Checks the levels of all dependencies first.
function(vos_add_stages)
  foreach(stage ${ARGN})
    vos_read_module(${stage})
    set(VOS_STAGE_${stage}_LEVEL ${VOS_STAGE_${stage}_LEVEL} PARENT_SCOPE)
  endforeach()
  foreach(stage ${ARGN})
    foreach(kind DEPENDS TEST_DEPENDS)
      foreach(dep ${VOS_STAGE_${stage}_${kind}})
        if(NOT dep IN_LIST ARGN)
          message(FATAL_ERROR "stage ${stage}: ${kind} names unknown stage '${dep}'")
        endif()
        set(a ${VOS_STAGE_${stage}_LEVEL})
        set(b ${VOS_STAGE_${dep}_LEVEL})
        if(kind STREQUAL "DEPENDS" AND NOT b LESS a)
          message(FATAL_ERROR "stage ${stage} (level ${a}) may not depend on ${dep} (level ${b}): "
                              "a stage uses only lower stages")
        elseif(kind STREQUAL "TEST_DEPENDS" AND b GREATER a)
          message(FATAL_ERROR "tests of stage ${stage} (level ${a}) may not use ${dep} (level ${b})")
        endif()
      endforeach()
    endforeach()
  endforeach()
  foreach(stage ${ARGN})
    vos_stage_closure(${stage} allowed)
    vos_include_root(vos_${stage} root ${allowed})
    file(GLOB srcs CONFIGURE_DEPENDS ${VOS_STAGE_ROOT}/${stage}/*.cpp)
    file(GLOB tests CONFIGURE_DEPENDS ${VOS_STAGE_ROOT}/${stage}/*_test.cpp)
    list(REMOVE_ITEM srcs ${tests} "")
    set(deps "")
    foreach(d ${VOS_STAGE_${stage}_DEPENDS})
      list(APPEND deps vos_${d})
    endforeach()
    if(srcs)
      add_library(vos_${stage} STATIC ${srcs})
      target_include_directories(vos_${stage} PUBLIC ${root})
      target_link_libraries(vos_${stage} PUBLIC ${deps} ${VOS_STAGE_${stage}_LIBRARIES})
    else()  # a stage with headers only (so far)
      add_library(vos_${stage} INTERFACE)
      target_include_directories(vos_${stage} INTERFACE ${root})
      target_link_libraries(vos_${stage} INTERFACE ${deps} ${VOS_STAGE_${stage}_LIBRARIES})
    endif()
    # Text resources of the stage (src/vos/<stage>/glsl/*.glsl) compiled into the library as
    # vos::<stage>_embedded_files() (cmake/embed_files.cmake).
    file(GLOB glsl CONFIGURE_DEPENDS ${VOS_STAGE_ROOT}/${stage}/glsl/*.glsl)
    if(glsl)
      set(gen ${CMAKE_BINARY_DIR}/generated/vos_${stage}_embedded.cpp)
      add_custom_command(OUTPUT ${gen}
        COMMAND ${CMAKE_COMMAND} -DOUT=${gen} -DSTAGE=${stage} "-DFILES=${glsl}"
                -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
        DEPENDS ${glsl} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
        COMMENT "Embedding the GLSL of stage ${stage}" VERBATIM)
      target_sources(vos_${stage} PRIVATE ${gen})
    endif()
    if(VOS_BUILD_TESTS AND tests)
      set(test_allowed ${allowed})
      set(test_libs vos_${stage})
      foreach(d ${VOS_STAGE_${stage}_TEST_DEPENDS})
        vos_stage_closure(${d} more)
        list(APPEND test_allowed ${more})
        list(APPEND test_libs vos_${d})
      endforeach()
      list(REMOVE_DUPLICATES test_allowed)
      vos_include_root(vos_${stage}_tests test_root ${test_allowed})
      add_executable(vos_${stage}_tests ${tests})
      # The test root comes first so that it, not a dependency's root, decides what is visible.
      target_include_directories(vos_${stage}_tests BEFORE PRIVATE ${test_root} ${CMAKE_SOURCE_DIR}/tests)
      target_link_libraries(vos_${stage}_tests PRIVATE ${test_libs} GTest::gtest GTest::gtest_main)
      # Tests that check files of the source tree find it here (not through __FILE__, which
      # compiler caches may rewrite to a relative path).
      target_compile_definitions(vos_${stage}_tests PRIVATE VOS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
      gtest_discover_tests(vos_${stage}_tests DISCOVERY_TIMEOUT 60
        PROPERTIES ENVIRONMENT "VOS_SHARED_DATA=${CMAKE_SOURCE_DIR}/../shared/data")
    endif()
  endforeach()
endfunction()
