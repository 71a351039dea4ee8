include(GoogleTest)

# One precompiled header for every unit test: GoogleTest, Eigen, OpenCV and
# the standard headers nearly all of them include. Parsing these took most
# of a test's compile time; each test reuses it (same flags as the tests).
add_library(ento3d_test_pch STATIC ${CMAKE_CURRENT_LIST_DIR}/test_pch.cc)
target_link_libraries(ento3d_test_pch PRIVATE Eigen3::Eigen opencv_core
                      opencv_imgproc GTest::gtest)
target_compile_definitions(ento3d_test_pch PRIVATE
    ENTO3D_DATASETS_DIR="${ENTO3D_DATASETS_DIR}"
    ENTO3D_TEST_TMP_DIR="${CMAKE_BINARY_DIR}/test_tmp")
target_compile_options(ento3d_test_pch PRIVATE $<$<CONFIG:Sanitize>:-O0>)
target_precompile_headers(ento3d_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>
    <opencv2/imgproc.hpp> <algorithm> <cmath> <cstdio> <filesystem>
    <fstream> <map> <memory> <sstream> <string> <vector>)

# ento3d_check_alignment(TARGET): the Sanitize build checks TARGET's pointer
# alignment (UBSan's alignment check, off elsewhere for compile time; see
# CMAKE_CXX_FLAGS_SANITIZE). For the libraries that decode file and wire
# bytes into numbers, where a misaligned read is a real bug.
function(ento3d_check_alignment target)
  target_compile_options(${target} PRIVATE
      $<$<CONFIG:Sanitize>:-fsanitize=alignment>)
endfunction()

# ento3d_add_test(MODULE NAME SOURCES... LIBS ... [SHARDS N] [COST C]
#                 [SANITIZE_SKIP Suite.Test ...] [HEAVY_TEST_CODE])
# Builds NAME_test from the sources and registers it in CTest as MODULE/NAME
# (with SHARDS N > 1: as MODULE/NAME/1ofN ... NofN, each running its share
# of the test cases through GoogleTest's sharding, so that one long binary
# keeps both cores busy). COST: the seconds it takes, so that CTest starts
# the longest first (a fresh build has no timing history). SANITIZE_SKIP:
# test cases left out of the Sanitize build's run - accuracy tests on large
# scenes whose code paths smaller cases of the same binary already run
# there; the Release build runs them all. HEAVY_TEST_CODE: the test's own
# code computes much (renders its scenes), so it keeps -O1 when sanitized.
function(ento3d_add_test module name)
  cmake_parse_arguments(ARG "HEAVY_TEST_CODE" "SHARDS;COST"
                        "SOURCES;LIBS;SANITIZE_SKIP" ${ARGN})
  set(target ${module}_${name}_test)
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
      ENTO3D_DATASETS_DIR="${ENTO3D_DATASETS_DIR}"
      ENTO3D_TEST_TMP_DIR="${CMAKE_BINARY_DIR}/test_tmp")
  # Sanitize: the test's own code unoptimised (it compiles in half the time
  # and mostly calls the libraries, which keep -O1).
  if(NOT ARG_HEAVY_TEST_CODE)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Sanitize>:-O0>)
  endif()
  target_precompile_headers(${target} REUSE_FROM ento3d_test_pch)
  # Through run_gtest.sh: a binary in which any test skipped (e.g.
  # ../shared/datasets absent) is reported as skipped, never as passed, and
  # a failure (also of a SetUpTestSuite) always fails. Keep skipping tests in
  # binaries of their own so a skip does not hide the others.
  set(command ${PROJECT_SOURCE_DIR}/cmake/run_gtest.sh $<TARGET_FILE:${target}>)
  if(ARG_SANITIZE_SKIP AND CMAKE_BUILD_TYPE STREQUAL "Sanitize")
    list(JOIN ARG_SANITIZE_SKIP ":" skipped)
    list(APPEND command "--gtest_filter=-${skipped}")
  endif()
  if(NOT ARG_SHARDS)
    set(ARG_SHARDS 1)
  endif()
  foreach(shard RANGE 1 ${ARG_SHARDS})
    set(test_name ${module}/${name})
    if(ARG_SHARDS GREATER 1)
      set(test_name ${module}/${name}/${shard}of${ARG_SHARDS})
    endif()
    add_test(NAME ${test_name} COMMAND ${command})
    set_tests_properties(${test_name} PROPERTIES TIMEOUT 900
        SKIP_RETURN_CODE 77)
    if(ARG_SHARDS GREATER 1)
      math(EXPR index "${shard} - 1")
      set_tests_properties(${test_name} PROPERTIES ENVIRONMENT
          "GTEST_TOTAL_SHARDS=${ARG_SHARDS};GTEST_SHARD_INDEX=${index}")
    endif()
    if(ARG_COST)
      set_tests_properties(${test_name} PROPERTIES COST ${ARG_COST})
    endif()
  endforeach()
endfunction()
