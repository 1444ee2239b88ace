# vos_cli_tests: the `vos` program as users run it — each test starts the built binary as a
# subprocess (cli_test_util.h) and checks exit codes, the one-line error format, stdout/stderr
# and the files left in a temporary folder. A subprocess (not the command sources linked into
# a test) because what is tested lives at the process boundary: main()'s error handling and
# exit codes, argument normalisation, --quiet's redirection, and files appearing or not.
add_executable(vos_cli_tests cli_global_test.cpp cli_model_test.cpp cli_picture_test.cpp cli_help_test.cpp)
target_include_directories(vos_cli_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(vos_cli_tests PRIVATE GTest::gtest GTest::gtest_main)
target_compile_definitions(vos_cli_tests PRIVATE VOS_EXE="$<TARGET_FILE:vos>")
add_dependencies(vos_cli_tests vos)
gtest_discover_tests(vos_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
