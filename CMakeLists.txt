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
set(CMAKE_CXX_FLAGS_SANITIZE
    "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Ento3dDependencies)
include(Ento3dHelpers)

enable_testing()

# Where tests find ../shared/datasets (absent: those tests skip with a message).
set(ENTO3D_DATASETS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/datasets"
    CACHE PATH "Real image sets used by tests and benchmarks")

add_subdirectory(core)
add_subdirectory(synth)
add_subdirectory(colmap_bridge)
add_subdirectory(sfm)
add_subdirectory(daisy_mvs)
add_subdirectory(mesh)
add_subdirectory(stacking)
add_subdirectory(rigctl)
add_subdirectory(pipeline)
add_subdirectory(viewer)
add_subdirectory(batch)
add_subdirectory(cli)
add_subdirectory(tests)
add_subdirectory(bench)
