cmake_minimum_required(VERSION 3.22)
# cmake -DSOURCE_DIR=<repo> -P cmake/check_layering.cmake
#
# Checks every #include of src/vos/ against the stages' vos.module files: a library file may
# include its own stage and its declared DEPENDS (transitively), a *_test.cpp also its
# TEST_DEPENDS; nothing includes another stage by a relative path. The per-stage include
# roots (cmake/VosStages.cmake) already make a backward include fail to compile; this check
# also covers headers that no file of their own stage includes, and names the rule broken.
# Registered as the CTest test `layering`; exits non-zero listing every violation.
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "usage: cmake -DSOURCE_DIR=<repo> -P check_layering.cmake")
endif()
set(VOS_STAGE_ROOT ${SOURCE_DIR}/src/vos)
include(${CMAKE_CURRENT_LIST_DIR}/VosStages.cmake)

file(GLOB modules ${VOS_STAGE_ROOT}/*/vos.module)
set(stages "")
foreach(m ${modules})
  get_filename_component(dir ${m} DIRECTORY)
  get_filename_component(stage ${dir} NAME)
  list(APPEND stages ${stage})
  vos_read_module(${stage})
endforeach()

set(violations 0)
foreach(stage ${stages})
  vos_stage_closure(${stage} allowed)
  set(test_allowed ${allowed})
  foreach(d ${VOS_STAGE_${stage}_TEST_DEPENDS})
    vos_stage_closure(${d} more)
    list(APPEND test_allowed ${more})
  endforeach()
  file(GLOB files ${VOS_STAGE_ROOT}/${stage}/*.h ${VOS_STAGE_ROOT}/${stage}/*.cpp ${VOS_STAGE_ROOT}/${stage}/*.glsl)
  foreach(f ${files})
    set(ok ${allowed})
    set(kind "the library")
    if(f MATCHES "_test\\.(cpp|h)$" OR f MATCHES "_test_util\\.h$")
      set(ok ${test_allowed})
      set(kind "its tests")
    endif()
    file(STRINGS ${f} includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"" ENCODING UTF-8)
    foreach(line ${includes})
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*$" "\\1" inc "${line}")
      file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
      if(inc MATCHES "\\.\\./")
        message("${rel}: #include \"${inc}\": relative include across folders; use \"vos/<stage>/...\"")
        math(EXPR violations "${violations} + 1")
      elseif(inc MATCHES "^vos/([a-z_0-9]+)/")
        set(target ${CMAKE_MATCH_1})
        if(NOT target IN_LIST ok)
          message("${rel}: #include \"${inc}\": stage ${stage} (level ${VOS_STAGE_${stage}_LEVEL}) "
                  "does not declare ${target} for ${kind} (src/vos/${stage}/vos.module)")
          math(EXPR violations "${violations} + 1")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

if(violations GREATER 0)
  message(FATAL_ERROR "layering: ${violations} include(s) break the stage order")
endif()
list(LENGTH stages n)
message("layering: ok (${n} stages)")
