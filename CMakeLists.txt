cmake_minimum_required(VERSION 3.18)
project(ento3d VERSION 0.1.0 LANGUAGES CXX)

# Release by default; "Sanitize" builds with ASan + UBSan for the test suite.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options(-Wall -Wextra)
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
# EIGEN_MALLOC_ALREADY_ALIGNED: under ASan Eigen switches to its own aligned
# allocator, which then mismatches the uninstrumented libraries (PCL) that
# allocate Eigen-aligned objects we free; glibc's malloc is 16-byte aligned,
# so keeping Eigen on it is correct and matches those libraries.
# -g1 (line tables): the reports' stack traces keep file and line, and the
# build takes half the time of -g's full debug information.
# -fno-sanitize=null,alignment: these two UBSan checks instrument every
# pointer and reference use, which doubled the compile time of the template-
# heavy files (rig_bundle_adjustment.cc: 120 s -> 54 s). A null dereference
# is still reported, by ASan, with its stack trace; alignment stays checked
# in the modules that decode bytes into numbers (ento3d_check_alignment in
# core, colmap_bridge and rigctl).
set(CMAKE_CXX_FLAGS_SANITIZE
    "-O1 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize=null,alignment -fno-sanitize-recover=undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Ento3dDependencies)
# Where tests find ../shared/datasets (absent: those tests skip with a message).
set(ENTO3D_DATASETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/datasets"
    CACHE PATH "Real image sets used by tests and benchmarks")

enable_testing()
include(Ento3dHelpers)

# ENTO3D_UNITS_ONLY: only the libraries whose code handles raw memory
# (parsers and I/O, the serial protocol, image and stereo kernels, feature
# code, child processes, the report's HTTP server) and their unit tests. Left
# out: synth (the simulator and its metrics, test infrastructure), mesh
# (CGAL/PCL: the most costly translation units under the sanitizers), the
# executable, the end-to-end tests of tests/ and the benchmarks. On by
# default in the Sanitize build, which scripts/test runs after the Release
# build has run every test.
if(CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  set(ento3d_units_only_default ON)
else()
  set(ento3d_units_only_default OFF)
endif()
option(ENTO3D_UNITS_ONLY "Build only the libraries and their unit tests"
       ${ento3d_units_only_default})

add_subdirectory(core)
add_subdirectory(colmap_bridge)
add_subdirectory(sfm)
add_subdirectory(daisy_mvs)
add_subdirectory(stacking)
add_subdirectory(rigctl)
add_subdirectory(pipeline)
add_subdirectory(viewer)
add_subdirectory(batch)
if(NOT ENTO3D_UNITS_ONLY)
  add_subdirectory(synth)
  add_subdirectory(mesh)
  add_subdirectory(cli)
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()
