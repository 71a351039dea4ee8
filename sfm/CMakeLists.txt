# sfm: our own adjustments with Ceres (rig model, pose priors) and, later,
# uncalibrated structure from motion. Depends on core.
add_library(ento3d_sfm
  adjustment_report.cc
  prior_bundle_adjustment.cc
  rig_bundle_adjustment.cc
  solver_setup.cc
)
target_link_libraries(ento3d_sfm PUBLIC ento3d_core PRIVATE Ceres::ceres)

ento3d_add_test(sfm rig_bundle_adjustment SOURCES rig_bundle_adjustment_test.cc synthetic_tracks.cc
                LIBS ento3d_sfm)
ento3d_add_test(sfm prior_bundle_adjustment SOURCES prior_bundle_adjustment_test.cc synthetic_tracks.cc
                LIBS ento3d_sfm)
