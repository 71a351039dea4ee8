#include "mesh/cloud_cleanup.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

using testing::SampleEllipsoid;

// Fraction of normals pointing away from the origin (outward on a sphere).
double OutwardFraction(const PointCloud& cloud) {
  size_t outward = 0;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud.normals[i].dot(cloud.points[i]) > 0) ++outward;
  return double(outward) / double(cloud.size());
}

TEST(CloudCleanup, RemovesInjectedOutliers) {
  PointCloud cloud = SampleEllipsoid(6000, Eigen::Vector3d(1, 1, 1));
  const size_t inliers = cloud.size();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> box(-3.0f, 3.0f);
  size_t injected = 0;
  while (injected < 150) {
    const Eigen::Vector3f p(box(rng), box(rng), box(rng));
    if (std::abs(p.norm() - 1.0f) < 0.3f)
      continue;  // keep them off the surface
    cloud.points.push_back(p);
    cloud.normals.push_back(Eigen::Vector3f::UnitZ());
    ++injected;
  }
  CloudCleanupOptions options;
  options.radius_mm = 0.15;
  CloudCleanupSummary summary;
  const PointCloud clean = CleanCloud(cloud, options, {}, &summary);
  size_t outliers_left = 0;
  for (const Eigen::Vector3f& p : clean.points)
    if (std::abs(p.norm() - 1.0f) > 0.01f) ++outliers_left;
  EXPECT_LE(outliers_left, 3u) << summary.Report();
  EXPECT_GE(clean.size(), size_t(0.97 * inliers)) << summary.Report();
  EXPECT_EQ(summary.input_points, inliers + injected);
  EXPECT_EQ(summary.orientation, "input");
}

TEST(CloudCleanup, EstimatesAndOrientsNormalsByMst) {
  PointCloud cloud = SampleEllipsoid(4000, Eigen::Vector3d(1.5, 1, 0.7));
  cloud.normals.clear();
  CloudCleanupSummary summary;
  const PointCloud clean =
      CleanCloud(cloud, CloudCleanupOptions{}, {}, &summary);
  ASSERT_TRUE(clean.HasNormals());
  EXPECT_TRUE(summary.normals_estimated);
  EXPECT_EQ(summary.orientation, "mst");
  EXPECT_GT(OutwardFraction(clean), 0.99) << summary.Report();
}

TEST(CloudCleanup, OrientsTowardCameraCentres) {
  PointCloud cloud = SampleEllipsoid(3000, Eigen::Vector3d(1, 1, 1));
  cloud.normals.clear();
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < 12; ++k) {
    const double a = 2 * M_PI * k / 12;
    centres.emplace_back(20 * std::cos(a), 20 * std::sin(a), 5.0);
    centres.emplace_back(20 * std::cos(a), 20 * std::sin(a), -5.0);
  }
  centres.emplace_back(0, 0, 20);
  centres.emplace_back(0, 0, -20);
  CloudCleanupSummary summary;
  const PointCloud clean =
      CleanCloud(cloud, CloudCleanupOptions{}, centres, &summary);
  EXPECT_EQ(summary.orientation, "cameras");
  EXPECT_GT(OutwardFraction(clean), 0.99);
}

TEST(CloudCleanup, VoxelDownSamples) {
  const PointCloud cloud = SampleEllipsoid(20000, Eigen::Vector3d(1, 1, 1));
  CloudCleanupOptions options;
  options.voxel_size_mm = 0.1;
  CloudCleanupSummary summary;
  const PointCloud clean = CleanCloud(cloud, options, {}, &summary);
  // About area / voxel^2 voxels are occupied (4 pi / 0.01 ~ 1257, times a
  // factor for the slant of the surface through the voxels).
  EXPECT_LT(summary.after_voxel, 4000u);
  EXPECT_GT(summary.after_voxel, 900u);
  for (const Eigen::Vector3f& n : clean.normals)
    EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
}

TEST(CloudCleanup, BadInputGivesClearErrors) {
  CloudCleanupSummary summary;
  try {
    CleanCloud(PointCloud{}, CloudCleanupOptions{}, {}, &summary, "fused.ply");
    FAIL() << "no error for an empty cloud";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fused.ply: is empty"),
              std::string::npos)
        << e.what();
  }
  PointCloud tiny;
  tiny.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(CleanCloud(tiny, CloudCleanupOptions{}, {}, &summary), Error);
  // NaN coordinates are dropped and counted, not propagated.
  PointCloud with_nan = SampleEllipsoid(2000, Eigen::Vector3d(1, 1, 1));
  with_nan.points[5].x() = std::nanf("");
  with_nan.points[9].z() = INFINITY;
  const PointCloud clean =
      CleanCloud(with_nan, CloudCleanupOptions{}, {}, &summary);
  EXPECT_EQ(summary.removed_invalid, 2u);
  for (const Eigen::Vector3f& p : clean.points) EXPECT_TRUE(p.allFinite());
  PointCloud all_nan;
  all_nan.points.assign(50, Eigen::Vector3f::Constant(std::nanf("")));
  EXPECT_THROW(CleanCloud(all_nan, CloudCleanupOptions{}, {}, &summary), Error);
  CloudCleanupOptions bad;
  bad.voxel_size_mm = -1;
  std::string error;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("voxel_size_mm"), std::string::npos);
  EXPECT_THROW(CleanCloud(with_nan, bad, {}, &summary), OptionError);
}

}  // namespace
}  // namespace ento3d
