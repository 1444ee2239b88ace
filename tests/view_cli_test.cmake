cmake_minimum_required(VERSION 3.22)
# End-to-end tests of `vos view` through the real program (registered by cmake/ViewTests.cmake):
#   cmake -DVOS=<vos> -DWORK=<scratch dir> -DMODE=display|no-display -P tests/view_cli_test.cmake
# display     (under xvfb-run) a scripted run's screenshot equals `vos render` of the same
#             camera and the TF saved from the editor (PSNR >= 40 dB by `vos compare`), and a bad
#             script is one line naming its line, exit 1
# no-display  without DISPLAY/WAYLAND_DISPLAY: one line saying so and pointing to vos render, exit 1
if(NOT VOS OR NOT WORK OR NOT MODE)
  message(FATAL_ERROR "usage: cmake -DVOS=... -DWORK=... -DMODE=display|no-display -P view_cli_test.cmake")
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run_ok)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
endfunction()

# Expects exit status 1 and exactly one line on stderr starting with `prefix`.
function(run_fails prefix)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(STRIP "${err}" err)
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "expected exit 1, got ${rc}: ${ARGN}\n${out}\n${err}")
  endif()
  string(FIND "${err}" "\n" newline)
  string(FIND "${err}" "${prefix}" at)
  if(NOT newline EQUAL -1 OR NOT at EQUAL 0)
    message(FATAL_ERROR "expected one line starting with '${prefix}', got:\n${err}")
  endif()
  set(last_err "${err}" PARENT_SCOPE)
endfunction()

run_ok(${VOS} --quiet precompute phantom:fruit:48 --iso 40.5 --cones 3 --lines 8 -o ${WORK}/fruit.vos)

if(MODE STREQUAL "no-display")
  run_fails("vos: vos view: no display" ${CMAKE_COMMAND} -E env --unset=DISPLAY --unset=WAYLAND_DISPLAY
            ${VOS} view ${WORK}/fruit.vos)
  string(FIND "${last_err}" "vos render" hint)
  if(hint EQUAL -1)
    message(FATAL_ERROR "the no-display error does not point to vos render: ${last_err}")
  endif()
  message("view_no_display: ok (${last_err})")
  return()
endif()

# A scripted session: camera, TF edits, save the TF, screenshot.
file(WRITE ${WORK}/session.txt
"camera --az 35 --el 12 --zoom 1.1
tf-point opacity 120 0.8
tf-point color 120 0.2 0.4 1
select blend
save-tf ${WORK}/edited.json
screenshot ${WORK}/view.png
quit
")
run_ok(${VOS} view ${WORK}/fruit.vos --tf fruit --size 900x500 --script ${WORK}/session.txt)
# The VoS view is the window minus the 420-pixel panel. The saved TF holds data values and says so
# ("vosDataValues"), so vos render uses it as it is, without --no-rescale.
run_ok(${VOS} render ${WORK}/fruit.vos --tf ${WORK}/edited.json --az 35 --el 12 --zoom 1.1 --size 480x500
       --select blend -o ${WORK}/render.png)
run_ok(${VOS} compare ${WORK}/view.png ${WORK}/render.png --json)
string(JSON psnr_type TYPE "${last_out}" psnr)
if(psnr_type STREQUAL "NULL")
  set(psnr "inf (identical)")
else()
  string(JSON psnr GET "${last_out}" psnr)
  if(NOT psnr_type STREQUAL "NUMBER" OR psnr LESS 40)
    message(FATAL_ERROR "vos view screenshot vs vos render: PSNR ${psnr} dB < 40 (${last_out})")
  endif()
endif()
message("view_cli: screenshot vs vos render PSNR ${psnr} dB")

# Script errors: one line naming the script line, before any window opens (parse) or while running.
file(WRITE ${WORK}/bad.txt "camera --az 10\nrotate 30\n")
run_fails("vos: ${WORK}/bad.txt:2: unknown command 'rotate'" ${VOS} view ${WORK}/fruit.vos --script ${WORK}/bad.txt)
file(WRITE ${WORK}/missing.txt "wait-frames 1\ntf ${WORK}/no-such-tf.json\n")
run_fails("vos: ${WORK}/missing.txt:2: ${WORK}/no-such-tf.json: " ${VOS} view ${WORK}/fruit.vos --script ${WORK}/missing.txt)
message("view_cli: ok")
