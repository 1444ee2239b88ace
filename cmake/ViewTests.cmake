# Tests of the viewer that need a display (included from the top CMakeLists.txt with the tests).
# They run under xvfb-run through tests/xvfb_run.sh, which exits 77 — CTest's "skipped" —
# where xvfb-run is absent, so a machine without Xvfb skips them cleanly.
#   view_window      the window tests of vos_view_tests (ViewerWindow.*; skipped by the plain
#                    gtest run, which has no VOS_VIEW_TEST_DISPLAY)
#   view_cli         `vos view --script` end to end against `vos render` (tests/view_cli_test.cmake)
#   view_no_display  `vos view` without any display: one line, exit 1 (needs no Xvfb)
set(vos_xvfb sh ${CMAKE_SOURCE_DIR}/tests/xvfb_run.sh)
add_test(NAME view_window COMMAND ${vos_xvfb} $<TARGET_FILE:vos_view_tests> --gtest_filter=ViewerWindow.*)
add_test(NAME view_cli COMMAND ${vos_xvfb} ${CMAKE_COMMAND} -DVOS=$<TARGET_FILE:vos>
                               -DWORK=${CMAKE_BINARY_DIR}/view_cli_test -DMODE=display
                               -P ${CMAKE_SOURCE_DIR}/tests/view_cli_test.cmake)
add_test(NAME view_no_display COMMAND ${CMAKE_COMMAND} -DVOS=$<TARGET_FILE:vos>
                                      -DWORK=${CMAKE_BINARY_DIR}/view_no_display_test -DMODE=no-display
                                      -P ${CMAKE_SOURCE_DIR}/tests/view_cli_test.cmake)
set(vos_view_env "VOS_VIEW_TEST_DISPLAY=1;VOS_SHARED_DATA=${CMAKE_SOURCE_DIR}/../shared/data")
if(VOS_SANITIZE MATCHES "address")
  # Under Xvfb the window goes through Xlib/GLX, whose Mesa driver modules are loaded and
  # unloaded again; LeakSanitizer then reports their one-time allocations with no module name,
  # which no suppression (scripts/lsan.supp) can match. Leak checking is off for these two tests
  # only; ASan's memory-error checks stay on, and vos code stays leak-checked by every other test
  # (the headless viewer tests included).
  list(APPEND vos_view_env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()
set_tests_properties(view_window view_cli PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
  ENVIRONMENT "${vos_view_env}")
