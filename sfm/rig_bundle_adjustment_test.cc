#include "sfm/rig_bundle_adjustment.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rig_config_io.h"
#include "sfm/synthetic_tracks.h"

namespace ento3d {
namespace {

// The observed scene as the refinement starts it: nominal poses and camera,
// points off by a fraction of a millimetre.
Reconstruction StartFromNominal(const Reconstruction& observed,
                                const RigModel& nominal, unsigned seed) {
  Reconstruction start = observed;
  start.camera(1) = nominal.MakeCamera();
  for (auto& [id, image] : start.images())
    image.cam_from_world = nominal.CamFromWorld(nominal.views()[id - 1]);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 0.2);
  for (const auto& [pid, point] : observed.points3D()) {
    start.point3D(pid).xyz +=
        Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  }
  return start;
}

struct PoseErrors {
  double max_rotation_deg = 0, max_centre_mm = 0, mean_rotation_deg = 0,
         mean_centre_mm = 0;
};

PoseErrors Compare(const Reconstruction& estimate,
                   const Reconstruction& truth) {
  PoseErrors e;
  for (const auto& [id, image] : truth.images()) {
    const Rigid3& est = estimate.image(id).cam_from_world;
    const double r =
        RotationDistanceDeg(est.rotation, image.cam_from_world.rotation);
    const double c = (est.Centre() - image.cam_from_world.Centre()).norm();
    e.max_rotation_deg = std::max(e.max_rotation_deg, r);
    e.max_centre_mm = std::max(e.max_centre_mm, c);
    e.mean_rotation_deg += r / truth.images().size();
    e.mean_centre_mm += c / truth.images().size();
  }
  return e;
}

TEST(RigBundleAdjustment, RecoversThePerturbedRig) {
  const RigModel nominal(testing::SmallRig());
  const RigModel truth(testing::PerturbedRig(testing::SmallRig()));
  const Reconstruction observed =
      testing::MakeObservedScene(truth, 800, 0.3, 1);
  Reconstruction estimate = StartFromNominal(observed, nominal, 2);
  const PoseErrors before = Compare(estimate, observed);
  EXPECT_GT(before.mean_rotation_deg, 0.5);

  const RigBundleAdjustmentSummary summary =
      RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &estimate);
  const PoseErrors after = Compare(estimate, observed);
  EXPECT_LT(after.max_rotation_deg, 0.02) << summary.FullReport();
  EXPECT_LT(after.max_centre_mm, 0.02) << summary.FullReport();
  EXPECT_LT(summary.report.after.mean_px, 0.5);
  EXPECT_GT(summary.report.before.mean_px, 5.0);

  // Each estimated parameter lies within 3 standard deviations of the truth.
  ASSERT_TRUE(summary.covariance_ok);
  const auto true_params = PackRigGeometry(truth.config().geometry);
  const auto estimated = PackRigGeometry(summary.geometry);
  int refined = 0;
  for (int i = 0; i < kNumRigGeometryParams; ++i) {
    if (!summary.geometry_refined[i]) continue;
    ++refined;
    EXPECT_GT(summary.geometry_stddev[i], 0) << RigGeometryParamName(i);
    EXPECT_LT(std::abs(estimated[i] - true_params[i]),
              3 * summary.geometry_stddev[i] + 1e-9)
        << RigGeometryParamName(i) << ": " << estimated[i] << " vs "
        << true_params[i] << " +- " << summary.geometry_stddev[i];
  }
  EXPECT_EQ(refined, 7);
  EXPECT_NEAR(summary.camera_params[0], truth.MakeCamera().params[0],
              3 * summary.camera_stddev[0] + 1e-9);
  // The fragment is a valid rig.yaml geometry section with the estimate.
  const RigConfig pasted =
      ParseRigConfig(summary.GeometryYamlFragment(), "fragment");
  EXPECT_NEAR(pasted.geometry.pan_axis_tilt_deg.x(),
              summary.geometry.pan_axis_tilt_deg.x(), 1e-6);
  EXPECT_NEAR(pasted.geometry.camera_rotation_deg.z(),
              summary.geometry.camera_rotation_deg.z(), 1e-6);
}

TEST(RigBundleAdjustment, KeepsTheNominalRigUnlessAChangeIsSignificant) {
  const RigModel nominal(testing::SmallRig());
  // An exact rig seen through few, noisy tracks: whatever the adjustment
  // moves is noise, and the nominal rig (here the truth) is kept.
  {
    const Reconstruction observed =
        testing::MakeObservedScene(nominal, 30, 1.5, 4);
    Reconstruction estimate = StartFromNominal(observed, nominal, 2);
    RigBundleAdjustmentSummary summary =
        RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &estimate);
    ASSERT_TRUE(summary.covariance_ok);
    const bool kept = KeepNominalRigUnlessSignificant(
        nominal.config(), RigBundleAdjustmentOptions{}, &estimate, &summary);
    std::printf("exact rig: largest change %.2f sigma\n",
                summary.largest_change_sigmas);
    EXPECT_TRUE(kept) << summary.FullReport();
    EXPECT_LT(summary.largest_change_sigmas, 3.0);
    const PoseErrors after = Compare(estimate, observed);
    EXPECT_LT(after.max_rotation_deg, 1e-9);
    EXPECT_LT(after.max_centre_mm, 1e-9);
    EXPECT_EQ(estimate.camera(1).params, nominal.MakeCamera().params);
    // The discarded estimate is still reported, with each parameter's
    // change; the residuals are those of the model handed on.
    EXPECT_NE(PackRigGeometry(summary.estimated_geometry),
              PackRigGeometry(nominal.config().geometry));
    EXPECT_EQ(PackRigGeometry(summary.geometry),
              PackRigGeometry(nominal.config().geometry));
    double largest = 0;
    for (double k : summary.geometry_change_sigmas)
      largest = std::max(largest, k);
    for (double k : summary.camera_change_sigmas)
      largest = std::max(largest, k);
    EXPECT_DOUBLE_EQ(largest, summary.largest_change_sigmas);
    EXPECT_NEAR(summary.report.after.mean_px,
                ComputeResidualStats(estimate).mean_px, 1e-9);
    EXPECT_NE(summary.FullReport().find("estimate is discarded"),
              std::string::npos);
  }
  // A perturbed rig seen through many tracks: the change is significant
  // and stays.
  {
    const RigModel truth(testing::PerturbedRig(testing::SmallRig()));
    const Reconstruction observed =
        testing::MakeObservedScene(truth, 800, 0.3, 1);
    Reconstruction estimate = StartFromNominal(observed, nominal, 2);
    RigBundleAdjustmentSummary summary =
        RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &estimate);
    EXPECT_FALSE(KeepNominalRigUnlessSignificant(
        nominal.config(), RigBundleAdjustmentOptions{}, &estimate, &summary));
    EXPECT_GT(summary.largest_change_sigmas, 10.0);
    EXPECT_LT(Compare(estimate, observed).max_rotation_deg, 0.02);
  }
}

TEST(RigBundleAdjustment, PointsOnlyHoldsTheRigAndTheCamera) {
  const RigModel nominal(testing::SmallRig());
  const RigModel truth(testing::PerturbedRig(testing::SmallRig()));
  const Reconstruction observed =
      testing::MakeObservedScene(truth, 200, 0.3, 1);
  Reconstruction estimate = StartFromNominal(observed, nominal, 2);
  const Reconstruction start = estimate;
  RigBundleAdjustmentOptions options;
  options.adjust_points_only = true;
  options.per_view_rotation_sigma_deg = 0.1;  // ignored when points only
  options.per_view_position_sigma_mm = 0.1;
  const RigBundleAdjustmentSummary summary =
      RigBundleAdjust(nominal, options, &estimate);
  EXPECT_LT(Compare(estimate, start).max_rotation_deg, 1e-12);
  EXPECT_LT(Compare(estimate, start).max_centre_mm, 1e-12);
  EXPECT_EQ(estimate.camera(1).params, start.camera(1).params);
  for (bool refined : summary.geometry_refined) EXPECT_FALSE(refined);
  EXPECT_FALSE(summary.covariance_ok);
  // The points moved to fit the held poses.
  EXPECT_LT(summary.report.after.mean_px, summary.report.before.mean_px);
}

TEST(RigBundleAdjustment, EquivalentParametersStillGiveTruePoses) {
  // A tilt zero offset and a camera offset are absorbed into the pan-axis
  // tilt and offset: the parameters differ from the truth, the poses do not.
  const RigModel nominal(testing::SmallRig());
  const RigModel truth(testing::PerturbedRig(testing::SmallRig(), true));
  const Reconstruction observed =
      testing::MakeObservedScene(truth, 600, 0.3, 11);
  Reconstruction estimate = StartFromNominal(observed, nominal, 12);
  const RigBundleAdjustmentSummary summary =
      RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &estimate);
  const PoseErrors after = Compare(estimate, observed);
  EXPECT_LT(after.max_rotation_deg, 0.05) << summary.FullReport();
  EXPECT_LT(after.max_centre_mm, 0.05) << summary.FullReport();
}

TEST(RigBundleAdjustment, PerViewCorrectionsAbsorbUnmodelledErrors) {
  const RigModel nominal(testing::SmallRig());
  const RigModel truth(testing::PerturbedRig(testing::SmallRig(), true));
  Reconstruction observed = testing::MakeObservedScene(truth, 500, 0.3, 3);
  RigBundleAdjustmentOptions options;
  options.per_view_rotation_sigma_deg = 0.05;
  options.per_view_position_sigma_mm = 0.05;
  Reconstruction estimate = StartFromNominal(observed, nominal, 4);
  const RigBundleAdjustmentSummary summary =
      RigBundleAdjust(nominal, options, &estimate);
  EXPECT_LT(Compare(estimate, observed).max_rotation_deg, 0.03)
      << summary.FullReport();
}

TEST(RigBundleAdjustment,
     ExcludesViewsWithoutObservationsAndRejectsBadOptions) {
  const RigModel nominal(testing::SmallRig());
  Reconstruction observed = testing::MakeObservedScene(nominal, 400, 0.2, 5);
  // Drop every observation of the first image.
  std::vector<point3D_t> to_delete;
  for (const auto& [pid, point] : observed.points3D()) {
    for (const TrackElement& e : point.track) {
      if (e.image_id == 1) to_delete.push_back(pid);
    }
  }
  for (point3D_t pid : to_delete) observed.DeletePoint3D(pid);
  const RigBundleAdjustmentSummary summary =
      RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &observed);
  ASSERT_FALSE(summary.report.excluded_views.empty());
  EXPECT_NE(summary.report.excluded_views[0].find("t0_p00.png"),
            std::string::npos);

  RigBundleAdjustmentOptions bad;
  bad.loss = "square";
  EXPECT_THROW(RigBundleAdjust(nominal, bad, &observed), OptionError);
  Reconstruction empty = nominal.MakeReconstruction(0);
  EXPECT_THROW(RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &empty),
               Error);
}

TEST(RigBundleAdjustment, RefusesASingleTiltAndWritesAPasteableFragment) {
  const RigModel nominal(testing::SmallRig());
  const RigModel truth(testing::PerturbedRig(testing::SmallRig()));
  Reconstruction observed = testing::MakeObservedScene(truth, 400, 0.3, 7);
  Reconstruction estimate = StartFromNominal(observed, nominal, 8);
  const RigBundleAdjustmentSummary summary =
      RigBundleAdjust(nominal, RigBundleAdjustmentOptions{}, &estimate);
  // The fragment parses as rig.yaml and carries the estimated focal length
  // (in mm) and geometry, with the standard deviations as comments.
  const std::string fragment = summary.RigYamlFragment(nominal.config());
  EXPECT_NE(fragment.find("+-"), std::string::npos) << fragment;
  const RigConfig pasted = ParseRigConfig(fragment, "rig_refined.yaml");
  EXPECT_NEAR(pasted.camera.focal_length_mm,
              summary.camera_params[0] * nominal.config().camera.pixel_size_mm,
              1e-6);
  EXPECT_NE(pasted.camera.focal_length_mm,
            nominal.config().camera.focal_length_mm);
  EXPECT_NEAR(pasted.geometry.pan_axis_offset_mm.x(),
              summary.geometry.pan_axis_offset_mm.x(), 1e-6);

  // A rig that shoots one tilt only: degenerate, refused with the reason.
  RigConfig flat = testing::SmallRig();
  flat.acquisition.tilts_deg = {20.0};
  const RigModel flat_rig(flat);
  Reconstruction one_tilt = testing::MakeObservedScene(flat_rig, 300, 0.3, 9);
  ASSERT_GT(one_tilt.points3D().size(), 0u);
  try {
    RigBundleAdjust(flat_rig, RigBundleAdjustmentOptions{}, &one_tilt);
    FAIL() << "a single tilt was accepted";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("at tilt"), std::string::npos);
  }
  RigBundleAdjustmentOptions hold;
  hold.refine_pan_axis_tilt = false;
  EXPECT_NO_THROW(RigBundleAdjust(flat_rig, hold, &one_tilt));
}

}  // namespace
}  // namespace ento3d
