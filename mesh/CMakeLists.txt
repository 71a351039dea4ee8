# mesh: dense cloud -> clean cloud (PCL) -> surface, repair, decimation (CGAL)
# -> colours, exports and measurements. CGAL and PCL are PRIVATE: the public
# headers speak core types only. CGAL translation units are few on purpose
# (normal_orientation, poisson_surface, advancing_front_surface, mesh_repair,
# mesh_close, mesh_simplify): each takes a minute and 1-2 GB to compile.
find_package(CGAL REQUIRED)
include(CGAL_Eigen3_support)
# PCL's config looks for VTK (an optional dependency of pcl_2d, pulled in by
# features); Debian's VTK config then fails on a missing MPI target. None of
# the components used here needs VTK, and skipping it speeds up configuring.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.13 REQUIRED COMPONENTS common filters features kdtree search)

add_library(ento3d_mesh
  advancing_front_surface.cc
  cloud_cleanup.cc
  cloud_search.cc
  cloud_smoothing.cc
  glb_io.cc
  hybrid_surface.cc
  landmarks.cc
  mesh_close.cc
  mesh_export.cc
  mesh_measure.cc
  mesh_pipeline.cc
  mesh_repair.cc
  mesh_simplify.cc
  mesh_smoothing.cc
  normal_orientation.cc
  poisson_surface.cc
  surface.cc
  vertex_colour.cc
)
target_link_libraries(ento3d_mesh
  PUBLIC ento3d_core
  PRIVATE CGAL::CGAL CGAL::Eigen3_support ${PCL_LIBRARIES}
          nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_include_directories(ento3d_mesh SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(ento3d_mesh PRIVATE ${PCL_DEFINITIONS})

foreach(name cloud_cleanup surface mesh_repair mesh_smoothing export measure
             landmarks pipeline)
  ento3d_add_test(mesh ${name} SOURCES ${name}_test.cc
                  LIBS ento3d_mesh nlohmann_json::nlohmann_json)
endforeach()

# CGAL 5.5's Poisson_reconstruction_function binds a reference through a
# null cell hint in its own header (Cell_hint::get); UBSan's null check
# aborts on it although the value is never read. Only this file skips that
# one check, in the Sanitize build only.
set_source_files_properties(poisson_surface.cc PROPERTIES
    COMPILE_OPTIONS "$<$<CONFIG:Sanitize>:-fno-sanitize=null>")
# The longest of them (about 24 s): started first.
set_tests_properties(mesh/surface PROPERTIES COST 24)
