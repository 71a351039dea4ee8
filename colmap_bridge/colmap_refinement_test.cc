#include "colmap_bridge/colmap_refinement.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "colmap_bridge/test_support.h"
#include "core/error.h"
#include "core/rig_config_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

Reconstruction RigPriors() {
  RigConfig config;
  config.acquisition.pan_count = 6;
  config.acquisition.pan_step_deg = 60;
  return RigModel(config).MakeReconstruction(0);
}

TEST(ColmapRefinement, PoseChangesAreFlaggedAgainstTheRigUncertainty) {
  const Reconstruction priors = RigPriors();
  Reconstruction refined = priors;
  // Move one view by 5 mm: beyond 3 sigma of 1 mm.
  Image& moved = refined.image(2);
  moved.cam_from_world.translation += Eigen::Vector3d(0, 0, 5);
  RigUncertainty uncertainty;
  const auto changes =
      ComparePosesWithPriors(refined, priors, uncertainty, 3.0);
  ASSERT_EQ(changes.size(), priors.images().size());
  for (const ViewPoseChange& c : changes) {
    EXPECT_EQ(c.suspicious, c.name == moved.name) << c.name;
    if (c.name == moved.name) {
      EXPECT_NEAR(c.centre_mm, 5.0, 1e-9);
      EXPECT_NEAR(c.rotation_deg, 0.0, 1e-9);
    }
  }
  uncertainty.position_mm = 2.0;  // 3 sigma = 6 mm: no longer suspicious
  for (const ViewPoseChange& c :
       ComparePosesWithPriors(refined, priors, uncertainty, 3.0))
    EXPECT_FALSE(c.suspicious);
}

TEST(ColmapRefinement, AlignmentBringsAModelBackOntoThePriorCentres) {
  const Reconstruction priors = RigPriors();
  Reconstruction model = priors;
  Sim3 away;
  away.scale = 0.01;  // colmap's arbitrary scale
  away.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  away.translation = Eigen::Vector3d(3, -1, 2);
  model.Transform(away);
  Sim3 applied;
  const double rms = AlignOntoPriorCentres(priors, &model, &applied);
  EXPECT_LT(rms, 1e-9);
  EXPECT_NEAR(applied.scale, 100.0, 1e-6);
  for (const auto& [id, image] : model.images()) {
    EXPECT_LT(
        (image.ProjectionCentre() - priors.image(id).ProjectionCentre()).norm(),
        1e-8);
    EXPECT_LT(RotationDistanceDeg(image.cam_from_world.rotation,
                                  priors.image(id).cam_from_world.rotation),
              1e-6);
  }
  Reconstruction two;
  two.AddCamera(priors.cameras().begin()->second);
  two.AddImage(priors.image(1));
  two.AddImage(priors.image(2));
  EXPECT_THROW(AlignOntoPriorCentres(priors, &two), Error);
}

TEST(ColmapRefinement, ModelFolderIsReplacedAsAWhole) {
  const fs::path dir = testing::FreshTempDir("refine_replace_folder");
  const Reconstruction priors = RigPriors();
  fs::create_directories(dir / "sparse");
  testing::WriteBytes(dir / "sparse" / "stale.txt", "old");
  ReplaceModelFolder(dir / "sparse", priors, ModelFormat::kText,
                     {{"refine_summary.json", "{}\n"}});
  EXPECT_FALSE(fs::exists(dir / "sparse" / "stale.txt"));
  EXPECT_EQ(testing::FileBytes(dir / "sparse" / "refine_summary.json"), "{}\n");
  EXPECT_EQ(ReadModel(dir / "sparse").images().size(), priors.images().size());
  // A model that cannot be written leaves the old folder as it was.
  Reconstruction bad = priors;
  bad.image(1).name = "../escape.png";
  EXPECT_THROW(ReplaceModelFolder(dir / "sparse", bad, ModelFormat::kText),
               Error);
  EXPECT_TRUE(fs::exists(dir / "sparse" / "refine_summary.json"));
  EXPECT_EQ(testing::CountFiles(dir), 1u);  // no temporary left behind
}

TEST(ColmapRefinement, SummaryReportsAndJsonCarryTheNumbers) {
  ColmapRefineSummary summary;
  summary.refiner = "rig";
  summary.num_images = 3;
  summary.listed_pairs = 3;
  summary.verified_pairs = 2;
  summary.first_round_points = 120;
  summary.final_points = 100;
  summary.reprojection_before_px = 7.5;
  summary.reprojection_after_px = std::nan("");  // must not break the JSON
  summary.weak_views = {"t0_p02.png"};
  summary.changes = {{"t0_p00.png", 0.5, 1.0, 40, false},
                     {"t0_p01.png", 0.1, 9.0, 35, true},
                     {"t0_p02.png", 0.0, 0.0, 0, false}};
  summary.suspicious_views = {"t0_p01.png"};
  summary.unobserved_views = {"t0_p02.png"};
  const std::string report = summary.Report();
  EXPECT_NE(report.find("2 of 3 listed pairs"), std::string::npos) << report;
  EXPECT_NE(report.find("max 9"), std::string::npos) << report;
  EXPECT_NE(report.find("suspicious views, moved far from the prior (1): "
                        "t0_p01.png"),
            std::string::npos)
      << report;
  const nlohmann::json j = nlohmann::json::parse(summary.ToJson());
  EXPECT_EQ(j["refiner"], "rig");
  EXPECT_EQ(j["final_points"], 100);
  EXPECT_DOUBLE_EQ(j["reprojection_before_px"].get<double>(), 7.5);
  EXPECT_TRUE(j["reprojection_after_px"].is_null());
  ASSERT_EQ(j["views"].size(), 3u);
  EXPECT_EQ(j["views"][1]["suspicious"], true);
  EXPECT_DOUBLE_EQ(j["views"][1]["centre_mm"].get<double>(), 9.0);
}

TEST(ColmapRefinement, BadOptionsAndMissingColmapAreClearErrors) {
  ColmapRefineOptions options;
  std::string error;
  EXPECT_TRUE(options.Check(&error)) << error;
  options.rounds = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("rounds"), std::string::npos);
  options = ColmapRefineOptions{};
  options.features.peak_threshold = -1;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("peak_threshold"), std::string::npos);

  const fs::path dir = testing::FreshTempDir("refine_no_colmap");
  SaveRigConfig(RigConfig{}, dir / "rig.yaml");
  options = ColmapRefineOptions{};
  options.runner.executable = "ento3d-no-such-colmap";
  try {
    RefineWithColmap(dir, options);
    FAIL() << "ran without colmap";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("apt install colmap"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "sparse"));
}

}  // namespace
}  // namespace ento3d
