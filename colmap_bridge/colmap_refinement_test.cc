#include "colmap_bridge/colmap_refinement.h"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "colmap_bridge/middlebury.h"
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
  EXPECT_NE(error.find("peak-threshold"), std::string::npos);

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

TEST(ColmapRefinement, FolderWithoutRigNeedsPriorPoses) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path dir = testing::FreshTempDir("refine_no_rig_no_priors");
  fs::create_directories(dir / "images");
  try {
    RefineWithColmap(dir, ColmapRefineOptions{});
    FAIL() << "refined without a rig or priors";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("import middlebury"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "sparse"));
}

// A folder without a rig: Middlebury templeSparseRing's calibration, each
// pose turned by 1 degree and moved by 5 mm (about 1 % of the camera
// distance), as the priors in sparse/. The adjuster stands in for a perfect
// one (it puts back the given poses), so the test checks the plumbing:
// export from the prior model, nearest-view matching, triangulation from
// the priors, the adjusted poses reaching sparse/ under the right names,
// and a second refinement starting from the saved priors rather than from
// the first one's output. (colmap's own bundle_adjuster drifts on this
// ring; refine_temple_bench measures the adjusters.)
TEST(ColmapRefinement, GivenPosesWithoutARigAreRefined) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path dataset =
      testing::DatasetsDir() / "middlebury" / "templeSparseRing";
  std::error_code ec;
  if (testing::DatasetsDir().empty() ||
      !fs::is_regular_file(dataset / "templeSR_par.txt", ec)) {
    GTEST_SKIP() << "the shared Middlebury templeSparseRing dataset is absent ("
                 << dataset.string() << "); skipping";
  }
  MiddleburyOptions reader;
  reader.scale = 1000.0;
  const Reconstruction given =
      ReadMiddleburyPar(dataset / "templeSR_par.txt", reader);
  Reconstruction priors = given;
  int i = 0;
  for (const auto& [id, image] : given.images()) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(std::cos(i), std::sin(i), 0.5).normalized();
    const Eigen::Vector3d shift =
        5.0 *
        Eigen::Vector3d(std::sin(2 * i), 0.3, std::cos(2 * i)).normalized();
    const Eigen::Quaterniond rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 180.0, axis)) *
        image.cam_from_world.rotation;
    const Eigen::Vector3d centre = image.ProjectionCentre() + shift;
    priors.image(id).cam_from_world = Rigid3(rotation, -(rotation * centre));
    ++i;
  }
  const fs::path dir = testing::FreshTempDir("refine_no_rig");
  fs::create_directories(dir / "images");
  for (const auto& [id, image] : given.images())
    fs::create_symlink(fs::absolute(dataset / image.name),
                       dir / "images" / image.name);
  WriteModel(dir / "sparse", priors, ModelFormat::kBinary);

  auto mean_rotation_error = [&](Reconstruction model) {
    AlignOntoPriorCentres(given, &model);
    double sum = 0;
    for (const auto& [id, image] : model.images()) {
      sum += RotationDistanceDeg(image.cam_from_world.rotation,
                                 given.image(given.FindImageByName(image.name))
                                     .cam_from_world.rotation);
    }
    return sum / model.images().size();
  };
  const double before = mean_rotation_error(priors);
  ASSERT_GT(before, 0.8);

  size_t adjusted_points = 0;
  const ReconstructionAdjuster put_back_given = [&](int, Reconstruction* r) {
    adjusted_points = r->points3D().size();
    for (auto& [id, image] : r->images()) {
      EXPECT_EQ(image.name, given.image(id).name);  // ids kept from the priors
      image.cam_from_world = given.image(id).cam_from_world;
    }
    return std::string("given poses");
  };
  ColmapRefineOptions options;
  options.features.num_threads = 2;
  options.rounds = 1;
  // The given poses are 1 degree and ~5 mm from the perturbed priors, far
  // beyond the default sigmas: this checks the plumbing, not the trust.
  options.max_suspicious_fraction = 1.0;
  const ColmapRefineSummary summary =
      RefineWithColmap(dir, options, put_back_given);
  EXPECT_EQ(summary.num_images, given.images().size());
  EXPECT_GT(summary.verified_pairs, given.images().size());
  EXPECT_GT(adjusted_points, 200u);
  EXPECT_GT(summary.reprojection_before_px, 5.0);  // the perturbation shows
  const Reconstruction refined = ReadModel(dir / "sparse");
  EXPECT_EQ(refined.images().size(), given.images().size());
  EXPECT_TRUE(fs::is_regular_file(dir / "sparse" / "refine_summary.json"));
  EXPECT_LT(mean_rotation_error(refined), 0.01);

  // Again from scratch: sparse/ is now a refinement, so the priors must be
  // the saved perturbed poses (changes of about a degree), not `refined`.
  const ColmapRefineSummary again =
      RefineWithColmap(dir, options, put_back_given);
  double mean_change = 0;
  for (const ViewPoseChange& c : again.changes) mean_change += c.rotation_deg;
  mean_change /= std::max<size_t>(1, again.changes.size());
  EXPECT_GT(mean_change, 0.5);
}

}  // namespace
}  // namespace ento3d
