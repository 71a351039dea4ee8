# colmap_bridge: the only module that knows COLMAP's files (database, sparse
# models) and executable. SQLite and zlib stay inside the .cc files.
find_package(ZLIB REQUIRED)

add_library(ento3d_colmap_bridge
  colmap_project.cc
  colmap_refinement.cc
  colmap_runner.cc
  database.cc
  database_schema.cc
  dtu.cc
  image_name.cc
  middlebury.cc
  model_binary.cc
  model_io.cc
  model_text.cc
  npz.cc
  prior_pairs.cc
  projection_matrix.cc
  reconstruction_ply.cc
  refine_summary.cc
  rig_pairs.cc
  sqlite_util.cc
)
ento3d_check_alignment(ento3d_colmap_bridge)
target_link_libraries(ento3d_colmap_bridge
  PUBLIC ento3d_core
  PRIVATE SQLite::SQLite3 ZLIB::ZLIB nlohmann_json::nlohmann_json)

ento3d_add_test(colmap_bridge database SOURCES database_test.cc
                LIBS ento3d_colmap_bridge SQLite::SQLite3)
ento3d_add_test(colmap_bridge model_io SOURCES model_io_test.cc
                LIBS ento3d_colmap_bridge)
ento3d_add_test(colmap_bridge colmap_runner SOURCES colmap_runner_test.cc
                LIBS ento3d_colmap_bridge)
ento3d_add_test(colmap_bridge converters SOURCES converters_test.cc
                LIBS ento3d_colmap_bridge ZLIB::ZLIB)
ento3d_add_test(colmap_bridge colmap_project SOURCES colmap_project_test.cc
                LIBS ento3d_colmap_bridge)
ento3d_add_test(colmap_bridge prior_pairs SOURCES prior_pairs_test.cc
                LIBS ento3d_colmap_bridge)
ento3d_add_test(colmap_bridge rig_pairs SOURCES rig_pairs_test.cc
                LIBS ento3d_colmap_bridge)
ento3d_add_test(colmap_bridge colmap_refinement SOURCES colmap_refinement_test.cc
                LIBS ento3d_colmap_bridge nlohmann_json::nlohmann_json COST 30)
