include(GoogleTest)

# ento3d_add_test(MODULE NAME SOURCES... LIBS ...)
# Builds NAME_test from the sources and registers it in CTest as MODULE/NAME.
function(ento3d_add_test module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target ${module}_${name}_test)
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
      ENTO3D_DATASETS_DIR="${ENTO3D_DATASETS_DIR}"
      ENTO3D_TEST_TMP_DIR="${CMAKE_BINARY_DIR}/test_tmp")
  # Through run_gtest.sh: a binary in which any test skipped (e.g.
  # ../shared/datasets absent) is reported as skipped, never as passed, and
  # a failure (also of a SetUpTestSuite) always fails. Keep skipping tests in
  # binaries of their own so a skip does not hide the others.
  add_test(NAME ${module}/${name}
      COMMAND ${PROJECT_SOURCE_DIR}/cmake/run_gtest.sh $<TARGET_FILE:${target}>)
  set_tests_properties(${module}/${name} PROPERTIES TIMEOUT 900
      SKIP_RETURN_CODE 77)
endfunction()
