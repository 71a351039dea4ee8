#include "synth/mesh_topology.h"

#include <cmath>

#include <gtest/gtest.h>

#include "synth/metrics_test_util.h"

namespace ento3d {
namespace {

TEST(AnalyzeTopology, ClosedCubeIsWatertightWithUnitVolume) {
  const MeshTopology t = AnalyzeTopology(testing::MakeCube(1.0));
  EXPECT_TRUE(t.watertight);
  EXPECT_EQ(t.num_vertices, 8u);
  EXPECT_EQ(t.num_edges, 18u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_NEAR(t.area_mm2, 6.0, 1e-9);
  EXPECT_NEAR(t.signed_volume_mm3, 1.0, 1e-9);
}

TEST(AnalyzeTopology, CubeWithAFaceRemovedHasABoundary) {
  TriangleMesh cube = testing::MakeCube(1.0);
  cube.faces.erase(cube.faces.begin(), cube.faces.begin() + 2);
  const MeshTopology t = AnalyzeTopology(cube);
  EXPECT_FALSE(t.watertight);
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_EQ(t.components, 1u);
}

TEST(AnalyzeTopology, FlippedFaceIsInconsistent) {
  TriangleMesh cube = testing::MakeCube(1.0);
  std::swap(cube.faces[0][1], cube.faces[0][2]);
  const MeshTopology t = AnalyzeTopology(cube);
  EXPECT_FALSE(t.watertight);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 3u);  // all three of its edges
}

TEST(AnalyzeTopology, ThreeFacesOnAnEdgeAreNonManifold) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
  mesh.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  const MeshTopology t = AnalyzeTopology(mesh);
  EXPECT_EQ(t.nonmanifold_edges, 1u);
  EXPECT_FALSE(t.watertight);
}

TEST(AnalyzeTopology, TriangleSoupIsWeldedAndComponentsCounted) {
  const TriangleMesh cube = testing::MakeCube(1.0);
  TriangleMesh soup;
  for (const Eigen::Vector3i& f : cube.faces) {
    const int base = static_cast<int>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(cube.vertices[f[k]]);
    soup.faces.emplace_back(base, base + 1, base + 2);
  }
  EXPECT_FALSE(AnalyzeTopology(soup, false).watertight);
  EXPECT_EQ(AnalyzeTopology(soup, false).components, 12u);
  EXPECT_TRUE(AnalyzeTopology(soup, true).watertight);
  soup.Append(testing::MakeCube(1.0, {3, 0, 0}));
  const MeshTopology two = AnalyzeTopology(soup);
  EXPECT_EQ(two.components, 2u);
  EXPECT_NEAR(two.signed_volume_mm3, 2.0, 1e-6);
}

TEST(AnalyzeTopology, SphereVolumeAndOrientation) {
  TriangleMesh sphere = testing::MakeIcosphere(2.0, 4);
  const MeshTopology t = AnalyzeTopology(sphere);
  EXPECT_TRUE(t.watertight);
  EXPECT_EQ(t.components, 1u);
  const double volume = 4.0 / 3.0 * M_PI * 8.0;
  EXPECT_NEAR(t.signed_volume_mm3, volume, 0.01 * volume);
  EXPECT_LT(t.signed_volume_mm3, volume);  // inscribed polyhedron
  EXPECT_NEAR(t.area_mm2, 4.0 * M_PI * 4.0, 0.01 * 4.0 * M_PI * 4.0);
  for (Eigen::Vector3i& f : sphere.faces) std::swap(f[1], f[2]);
  EXPECT_NEAR(AnalyzeTopology(sphere).signed_volume_mm3, -t.signed_volume_mm3,
              1e-9);
}

}  // namespace
}  // namespace ento3d
