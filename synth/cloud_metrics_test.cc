#include "synth/cloud_metrics.h"

#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/error.h"
#include "core/test_meshes.h"

namespace ento3d {
namespace {

PointCloud SampledCloud(const TriangleMesh& mesh, double density,
                        uint64_t seed = 99) {
  SurfaceSamplingOptions options;
  options.samples_per_mm2 = density;
  options.seed = seed;
  PointCloud cloud;
  cloud.points = SampleSurface(mesh, options).points;
  return cloud;
}

CloudMetricsOptions Options(std::vector<double> thresholds) {
  CloudMetricsOptions options;
  options.thresholds_mm = std::move(thresholds);
  options.sampling.samples_per_mm2 = 4000;
  return options;
}

TEST(EvaluateCloud, CloudOnTheSurfaceIsAccurateAndComplete) {
  const TriangleMesh cube = testing::MakeCube(1.0);
  const CloudMetrics m =
      EvaluateCloud(SampledCloud(cube, 40000), cube, Options({0.02}));
  ASSERT_EQ(m.parts.size(), 1u);
  const CloudPartMetrics& all = m.parts[0];
  EXPECT_EQ(all.name, "all");
  EXPECT_LT(all.accuracy.max, 1e-6);
  EXPECT_LT(all.completeness.max, 0.02);
  EXPECT_DOUBLE_EQ(all.scores[0].precision, 1.0);
  EXPECT_DOUBLE_EQ(all.scores[0].completeness, 1.0);
  EXPECT_DOUBLE_EQ(all.scores[0].fscore, 1.0);
  EXPECT_NEAR(m.surface_area_mm2, 6.0, 1e-9);
}

TEST(EvaluateCloud, ShiftedCloudHasAccuracyDelta) {
  const TriangleMesh square = testing::MakeSquare(2.0);
  PointCloud cloud = SampledCloud(square, 20000);
  const double delta = 0.1;
  for (Eigen::Vector3f& p : cloud.points) p.z() += delta;
  const CloudMetrics m = EvaluateCloud(cloud, square, Options({0.09, 0.15}));
  const CloudPartMetrics& all = m.parts[0];
  EXPECT_NEAR(all.accuracy.mean, delta, 1e-6);
  EXPECT_NEAR(all.accuracy.median, delta, 1e-6);
  EXPECT_NEAR(all.accuracy.max, delta, 1e-6);
  EXPECT_GE(all.completeness.median, delta - 1e-6);
  EXPECT_DOUBLE_EQ(all.scores[0].precision, 0.0);
  EXPECT_DOUBLE_EQ(all.scores[0].completeness, 0.0);
  EXPECT_DOUBLE_EQ(all.scores[0].fscore, 0.0);
  EXPECT_DOUBLE_EQ(all.scores[1].precision, 1.0);
  EXPECT_DOUBLE_EQ(all.scores[1].completeness, 1.0);
}

TEST(EvaluateCloud, HalfTheSurfaceMissingIsHalfComplete) {
  const TriangleMesh cube = testing::MakeCube(1.0);
  // Keep the three faces at +x, +y, +z only.
  PointCloud cloud;
  for (const Eigen::Vector3f& p : SampledCloud(cube, 40000).points) {
    if (p.maxCoeff() > 0.5f - 1e-6f) cloud.points.push_back(p);
  }
  const CloudMetrics m = EvaluateCloud(cloud, cube, Options({0.01}));
  EXPECT_DOUBLE_EQ(m.parts[0].scores[0].precision, 1.0);
  EXPECT_NEAR(m.parts[0].scores[0].completeness, 0.5, 0.02);
  EXPECT_NEAR(m.parts[0].scores[0].fscore, 2.0 / 3.0, 0.02);
}

TEST(EvaluateCloud, ScoresEachPartAndTheThinParts) {
  TriangleMesh mesh = testing::MakeCube(1.0, {0, 0, 0}, 1);  // body
  mesh.Append(testing::MakeCube(1.0, {4, 0, 0}, 2));         // legs
  // The whole body, plus one point 0.2 mm off the leg cube.
  PointCloud cloud = SampledCloud(testing::MakeCube(1.0), 20000);
  cloud.points.emplace_back(4.7f, 0.0f, 0.0f);
  const CloudMetrics m = EvaluateCloud(cloud, mesh, Options({0.05}));
  ASSERT_EQ(m.parts.size(), 4u);
  EXPECT_EQ(m.parts[1].name, "body");
  EXPECT_EQ(m.parts[2].name, "legs");
  EXPECT_EQ(m.parts[3].name, "thin");
  EXPECT_EQ(m.parts[1].accuracy.count, cloud.size() - 1);
  EXPECT_DOUBLE_EQ(m.parts[1].scores[0].completeness, 1.0);
  ASSERT_EQ(m.parts[2].accuracy.count, 1u);
  EXPECT_NEAR(m.parts[2].accuracy.mean, 0.2, 1e-6);
  EXPECT_DOUBLE_EQ(m.parts[2].scores[0].precision, 0.0);
  EXPECT_LT(m.parts[2].scores[0].completeness, 0.01);
  EXPECT_EQ(m.parts[3].accuracy.count, 1u);
  EXPECT_NEAR(m.parts[0].scores[0].completeness, 0.5, 0.01);
}

TEST(EvaluateCloud, EmptyCloudScoresZero) {
  const CloudMetrics m =
      EvaluateCloud(PointCloud{}, testing::MakeCube(), Options({0.1}));
  EXPECT_EQ(m.num_points, 0u);
  EXPECT_DOUBLE_EQ(m.parts[0].scores[0].completeness, 0.0);
  EXPECT_DOUBLE_EQ(m.parts[0].scores[0].fscore, 0.0);
}

TEST(EvaluateCloud, RejectsBadThresholds) {
  EXPECT_THROW(EvaluateCloud(PointCloud{}, testing::MakeCube(), Options({})),
               OptionError);
  EXPECT_THROW(
      EvaluateCloud(PointCloud{}, testing::MakeCube(), Options({-1.0})),
      OptionError);
  EXPECT_THROW(EvaluateCloud(PointCloud{}, TriangleMesh{}, Options({0.1})),
               Error);
}

TEST(GroundPixelMm, IsTheMeanDistanceOverFocalLength) {
  Reconstruction truth;
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 1000.0, 640, 480);
  camera.camera_id = 1;
  truth.AddCamera(camera);
  for (int i = 0; i < 2; ++i) {
    Image image;
    image.image_id = i + 1;
    image.name = "v" + std::to_string(i);
    image.camera_id = 1;
    // Camera centre at (0, 0, -d): distance d from the origin.
    image.cam_from_world =
        Rigid3(Eigen::Quaterniond::Identity(), {0, 0, i == 0 ? 100.0 : 200.0});
    truth.AddImage(image);
  }
  EXPECT_NEAR(GroundPixelMm(truth, Eigen::Vector3d::Zero()), 0.15, 1e-12);
  EXPECT_THROW(GroundPixelMm(Reconstruction{}, Eigen::Vector3d::Zero()), Error);
}

}  // namespace
}  // namespace ento3d
