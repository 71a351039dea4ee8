#include "sfm/prior_bundle_adjustment.h"

#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "sfm/synthetic_tracks.h"

namespace ento3d {
namespace {

TEST(PriorBundleAdjustment, PullsPosesTowardTheTruth) {
  const RigModel nominal(testing::SmallRig());
  const RigModel truth(testing::PerturbedRig(testing::SmallRig()));
  const Reconstruction observed =
      testing::MakeObservedScene(truth, 800, 0.3, 7);
  Reconstruction estimate = observed;
  std::map<image_t, Rigid3> priors;
  for (auto& [id, image] : estimate.images()) {
    image.cam_from_world = nominal.CamFromWorld(nominal.views()[id - 1]);
    priors[id] = image.cam_from_world;
  }
  estimate.camera(1) = nominal.MakeCamera();
  double before = 0, after = 0;
  for (const auto& [id, image] : observed.images()) {
    before += RotationDistanceDeg(estimate.image(id).cam_from_world.rotation,
                                  image.cam_from_world.rotation);
  }
  const PriorBundleAdjustmentSummary summary =
      PriorBundleAdjust(priors, PriorBundleAdjustmentOptions{}, &estimate);
  for (const auto& [id, image] : observed.images()) {
    after += RotationDistanceDeg(estimate.image(id).cam_from_world.rotation,
                                 image.cam_from_world.rotation);
  }
  // Free poses with a weak prior: the rig's gauge (rotation about the pan
  // axis) is held by the priors, so poses are compared directly.
  EXPECT_LT(after, 0.2 * before) << summary.FullReport();
  EXPECT_LT(summary.report.after.mean_px, 0.6) << summary.FullReport();
  EXPECT_EQ(summary.changes.size(), observed.images().size());
}

TEST(PriorBundleAdjustment, RejectsNanPriorsAndEmptyModels) {
  const RigModel nominal(testing::SmallRig());
  Reconstruction observed = testing::MakeObservedScene(nominal, 200, 0.2, 9);
  std::map<image_t, Rigid3> priors;
  priors[1] =
      Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(NAN, 0, 0));
  EXPECT_THROW(
      PriorBundleAdjust(priors, PriorBundleAdjustmentOptions{}, &observed),
      Error);
  Reconstruction empty = nominal.MakeReconstruction(0);
  EXPECT_THROW(PriorBundleAdjust({}, PriorBundleAdjustmentOptions{}, &empty),
               Error);
  PriorBundleAdjustmentOptions bad;
  bad.rotation_sigma_deg = 0;
  EXPECT_THROW(PriorBundleAdjust({}, bad, &observed), OptionError);
}

}  // namespace
}  // namespace ento3d
