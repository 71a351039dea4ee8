# sfm: our own adjustments with Ceres (rig model, pose priors) and, later,
# uncalibrated structure from motion. Depends on core.
add_library(ento3d_sfm
  adjustment_report.cc
  prior_bundle_adjustment.cc
  rig_bundle_adjustment.cc
  rig_refinement_rounds.cc
  rig_view_cost.cc
  solver_setup.cc
  feature_detection.cc
  feature_matching.cc
  feature_repeatability.cc
  model_picture.cc
  klt_matching.cc
  feature_tracks.cc
  hessian_detector.cc
  image_queue_sfm.cc
  block_matching.cc
  key_images.cc
  principal_component_points.cc
  pair_selection.cc
  sequence_sfm.cc
  exif_focal.cc
  vlfeat_sift.cc
)
target_link_libraries(ento3d_sfm PUBLIC ento3d_core PRIVATE Ceres::ceres nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# Features, tracking and geometry of the uncalibrated SfM.
target_link_libraries(ento3d_sfm PUBLIC opencv_imgproc opencv_features2d
                      PRIVATE opencv_calib3d opencv_objdetect opencv_video)
# Starting intrinsics from the images' EXIF.
target_link_libraries(ento3d_sfm PRIVATE PkgConfig::EXIF)
# SIFT as COLMAP's CPU extractor computes it.
target_link_libraries(ento3d_sfm PRIVATE VLFeat::vl)

# Sanitized, the per-view corrections' 4.7 s (Release) become most of a
# minute; the same adjustment runs in RecoversThePerturbedRig there.
# The synthetic tracks (synthetic_tracks.cc) are made by the tests' own code:
# HEAVY_TEST_CODE keeps it optimised when sanitized.
ento3d_add_test(sfm rig_bundle_adjustment SOURCES rig_bundle_adjustment_test.cc synthetic_tracks.cc
                LIBS ento3d_sfm COST 8 HEAVY_TEST_CODE
                SANITIZE_SKIP RigBundleAdjustment.PerViewCorrectionsAbsorbUnmodelledErrors)
ento3d_add_test(sfm prior_bundle_adjustment SOURCES prior_bundle_adjustment_test.cc synthetic_tracks.cc
                LIBS ento3d_sfm HEAVY_TEST_CODE)
ento3d_add_test(sfm rig_view_cost SOURCES rig_view_cost_test.cc synthetic_tracks.cc
                LIBS ento3d_sfm)
ento3d_add_test(sfm feature_detection SOURCES feature_detection_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm vlfeat_sift SOURCES vlfeat_sift_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm feature_repeatability SOURCES feature_repeatability_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm model_picture SOURCES model_picture_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm klt_matching SOURCES klt_matching_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm feature_tracks SOURCES feature_tracks_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm block_matching SOURCES block_matching_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm principal_component_points SOURCES principal_component_points_test.cc LIBS ento3d_sfm)
ento3d_add_test(sfm pair_selection SOURCES pair_selection_test.cc LIBS ento3d_sfm)
# Two shards; sanitized, the narrow field of view's 100-image sequence is
# left out (the other cases run the same incremental SfM on shorter ones).
# Under the sanitizers the four tests that compare option variants on the
# same 30-view scene (loose intermediate adjustments, growth-ratio global
# adjustments, detection-scale weights, the outlier filter: 100 s of the
# sanitized run) are left out; RegistersAWholeSequenceAccurately and
# StartsWithAWrongFocalLengthAndRefinesIt run the same registration,
# adjustment and filtering code there.
ento3d_add_test(sfm image_queue_sfm SOURCES image_queue_sfm_test.cc LIBS ento3d_sfm
                SHARDS 2 COST 30 HEAVY_TEST_CODE
                SANITIZE_SKIP ImageQueueSfmTest.NarrowFieldOfViewDoesNotStartFlipped
                              ImageQueueSfmTest.LooseIntermediateAdjustmentsEndAsAccurate
                              ImageQueueSfmTest.GlobalAdjustmentsAsThePartGrowsFixAWrongFocalEarly
                              ImageQueueSfmTest.WeightingByDetectionScaleGivesBetterPoses
                              ImageQueueSfmTest.ObservationsOffByAFewPixelsAreLeftOut)
ento3d_add_test(sfm sequence_sfm SOURCES sequence_sfm_test.cc LIBS ento3d_sfm)
# Needs ../shared/datasets (Kermit); skips without it. Release build only:
# SfM of 11 real photographs took 65 s sanitized. Its matching, pair
# selection and image-queue code run sanitized in the tests above; the
# reconnection round of RunSequenceSfm runs only here.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  ento3d_add_test(sfm sequence_reconnect SOURCES sequence_reconnect_test.cc
                  LIBS ento3d_sfm COST 27)
endif()
ento3d_add_test(sfm rig_refinement_rounds SOURCES rig_refinement_rounds_test.cc synthetic_tracks.cc
                LIBS ento3d_sfm nlohmann_json::nlohmann_json)
# Writes the EXIF of its test images with libexif.
ento3d_add_test(sfm exif_focal SOURCES exif_focal_test.cc
                LIBS ento3d_sfm PkgConfig::EXIF opencv_imgcodecs)
