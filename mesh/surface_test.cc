#include "mesh/surface.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "mesh/mesh_repair.h"
#include "mesh/mesh_topology.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

TEST(Surface, PoissonSphereMatchesAreaAndVolume) {
  const double r = 1.0;
  const PointCloud cloud = testing::SampleEllipsoid(20000, {r, r, r});
  SurfaceSummary summary;
  TriangleMesh mesh = ReconstructSurface(cloud, SurfaceOptions{}, &summary);
  mesh = RepairMesh(mesh, MeshRepairOptions{}, nullptr);
  const MeshTopology topology = AnalyzeTopology(mesh);
  ASSERT_TRUE(topology.IsWatertight()) << topology.Report();
  EXPECT_EQ(summary.faces_trimmed, 0u) << summary.Report();
  EXPECT_NEAR(mesh.SurfaceArea(), 4 * M_PI * r * r, 0.02 * 4 * M_PI);
  EXPECT_NEAR(SignedVolume(mesh), 4.0 / 3.0 * M_PI, 0.02 * 4.0 / 3.0 * M_PI);
  double worst = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices)
    worst = std::max(worst, std::abs(double(v.norm()) - r));
  EXPECT_LT(worst, 0.01 * r) << summary.Report();
}

TEST(Surface, PoissonTorusKeepsItsHole) {
  const double big = 2.0, small = 0.6;
  const PointCloud cloud = testing::SampleTorus(25000, big, small);
  TriangleMesh mesh = ReconstructSurface(cloud, SurfaceOptions{}, nullptr);
  mesh = RepairMesh(mesh, MeshRepairOptions{}, nullptr);
  const MeshTopology topology = AnalyzeTopology(mesh);
  ASSERT_TRUE(topology.IsWatertight()) << topology.Report();
  // Euler characteristic 0: genus one.
  EXPECT_EQ(
      long(topology.vertices) - long(topology.edges) + long(topology.faces), 0);
  const double area = 4 * M_PI * M_PI * big * small;
  const double volume = 2 * M_PI * M_PI * big * small * small;
  EXPECT_NEAR(mesh.SurfaceArea(), area, 0.02 * area);
  EXPECT_NEAR(SignedVolume(mesh), volume, 0.02 * volume);
}

TEST(Surface, TrimRemovesTheBubbleOverAGap) {
  // A hemisphere alone: Poisson closes it with a bubble far from the points;
  // trimming must leave it open.
  PointCloud full = testing::SampleEllipsoid(16000, {1, 1, 1});
  PointCloud half;
  for (size_t i = 0; i < full.size(); ++i) {
    if (full.points[i].z() < 0.0f) continue;
    half.points.push_back(full.points[i]);
    half.normals.push_back(full.normals[i]);
  }
  SurfaceSummary summary;
  const TriangleMesh mesh =
      ReconstructSurface(half, SurfaceOptions{}, &summary);
  EXPECT_GT(summary.faces_trimmed, 0u) << summary.Report();
  for (const Eigen::Vector3f& v : mesh.vertices) EXPECT_GT(v.z(), -0.1f);
  const double half_area = 2 * M_PI;
  EXPECT_NEAR(mesh.SurfaceArea(), half_area, 0.1 * half_area);
  EXPECT_GT(AnalyzeTopology(mesh).border_edges, 0u);
}

TEST(Surface, AdvancingFrontKeepsAThinTubeThin) {
  const double radius = 0.1, length = 2.0;
  const PointCloud cloud = testing::SampleCapsule(radius, length, 0.012);
  SurfaceOptions options;
  options.method = SurfaceMethod::kAdvancingFront;
  SurfaceSummary summary;
  const TriangleMesh mesh = ReconstructSurface(cloud, options, &summary);
  // Mean distance to the axis of the cylindrical part, and coverage: the
  // tube must be there along its whole length.
  double sum = 0.0;
  size_t count = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f c =
        (mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3;
    if (c.z() < 0.1f || c.z() > float(length) - 0.1f) continue;
    sum += std::hypot(c.x(), c.y());
    ++count;
  }
  ASSERT_GT(count, 100u);
  EXPECT_NEAR(sum / count, radius, 0.3 * radius) << summary.Report();
  const double tube_area =
      2 * M_PI * radius * length + 4 * M_PI * radius * radius;
  EXPECT_NEAR(mesh.SurfaceArea(), tube_area, 0.1 * tube_area);
  // Oriented outward (from the input normals).
  EXPECT_GT(SignedVolume(mesh), 0.0);
}

// The default (Poisson, trimmed) on a leg-like tube: thin tubes are where
// Poisson inflates; the mean radius must stay within 30% of the truth.
TEST(Surface, PoissonKeepsAThinTubeNearItsRadius) {
  const double radius = 0.1, length = 2.0;
  const PointCloud cloud = testing::SampleCapsule(radius, length, 0.012);
  SurfaceSummary summary;
  const TriangleMesh mesh =
      ReconstructSurface(cloud, SurfaceOptions{}, &summary);
  double sum = 0.0;
  size_t count = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    if (v.z() < 0.1f || v.z() > float(length) - 0.1f) continue;
    sum += std::hypot(v.x(), v.y());
    ++count;
  }
  ASSERT_GT(count, 50u) << summary.Report();
  EXPECT_NEAR(sum / count, radius, 0.3 * radius) << summary.Report();
}

TEST(Surface, BadInputGivesClearErrors) {
  PointCloud cloud = testing::SampleEllipsoid(500, {1, 1, 1});
  PointCloud no_normals = cloud;
  no_normals.normals.clear();
  try {
    ReconstructSurface(no_normals, SurfaceOptions{}, nullptr, "fused.ply");
    FAIL() << "no error without normals";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has no normals"), std::string::npos);
  }
  PointCloud three;
  three.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  three.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  EXPECT_THROW(ReconstructSurface(three, SurfaceOptions{}, nullptr), Error);
  PointCloud nan = cloud;
  nan.points[3].y() = std::nanf("");
  EXPECT_THROW(ReconstructSurface(nan, SurfaceOptions{}, nullptr), Error);
  EXPECT_THROW(ParseSurfaceMethod("marching-cubes"), OptionError);
  EXPECT_EQ(ParseSurfaceMethod("advancing-front"),
            SurfaceMethod::kAdvancingFront);
}

}  // namespace
}  // namespace ento3d
