# daisy_mvs: dense multi-view stereo with DAISY descriptors. Depends on core.
add_library(ento3d_daisy_mvs
  colmap_depth_map.cc
  daisy_descriptor.cc
  daisy_layers.cc
  daisy_mvs.cc
  daisy_options.cc
  daisy_reference.cc
  depth_consistency.cc
  epipolar_matcher.cc
  image_preparation.cc
  mvs_options.cc
  mvs_view.cc
  photometric_refinement.cc
  thin_part_depth.cc
  view_depth.cc
  view_depth_store.cc
)
target_link_libraries(ento3d_daisy_mvs
  PUBLIC ento3d_core opencv_imgproc
  PRIVATE OpenMP::OpenMP_CXX)
# The matcher and the descriptors are the hot path (the distance loops are
# vectorised by hand, descriptor_distance.h).
target_compile_options(ento3d_daisy_mvs PRIVATE $<$<CONFIG:Release>:-O3>)

ento3d_add_test(daisy_mvs daisy_descriptor SOURCES daisy_descriptor_test.cc LIBS ento3d_daisy_mvs)
ento3d_add_test(daisy_mvs descriptor_distance SOURCES descriptor_distance_test.cc LIBS ento3d_daisy_mvs)
ento3d_add_test(daisy_mvs image_preparation SOURCES image_preparation_test.cc LIBS ento3d_daisy_mvs)
# The longest unit test (about 60 s in Release): three shards, and its
# scenes are rendered by the test's own code (HEAVY_TEST_CODE: -O1 when
# sanitized, 94 s instead of 317 s); under the sanitizers its two accuracy
# tests on the 40-view sphere
# at strides 3 and 6 are left out (WritesOutputs, BadViews... and
# SplitRuns... run the same matching, carving and fusion at stride 8), and
# so is the one that runs colmap's stereo_fusion on the maps (42 s, most of
# it in colmap, which is not sanitized; ColmapMapLayout... checks the maps'
# layout there).
ento3d_add_test(daisy_mvs daisy_mvs SOURCES daisy_mvs_test.cc LIBS ento3d_daisy_mvs
                SHARDS 3 COST 60 HEAVY_TEST_CODE
                SANITIZE_SKIP DaisyMvs.RecoversSphereDepth
                              DaisyMvs.SearchCarvingKeepsTheDepthsAndSkipsSamples
                              DaisyMvs.ColmapStereoFusionReadsTheMaps)
ento3d_add_test(daisy_mvs depth_consistency SOURCES depth_consistency_test.cc LIBS ento3d_daisy_mvs)
ento3d_add_test(daisy_mvs thin_part_depth SOURCES thin_part_depth_test.cc LIBS ento3d_daisy_mvs)
ento3d_add_test(daisy_mvs view_depth SOURCES view_depth_test.cc LIBS ento3d_daisy_mvs)
