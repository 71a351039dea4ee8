// Quality guards (CTest label "quality"): small, fast versions of the
// benchmarks, each scored against the simulator's truth with a threshold
// just below what the code scores today, so that a change that costs
// quality fails CI instead of waiting for someone to run a bench. One seed,
// small images; the full tables stay in bench/ (docs/tuning.md).
//
// Measured when the thresholds were set (`ento3d eval ... --json`):
// - stacking and masks, 3 views 480x360, 16 slices, 8x8 outline samples,
//   seed 1: PSNR inside the true masks median 36.72 dB, mean 33.69 dB
//   (without the slice alignment, --no-align: 16.46 dB); pooled mask IoU
//   0.9604, thin-part recall 0.9591 (with the depth-haze peel off,
//   --haze-reach 0: IoU 0.9358).
// - dense stereo, 2x12 views 480x360, true poses, stride 1, seed 1: F at 2
//   ground px 0.8186, completeness 0.8843, median accuracy 0.0620 mm (with
//   the NCC refinement off, --ncc-radius 0: 0.7903, 0.8654, 0.0768 mm; with
//   the paper's wide DAISY radius 12: F 0.3696).
// - its mesh (`ento3d mesh`, defaults): F at 2 ground px 0.8610, chamfer
//   0.0802 mm, normal consistency 0.8112 (without the mesh smoothing,
//   --mesh-smooth 0: 0.8662, 0.0789 mm, 0.7406).
// - SfM (`ento3d sfm`) of a 24-image orbit at 480x360, seed 1, Sim3-aligned:
//   24 of 24 registered, rotations 0.0260 deg, true points reprojected
//   0.173 px (the same in two runs; with observations kept up to 8 px,
//   --max-error 8: 0.212 px; with FAST corners: 0.163 deg, 0.949 px).
// - refine's guards are in refine_end_to_end_test.cc (same label).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace ento3d {
namespace {

using testing::RunEnto3d;

// SfM bounds: today's scores plus about a third (see the top).
constexpr double kSfmRotationDeg = 0.035;
constexpr double kSfmReprojectionPx = 0.20;

void RunStep(const std::vector<std::string>& args) {
  const testing::CliResult result = RunEnto3d(args);
  ASSERT_EQ(result.exit_code, 0) << args[0] << ": " << result.err;
}

json ReadJson(const fs::path& path) {
  return json::parse(ReadFileToString(path));
}

TEST(Quality, StackingAndMasksOfASpecimen) {
  const fs::path folder = testing::FreshTempDir("quality_masks") / "specimen";
  ASSERT_NO_FATAL_FAILURE(
      RunStep({"synth", "--out", folder.string(), "--views", "1x3", "--width",
               "480", "--height", "360", "--slices", "16", "--supersampling",
               "8", "--seed", "1"}));
  ASSERT_NO_FATAL_FAILURE(RunStep({"stack", folder.string()}));
  ASSERT_NO_FATAL_FAILURE(RunStep({"mask", folder.string()}));
  const fs::path scores = folder / "mask_scores.json";
  ASSERT_NO_FATAL_FAILURE(
      RunStep({"eval", "masks", (folder / "masks").string(), "--truth",
               folder.string(), "--json", scores.string()}));
  const fs::path image_scores = folder / "image_scores.json";
  ASSERT_NO_FATAL_FAILURE(
      RunStep({"eval", "images", (folder / "images").string(), "--truth",
               folder.string(), "--masks", "--json", image_scores.string()}));
  const json psnr = ReadJson(image_scores).at("psnr_db");
  EXPECT_GE(psnr.at("median").get<double>(), 36.3) << psnr.dump(1);
  EXPECT_GE(psnr.at("mean").get<double>(), 33.3) << psnr.dump(1);
  const json pooled = ReadJson(scores).at("pooled");
  EXPECT_GE(pooled.at("iou").get<double>(), 0.955) << pooled.dump(1);
  EXPECT_GE(pooled.at("thin_recall").get<double>(), 0.94) << pooled.dump(1);
}

TEST(Quality, DenseStereoWithTruePosesThenItsMesh) {
  const fs::path folder = testing::FreshTempDir("quality_stereo") / "specimen";
  ASSERT_NO_FATAL_FAILURE(RunStep(
      {"synth", "--out", folder.string(), "--views", "2x12", "--width", "480",
       "--height", "360", "--slices", "1", "--with-masks", "--seed", "1"}));
  ASSERT_NO_FATAL_FAILURE(
      RunStep({"densify", folder.string(), "--poses", "truth"}));
  const fs::path scores = folder / "cloud_scores.json";
  ASSERT_NO_FATAL_FAILURE(RunStep(
      {"eval", "cloud", (folder / "dense" / "fused.ply").string(), "--truth",
       folder.string(), "--tau-px", "2", "--json", scores.string()}));
  const json all = ReadJson(scores).at("parts").at(0);
  ASSERT_EQ(all.at("name").get<std::string>(), "all");
  const json& at_2px = all.at("thresholds").at(0);
  EXPECT_GE(at_2px.at("fscore").get<double>(), 0.80) << all.dump(1);
  EXPECT_GE(at_2px.at("completeness").get<double>(), 0.87) << all.dump(1);
  EXPECT_LE(all.at("accuracy").at("median").get<double>(), 0.068)
      << all.dump(1);

  ASSERT_NO_FATAL_FAILURE(RunStep({"mesh", folder.string()}));
  const fs::path mesh_scores = folder / "mesh_scores.json";
  ASSERT_NO_FATAL_FAILURE(RunStep(
      {"eval", "mesh", (folder / "mesh" / "mesh.ply").string(), "--truth",
       folder.string(), "--tau-px", "2", "--json", mesh_scores.string()}));
  const json mesh = ReadJson(mesh_scores);
  EXPECT_GE(mesh.at("thresholds").at(0).at("fscore").get<double>(), 0.845)
      << mesh.at("thresholds").dump(1);
  EXPECT_LE(mesh.at("chamfer_mm").get<double>(), 0.085);
  EXPECT_GE(mesh.at("normal_consistency").get<double>(), 0.79);
}

TEST(Quality, SfmOfASyntheticOrbit) {
  const fs::path folder = testing::FreshTempDir("quality_sfm") / "orbit";
  ASSERT_NO_FATAL_FAILURE(
      RunStep({"synth", "--out", folder.string(), "--sequence", "24", "--width",
               "480", "--height", "360", "--seed", "1"}));
  // Fewer features and partners than the defaults: a third of the time,
  // and the same poses to within a hundredth of a degree.
  ASSERT_NO_FATAL_FAILURE(RunStep(
      {"sfm", (folder / "images").string(), "--out", (folder / "sfm").string(),
       "--max-features", "2000", "--partners", "0", "--match-window", "5"}));
  const fs::path scores = folder / "pose_scores.json";
  ASSERT_NO_FATAL_FAILURE(RunStep(
      {"eval", "poses", (folder / "sfm" / "sparse" / "0").string(), "--truth",
       folder.string(), "--align", "--json", scores.string()}));
  const json poses = ReadJson(scores);
  EXPECT_EQ(poses.at("matched_images").get<int>(), 24) << poses.dump(1);
  EXPECT_LE(poses.at("rotation_deg").at("mean").get<double>(), kSfmRotationDeg)
      << poses.dump(1);
  EXPECT_LE(poses.at("reprojection_px").at("mean").get<double>(),
            kSfmReprojectionPx)
      << poses.dump(1);
}

}  // namespace
}  // namespace ento3d
