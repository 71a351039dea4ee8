#include "mesh/mesh_smoothing.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

// An icosphere of 5120 faces with radial noise of 2 % of the radius: the
// noise adds area (about 5 % measured) that the smoothing takes away,
// while the volume stays that of the sphere.
TEST(MeshSmoothing, RemovesRoughnessAndKeepsTheVolume) {
  TriangleMesh sphere = testing::IcoSphere(4);
  const double true_area = sphere.SurfaceArea();
  const double true_volume = SignedVolume(sphere);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.02f);
  for (Eigen::Vector3f& v : sphere.vertices) v *= 1.0f + noise(rng);
  const double noisy_area = sphere.SurfaceArea();
  ASSERT_GT(noisy_area, 1.03 * true_area);
  MeshSmoothingSummary summary;
  SmoothMesh(MeshSmoothingOptions(), &sphere, &summary);
  EXPECT_EQ(summary.vertices, sphere.vertices.size());
  EXPECT_NEAR(summary.area_before_mm2, noisy_area, 1e-6 * noisy_area);
  EXPECT_NEAR(sphere.SurfaceArea() / true_area, 1.0, 0.01) << summary.Report();
  EXPECT_NEAR(SignedVolume(sphere) / true_volume, 1.0, 0.01);
}

// A square sheet and its reversed copy on vertices of their own at the same
// positions (a two-sided wing as the closing leaves it): both sides move
// alike and stay on each other, bit for bit.
TEST(MeshSmoothing, TwoSidedSheetStaysOnItself) {
  TriangleMesh sheet;
  const int n = 12;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> bump(-0.05f, 0.05f);
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x)
      sheet.vertices.emplace_back(x / float(n), y / float(n), bump(rng));
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const int a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      sheet.faces.emplace_back(a, b, d);
      sheet.faces.emplace_back(a, d, c);
    }
  TriangleMesh two_sided = sheet;
  const int offset = static_cast<int>(sheet.vertices.size());
  for (const Eigen::Vector3f& v : sheet.vertices)
    two_sided.vertices.push_back(v);
  for (const Eigen::Vector3i& f : sheet.faces)
    two_sided.faces.emplace_back(f[0] + offset, f[2] + offset, f[1] + offset);
  const size_t welded_edges =
      AnalyzeTopology(two_sided, true).non_manifold_edges;
  MeshSmoothingSummary summary;
  SmoothMesh(MeshSmoothingOptions(), &two_sided, &summary);
  EXPECT_EQ(summary.vertices, sheet.vertices.size());
  double bumpiness = 0.0;
  for (int i = 0; i < offset; ++i) {
    ASSERT_EQ(two_sided.vertices[i], two_sided.vertices[i + offset]) << i;
    bumpiness =
        std::max<double>(bumpiness, std::abs(two_sided.vertices[i].z()));
  }
  EXPECT_LT(bumpiness, 0.05);
  EXPECT_EQ(AnalyzeTopology(two_sided, true).non_manifold_edges, welded_edges);
}

TEST(MeshSmoothing, BadOptionsAreRefused) {
  TriangleMesh sphere = testing::IcoSphere(1);
  MeshSmoothingSummary summary;
  MeshSmoothingOptions options;
  options.iterations = -1;
  EXPECT_THROW(SmoothMesh(options, &sphere, &summary), OptionError);
  options = MeshSmoothingOptions();
  options.lambda = 1.5;
  EXPECT_THROW(SmoothMesh(options, &sphere, &summary), OptionError);
  options = MeshSmoothingOptions();
  options.mu = -0.4;  // |mu| < lambda: shrinks like plain Laplacian
  EXPECT_THROW(SmoothMesh(options, &sphere, &summary), OptionError);
  options = MeshSmoothingOptions();
  options.iterations = 0;
  const TriangleMesh before = sphere;
  SmoothMesh(options, &sphere, &summary);
  EXPECT_EQ(sphere.vertices, before.vertices);
}

}  // namespace
}  // namespace ento3d
