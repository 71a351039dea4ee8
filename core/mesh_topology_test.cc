#include "core/mesh_topology.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/test_meshes.h"

namespace ento3d {
namespace {

TEST(AnalyzeTopology, ClosedCubeIsWatertightWithUnitVolume) {
  const MeshTopology t = AnalyzeTopology(testing::MakeCube(1.0));
  EXPECT_TRUE(t.IsWatertight());
  EXPECT_EQ(t.vertices, 8u);
  EXPECT_EQ(t.edges, 18u);
  EXPECT_EQ(t.border_edges, 0u);
  EXPECT_EQ(t.non_manifold_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_NEAR(testing::MakeCube(1.0).SurfaceArea(), 6.0, 1e-9);
  EXPECT_NEAR(SignedVolume(testing::MakeCube(1.0)), 1.0, 1e-9);
}

TEST(AnalyzeTopology, CubeWithAFaceRemovedHasABoundary) {
  TriangleMesh cube = testing::MakeCube(1.0);
  cube.faces.erase(cube.faces.begin(), cube.faces.begin() + 2);
  const MeshTopology t = AnalyzeTopology(cube);
  EXPECT_FALSE(t.IsWatertight());
  EXPECT_EQ(t.border_edges, 4u);
  EXPECT_EQ(t.components, 1u);
}

TEST(AnalyzeTopology, FlippedFaceIsInconsistent) {
  TriangleMesh cube = testing::MakeCube(1.0);
  std::swap(cube.faces[0][1], cube.faces[0][2]);
  const MeshTopology t = AnalyzeTopology(cube);
  EXPECT_FALSE(t.IsWatertight());
  EXPECT_EQ(t.border_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 3u);  // all three of its edges
}

TEST(AnalyzeTopology, ThreeFacesOnAnEdgeAreNonManifold) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  mesh.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshTopology t = AnalyzeTopology(mesh);
  EXPECT_EQ(t.non_manifold_edges, 1u);
  EXPECT_FALSE(t.IsWatertight());
}

TEST(AnalyzeTopology, TriangleSoupIsWeldedAndComponentsCounted) {
  const TriangleMesh cube = testing::MakeCube(1.0);
  TriangleMesh soup;
  for (const Eigen::Vector3i& f : cube.faces) {
    const int base = static_cast<int>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(cube.vertices[f[k]]);
    soup.faces.emplace_back(base, base + 1, base + 2);
  }
  EXPECT_FALSE(AnalyzeTopology(soup, false).IsWatertight());
  EXPECT_EQ(AnalyzeTopology(soup, false).components, 12u);
  EXPECT_TRUE(AnalyzeTopology(soup, true).IsWatertight());
  soup.Append(testing::MakeCube(1.0, {3, 0, 0}));
  const MeshTopology two = AnalyzeTopology(soup, true);
  EXPECT_EQ(two.components, 2u);
  EXPECT_NEAR(SignedVolume(soup), 2.0, 1e-6);
}

TEST(AnalyzeTopology, SphereVolumeAndOrientation) {
  TriangleMesh sphere = testing::MakeIcosphere(2.0, 4);
  const MeshTopology t = AnalyzeTopology(sphere);
  EXPECT_TRUE(t.IsWatertight());
  EXPECT_EQ(t.components, 1u);
  const double volume = 4.0 / 3.0 * M_PI * 8.0;
  const double signed_volume = SignedVolume(sphere);
  EXPECT_NEAR(signed_volume, volume, 0.01 * volume);
  EXPECT_LT(signed_volume, volume);  // inscribed polyhedron
  EXPECT_NEAR(sphere.SurfaceArea(), 4.0 * M_PI * 4.0, 0.01 * 4.0 * M_PI * 4.0);
  for (Eigen::Vector3i& f : sphere.faces) std::swap(f[1], f[2]);
  EXPECT_NEAR(SignedVolume(sphere), -signed_volume, 1e-9);
  EXPECT_GT(AnalyzeTopology(sphere).components, 0u);
}

}  // namespace
}  // namespace ento3d
