# Issue #10 end to end through the real program (included from the top CMakeLists.txt with the
# tests): default profile sampling looks like vos dvr, paper sampling behind --sampling paper.
add_test(NAME fidelity_cli COMMAND ${CMAKE_COMMAND} -DVOS=$<TARGET_FILE:vos> -DWORK=${CMAKE_BINARY_DIR}/fidelity_cli_test
                                   -P ${CMAKE_SOURCE_DIR}/tests/fidelity_cli_test.cmake)
