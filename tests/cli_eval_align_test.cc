// `ento3d eval cloud --align-poses`: a cloud made from poses in another
// frame (a refinement's gauge) is scored after the similarity that aligns
// those poses' camera centres onto the true ones.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/ply_io.h"
#include "core/reconstruction.h"
#include "core/test_util.h"
#include "synth/truth_io.h"
#include "tests/cli_runner.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;
using testing::RunEnto3d;

// A unit-square mesh (two triangles, z = 0) and four cameras above it.
void WriteTruth(const fs::path& dir, Reconstruction* truth) {
  TriangleMesh square;
  square.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.faces = {{0, 1, 2}, {0, 2, 3}};
  WritePlyMesh(dir / "truth" / "mesh.ply", square);
  truth->AddCamera(
      Camera::FromFocalLength(CameraModelId::kPinhole, 1000, 640, 480));
  const Eigen::Vector3d centres[] = {
      {0, 0, 5}, {2, 0, 5}, {0, 2, 6}, {2, 2, 4}};
  for (int i = 0; i < 4; ++i) {
    Image image;
    image.image_id = i + 1;
    image.name = "v" + std::to_string(i) + ".png";
    image.camera_id = truth->cameras().begin()->first;
    // Looking down -z: a half turn about x.
    const Eigen::Quaterniond r(
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    image.cam_from_world = Rigid3(r, -(r * centres[i]));
    truth->AddImage(image);
  }
  WritePosesJson(dir / "truth" / "poses.json", *truth);
}

TEST(CliEvalAlign, ACloudInTheRefinementsFrameScoresAsTheTrueOne) {
  const fs::path dir = testing::FreshTempDir("cli_eval_align");
  Reconstruction truth;
  WriteTruth(dir, &truth);
  // The estimate's frame: scaled, turned and shifted against the truth.
  Sim3 estimate_from_truth;
  estimate_from_truth.scale = 1.7;
  estimate_from_truth.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  estimate_from_truth.translation = {4, -1, 2};
  Reconstruction estimate;
  estimate.AddCamera(truth.cameras().begin()->second);
  for (const auto& [id, image] : truth.images()) {
    Image moved = image;
    moved.cam_from_world =
        estimate_from_truth.TransformPose(image.cam_from_world);
    estimate.AddImage(moved);
  }
  WritePosesJson(dir / "estimate" / "poses.json", estimate);
  PointCloud cloud;
  for (int y = 0; y <= 20; ++y)
    for (int x = 0; x <= 20; ++x)
      cloud.points.push_back(
          (estimate_from_truth * Eigen::Vector3d(x / 20.0, y / 20.0, 0))
              .cast<float>());
  WritePlyPointCloud(dir / "cloud.ply", cloud);

  const std::vector<std::string> args = {"eval",
                                         "cloud",
                                         (dir / "cloud.ply").string(),
                                         "--truth",
                                         dir.string(),
                                         "--tau-mm",
                                         "0.01",
                                         "--no-parts",
                                         "--json",
                                         (dir / "m.json").string()};
  const testing::CliResult plain = RunEnto3d(args);
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  std::vector<std::string> aligned_args = args;
  aligned_args.push_back("--align-poses");
  aligned_args.push_back((dir / "estimate").string());
  const testing::CliResult aligned = RunEnto3d(aligned_args);
  ASSERT_EQ(aligned.exit_code, 0) << aligned.err;
  EXPECT_NE(aligned.out.find("scale 0.588235"), std::string::npos)
      << aligned.out;  // 1 / 1.7
  // Aligned, every point lies on the square (precision 1); as given, none.
  auto precision = [](const std::string& out) {
    const size_t row = out.find("\nall ");
    EXPECT_NE(row, std::string::npos) << out;
    std::istringstream line(out.substr(row + 1));
    std::string part;
    double points, acc_mean, acc_med, comp_mean, comp_med, tau, p;
    line >> part >> points >> acc_mean >> acc_med >> comp_mean >> comp_med >>
        tau >> p;
    return p;
  };
  EXPECT_DOUBLE_EQ(precision(aligned.out), 1.0) << aligned.out;
  EXPECT_DOUBLE_EQ(precision(plain.out), 0.0) << plain.out;
}

TEST(CliEvalAlign, AMissingPosesFileIsAnError) {
  const fs::path dir = testing::FreshTempDir("cli_eval_align_bad");
  Reconstruction truth;
  WriteTruth(dir, &truth);
  PointCloud cloud;
  cloud.points = {{0, 0, 0}};
  WritePlyPointCloud(dir / "cloud.ply", cloud);
  const testing::CliResult result = RunEnto3d(
      {"eval", "cloud", (dir / "cloud.ply").string(), "--truth", dir.string(),
       "--align-poses", (dir / "missing" / "poses.json").string()});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("poses.json"), std::string::npos) << result.err;
}

}  // namespace
}  // namespace ento3d
