#include "sfm/rig_refinement_rounds.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sfm/synthetic_tracks.h"

namespace ento3d {
namespace {

// Nominal poses and camera on the observed tracks, as colmap's
// triangulation from the priors hands them over.
Reconstruction OnNominalPoses(Reconstruction scene, const RigModel& nominal) {
  scene.camera(1) = nominal.MakeCamera();
  for (auto& [id, image] : scene.images())
    image.cam_from_world = nominal.CamFromWorld(nominal.views()[id - 1]);
  return scene;
}

double MaxRotationErrorDeg(const Reconstruction& a, const Reconstruction& b) {
  double worst = 0;
  for (const auto& [id, image] : b.images()) {
    worst =
        std::max(worst, RotationDistanceDeg(a.image(id).cam_from_world.rotation,
                                            image.cam_from_world.rotation));
  }
  return worst;
}

TEST(RigRefinementRounds,
     LaterRoundsStartFromTheEstimateAndKeepTheNominalPriors) {
  const RigConfig nominal = testing::SmallRig();
  const RigModel truth(testing::PerturbedRig(nominal));
  const Reconstruction observed =
      testing::MakeObservedScene(truth, 800, 0.3, 1);
  Reconstruction model = OnNominalPoses(observed, RigModel(nominal));
  RigRefinementRounds rounds(nominal, RigBundleAdjustmentOptions{}, 2);

  rounds.Adjust(0, &model);
  EXPECT_FALSE(rounds.last().covariance_ok);  // only the last round's
  const double first_solve = rounds.solve_seconds();
  EXPECT_GT(first_solve, 0);
  const std::string report = rounds.Adjust(1, &model);
  const RigBundleAdjustmentSummary& last = rounds.last();
  ASSERT_TRUE(last.covariance_ok) << report;
  EXPECT_FALSE(last.kept_nominal) << report;
  EXPECT_GT(rounds.solve_seconds(), first_solve);
  EXPECT_LT(MaxRotationErrorDeg(model, observed), 0.02) << report;
  // The summary is against the nominal rig, not the first round's estimate.
  EXPECT_EQ(PackRigGeometry(last.initial_geometry),
            PackRigGeometry(nominal.geometry));
  // Started from the first round's estimate, the second barely moves.
  EXPECT_LT(last.report.before.mean_px, 1.0) << report;

  const nlohmann::json j = nlohmann::json::parse(last.ToJson());
  EXPECT_FALSE(j["kept_nominal"].get<bool>());
  ASSERT_FALSE(j["parameters"].empty());
  double largest = 0;
  for (const auto& p : j["parameters"]) {
    EXPECT_EQ(p["kept"].get<double>(), p["estimate"].get<double>())
        << p["name"];
    EXPECT_GE(p["stddev"].get<double>(), 0);
    largest = std::max(largest, p["change_sigmas"].get<double>());
  }
  EXPECT_DOUBLE_EQ(largest, j["largest_change_sigmas"].get<double>());
  EXPECT_GT(largest, 10.0);
}

TEST(RigRefinementRounds, AnExactRigSeenThroughNoiseStaysNominal) {
  const RigConfig nominal = testing::SmallRig();
  const Reconstruction observed =
      testing::MakeObservedScene(RigModel(nominal), 30, 1.5, 4);
  Reconstruction model = OnNominalPoses(observed, RigModel(nominal));
  RigRefinementRounds rounds(nominal, RigBundleAdjustmentOptions{}, 2);
  rounds.Adjust(0, &model);
  const std::string report = rounds.Adjust(1, &model);
  EXPECT_TRUE(rounds.last().kept_nominal) << report;
  EXPECT_LT(MaxRotationErrorDeg(model, observed), 1e-9);
  const nlohmann::json j = nlohmann::json::parse(rounds.last().ToJson());
  EXPECT_TRUE(j["kept_nominal"].get<bool>());
  for (const auto& p : j["parameters"]) {
    EXPECT_EQ(p["kept"].get<double>(), p["nominal"].get<double>()) << p["name"];
    EXPECT_LT(p["change_sigmas"].get<double>(), 3.0) << p["name"];
  }
}

}  // namespace
}  // namespace ento3d
