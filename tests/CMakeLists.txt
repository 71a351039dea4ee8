# Cross-module and end-to-end tests: they run the ento3d executable.
ento3d_add_test(tests cli_bad_input SOURCES cli_bad_input_test.cc cli_runner.cc LIBS ento3d_core)
target_compile_definitions(tests_cli_bad_input_test PRIVATE ENTO3D_BINARY="$<TARGET_FILE:ento3d>")
add_dependencies(tests_cli_bad_input_test ento3d)
