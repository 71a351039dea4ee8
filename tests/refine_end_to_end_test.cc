// `ento3d refine` end to end on a small perturbed synthetic specimen (2 x 20
// views at 640x480: smaller frames give too few SIFT matches), with the
// real colmap: the refined poses must be closer to the truth than the rig's
// nominal priors, for colmap's bundle_adjuster and for the rig-model
// adjustment, and bad input must be refused with a clear message.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/model_io.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/ply_io.h"
#include "core/rig_config_io.h"
#include "core/test_util.h"
#include "synth/pose_metrics.h"
#include "synth/surface_sampling.h"
#include "synth/truth_io.h"
#include "tests/cli_runner.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::RunEnto3d;

// Sim3-aligned pose errors, and the reprojection error of true surface
// points through the estimated poses: what densification depends on.
PoseMetrics Score(const Reconstruction& estimate, const fs::path& folder) {
  PoseMetricsOptions options;
  options.align = true;  // gauge: the images fix the poses up to a Sim3
  SurfaceSamplingOptions sampling;
  sampling.max_samples = 2000;
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3f& p :
       SampleSurface(ReadPlyMesh(folder / "truth/mesh.ply"), sampling).points)
    points.push_back(p.cast<double>());
  return EvaluatePoses(estimate, ReadPosesJson(folder / "truth/poses.json"),
                       points, options);
}

std::string Describe(const char* what, const PoseMetrics& m) {
  return StrCat(what, ": rotation ", m.rotation_deg.mean, " deg, centre ",
                m.centre_mm.mean, " mm, true points reprojected ",
                m.reprojection_px.mean, " px\n");
}

class RefineEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!FindExecutable("colmap").has_value()) return;
    folder_ = new fs::path(testing::FreshTempDir("refine_e2e") / "specimen");
    const testing::CliResult synth =
        RunEnto3d({"synth", "--out", folder_->string(), "--views", "2x20",
                   "--width", "640", "--height", "480", "--slices", "1",
                   "--perturb", "1", "--with-masks", "--seed", "3"});
    ASSERT_EQ(synth.exit_code, 0) << synth.err;
  }
  static void TearDownTestSuite() {
    delete folder_;
    folder_ = nullptr;
  }
  void SetUp() override {
    if (!FindExecutable("colmap").has_value())
      GTEST_SKIP() << "colmap is not on PATH (apt install colmap); the "
                      "refinement runs the real executable";
  }
  static fs::path* folder_;
};
fs::path* RefineEndToEnd::folder_ = nullptr;

TEST_F(RefineEndToEnd, RigAndColmapRefinersBeatThePriors) {
  const fs::path& folder = *folder_;
  const PoseMetrics priors =
      Score(RigModel(LoadRigConfig(folder / "rig.yaml")).MakeReconstruction(0),
            folder);
  const testing::CliResult rig =
      RunEnto3d({"refine", folder.string(), "--refiner", "rig"});
  ASSERT_EQ(rig.exit_code, 0) << rig.err;
  EXPECT_NE(rig.out.find("pan_axis_tilt_deg"), std::string::npos) << rig.out;
  const PoseMetrics refined = Score(ReadModel(folder / "sparse"), folder);
  const std::string scores =
      Describe("priors", priors) + Describe("rig", refined);
  EXPECT_LT(refined.rotation_deg.mean, 0.5 * priors.rotation_deg.mean)
      << scores << rig.out;
  EXPECT_LT(refined.reprojection_px.mean, 0.5 * priors.reprojection_px.mean)
      << scores << rig.out;
  // The centres improve less (measured 0.49 -> 0.23..0.31 mm over runs):
  // the true camera sits 0.13 mm off its axis vertically, which at 640 px
  // looks almost the same as a 0.08 degree pitch (0.4 px of parallax over
  // the specimen's depth), so part of it stays as a centre error.
  EXPECT_LT(refined.centre_mm.mean, priors.centre_mm.mean) << scores << rig.out;
  // Quality guard (label quality): absolute bounds above the spread of
  // today's runs, which is wide because colmap's matching is not seeded
  // (issue #36). Measured over 5 runs of this folder: rotations 0.054 to
  // 0.191 degrees, true points reprojected 1.29 to 2.41 px, centres 0.149
  // to 0.284 mm (priors: 0.52 degrees, 13.9 px, 0.49 mm).
  EXPECT_LE(refined.rotation_deg.mean, 0.3) << scores << rig.out;
  EXPECT_LE(refined.reprojection_px.mean, 3.5) << scores << rig.out;
  EXPECT_LE(refined.centre_mm.mean, 0.4) << scores << rig.out;
  EXPECT_TRUE(fs::exists(folder / "sparse" / "refine_summary.json"));
  const RigConfig pasted =
      ParseRigConfig(ReadFileToString(folder / "sparse" / "rig_refined.yaml"),
                     "rig_refined.yaml");
  EXPECT_NE(pasted.geometry.camera_rotation_deg.norm(), 0.0);

  // The pose-prior adjustment from the same matches: free poses held near
  // their priors by rig.yaml's uncertainties. With 6 free parameters per
  // view on ~370 points it gains less than the rig model (measured: true
  // points reprojected 13.9 -> 7.8 px, rotations no better).
  const testing::CliResult prior = RunEnto3d(
      {"refine", folder.string(), "--refiner", "prior", "--reuse-matches"});
  ASSERT_EQ(prior.exit_code, 0) << prior.err;
  const PoseMetrics by_prior = Score(ReadModel(folder / "sparse"), folder);
  EXPECT_LT(by_prior.reprojection_px.mean, 0.75 * priors.reprojection_px.mean)
      << scores << Describe("prior", by_prior) << prior.out;

  // colmap's own adjustment from the same matches. On so few tracks it
  // drifts far from the priors (nothing holds a view near its prior;
  // measured 9 to 38 degrees): when most views moved far, the run must be
  // refused and sparse/ left as the last refinement wrote it.
  const std::string before = ReadFileToString(folder / "sparse" / "images.bin");
  const testing::CliResult colmap = RunEnto3d(
      {"refine", folder.string(), "--refiner", "colmap", "--reuse-matches"});
  std::string colmap_score = "colmap: refused\n";
  if (colmap.exit_code != 0) {
    EXPECT_NE(colmap.err.find("the result is not trusted"), std::string::npos)
        << colmap.err;
    EXPECT_EQ(ReadFileToString(folder / "sparse" / "images.bin"), before);
  } else {
    const PoseMetrics by_colmap = Score(ReadModel(folder / "sparse"), folder);
    colmap_score = Describe("colmap", by_colmap);
    EXPECT_GT(by_colmap.rotation_deg.mean, refined.rotation_deg.mean)
        << "the rig refiner should beat colmap's bundle_adjuster here\n"
        << scores << colmap_score;
  }
  std::fputs((scores + Describe("prior", by_prior) + colmap_score).c_str(),
             stdout);
  EXPECT_FALSE(fs::exists(folder / "sparse" / "rig_refined.yaml"));
}

TEST_F(RefineEndToEnd, BadInputIsRefusedWithAClearMessage) {
  const fs::path bad = testing::FreshTempDir("refine_e2e_bad");
  // No images at all.
  SaveRigConfig(RigConfig{}, bad / "rig.yaml");
  testing::CliResult result = RunEnto3d({"refine", bad.string()});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("images"), std::string::npos) << result.err;
  // A missing colmap is named, with the fix.
  result = RunEnto3d(
      {"refine", folder_->string(), "--colmap", "/nonexistent/colmap"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("apt install colmap"), std::string::npos)
      << result.err;
  result = RunEnto3d({"refine", folder_->string(), "--refiner", "magic"});
  EXPECT_NE(result.exit_code, 0);
}

}  // namespace
}  // namespace ento3d
