#include "mesh/cloud_cleanup.h"

#include <array>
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

// A plane sampled densely (0.01 mm) next to a strip sampled three times
// more sparsely (a surface seen at grazing angles), and five isolated
// points 0.5 mm above it.
TEST(CloudCleanup, KeepsSparseSurfaceButNotIsolatedOutliers) {
  PointCloud cloud;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j)
      cloud.points.emplace_back(0.01f * i, 0.01f * j, 0.0f);
  const size_t dense = cloud.size();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 34; ++j)
      cloud.points.emplace_back(1.02f + 0.03f * i, 0.03f * j, 0.0f);
  const size_t sparse = cloud.size() - dense;
  for (int i = 0; i < 5; ++i) cloud.points.emplace_back(0.2f * i, 0.5f, 0.5f);
  cloud.normals.assign(cloud.size(), Eigen::Vector3f::UnitZ());
  auto count = [&](const PointCloud& clean) {
    std::array<size_t, 3> n{};  // dense, sparse, outliers
    for (const Eigen::Vector3f& p : clean.points)
      ++n[p.z() > 0.1f ? 2 : p.x() > 1.01f ? 1 : 0];
    return n;
  };
  CloudCleanupOptions options;
  CloudCleanupSummary summary;
  const auto kept = count(CleanCloud(cloud, options, {}, &summary));
  EXPECT_EQ(kept[0], dense) << summary.Report();
  EXPECT_GE(kept[1], sparse - 2) << summary.Report();
  EXPECT_EQ(kept[2], 0u) << summary.Report();
  // The global test alone takes the sparse strip for outliers.
  options.statistical_local_ratio = 0.0;
  const auto global = count(CleanCloud(cloud, options, {}, &summary));
  EXPECT_LT(global[1], sparse / 2) << summary.Report();
  EXPECT_EQ(global[2], 0u);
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

// RMS distance of the points from the unit sphere.
double RmsOffSphere(const PointCloud& cloud) {
  double sum = 0.0;
  for (const Eigen::Vector3f& p : cloud.points)
    sum += (p.norm() - 1.0) * (p.norm() - 1.0);
  return std::sqrt(sum / cloud.size());
}

// Noise of a quarter of the spacing on a unit sphere: jet smoothing over 24
// neighbours (6 coefficients) leaves less than half of it (0.40 measured),
// and keeps the sphere's radius: a plane fit would pull the points inward
// by the curvature, a quadric does not.
TEST(CloudCleanup, JetSmoothingAveragesNoiseAndKeepsCurvature) {
  const PointCloud noisy =
      SampleEllipsoid(8000, Eigen::Vector3d(1, 1, 1), 0.01);
  CloudCleanupOptions options;
  options.statistical_k = 0;
  options.smooth_k = 24;
  CloudCleanupSummary summary;
  const PointCloud smooth = CleanCloud(noisy, options, {}, &summary);
  ASSERT_EQ(smooth.size(), noisy.size());
  EXPECT_EQ(summary.smoothed_points, noisy.size());
  EXPECT_NEAR(RmsOffSphere(noisy), 0.01, 0.001);
  EXPECT_LT(RmsOffSphere(smooth), 0.005) << summary.Report();
  double mean_radius = 0.0;
  for (const Eigen::Vector3f& p : smooth.points) mean_radius += p.norm();
  EXPECT_NEAR(mean_radius / smooth.size(), 1.0, 5e-4);
  options.smooth_k = 4;  // fewer points than a quadric's coefficients
  EXPECT_THROW(CleanCloud(noisy, options, {}, &summary), OptionError);
}

// A tenth of the points 0.05 inside the unit sphere (the tail stereo leaves
// behind a silhouette): the plain fit follows them in by about their share
// of the offset, the robust refits leave the surface where the rest are.
TEST(CloudCleanup, RobustJetIsNotPulledInByATailOfInnerPoints) {
  PointCloud cloud = SampleEllipsoid(8000, Eigen::Vector3d(1, 1, 1), 0.005);
  for (size_t i = 0; i < cloud.size(); i += 10) cloud.points[i] *= 0.95f;
  auto mean_radius_of_surface_points = [&](const PointCloud& smooth) {
    double sum = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < smooth.size(); ++i)
      if (i % 10 != 0) sum += smooth.points[i].norm(), ++n;
    return sum / n;
  };
  CloudCleanupOptions options;
  options.statistical_k = 0;
  options.smooth_k = 48;
  CloudCleanupSummary summary;
  options.smooth_robust_rounds = 0;
  const double plain =
      mean_radius_of_surface_points(CleanCloud(cloud, options, {}, &summary));
  options.smooth_robust_rounds = 2;
  const double robust =
      mean_radius_of_surface_points(CleanCloud(cloud, options, {}, &summary));
  EXPECT_LT(plain, 1.0 - 0.003);  // about 0.995
  EXPECT_NEAR(robust, 1.0, 0.001);
  options.smooth_robust_rounds = -1;
  EXPECT_THROW(CleanCloud(cloud, options, {}, &summary), OptionError);
  options.smooth_robust_rounds = 2;
  options.smooth_spatial_sigma = -1.0;
  EXPECT_THROW(CleanCloud(cloud, options, {}, &summary), OptionError);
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
  EXPECT_NE(error.find("voxel"), std::string::npos);
  EXPECT_THROW(CleanCloud(with_nan, bad, {}, &summary), OptionError);
}

}  // namespace
}  // namespace ento3d
