#include "mesh/mesh_repair.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "mesh/mesh_simplify.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

TEST(MeshRepair, FillsHolesAndRemovesDustAndDuplicates) {
  TriangleMesh mesh = testing::IcoSphere(3);
  ASSERT_TRUE(AnalyzeTopology(mesh).IsWatertight());
  mesh.faces.erase(mesh.faces.begin() + 17);   // a hole
  mesh.faces.push_back(mesh.faces[40]);        // a duplicate face
  const int base = int(mesh.vertices.size());  // dust far away
  mesh.vertices.push_back({5, 5, 5});
  mesh.vertices.push_back({5.01f, 5, 5});
  mesh.vertices.push_back({5, 5.01f, 5});
  mesh.faces.emplace_back(base, base + 1, base + 2);
  const MeshTopology before = AnalyzeTopology(mesh);
  EXPECT_FALSE(before.IsWatertight());
  MeshRepairSummary summary;
  const TriangleMesh repaired = RepairMesh(mesh, MeshRepairOptions{}, &summary);
  const MeshTopology after = AnalyzeTopology(repaired);
  EXPECT_TRUE(after.IsWatertight()) << after.Report() << "\n"
                                    << summary.Report();
  EXPECT_EQ(after.components, 1u);
  EXPECT_EQ(summary.holes_filled, 1u);
  EXPECT_GE(summary.components_removed, 1u);
  EXPECT_TRUE(summary.closed);
  EXPECT_GT(SignedVolume(repaired), 0.0);
}

TEST(MeshRepair, LeavesLargeOpeningsOpen) {
  // An opening of about 2 pi / 0.077 = 80 edges, more than the default 60.
  TriangleMesh mesh = testing::IcoSphere(4);
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& f : mesh.faces)
    if (mesh.vertices[f[0]].z() < 0.0f) kept.push_back(f);
  mesh.faces = kept;
  MeshRepairSummary summary;
  const TriangleMesh repaired = RepairMesh(mesh, MeshRepairOptions{}, &summary);
  EXPECT_FALSE(summary.closed);
  EXPECT_EQ(summary.holes_left, 1u);
  EXPECT_GT(AnalyzeTopology(repaired).border_edges, 0u);
}

TEST(MeshRepair, DetectsAndRemovesSelfIntersections) {
  TriangleMesh a = testing::IcoSphere(2);
  TriangleMesh b = testing::IcoSphere(2);
  for (Eigen::Vector3f& v : b.vertices) v.x() += 1.0f;  // overlapping spheres
  a.Append(b);
  MeshRepairOptions options;
  options.remove_self_intersections = false;
  MeshRepairSummary summary;
  RepairMesh(a, options, &summary);
  EXPECT_GT(summary.self_intersections_found, 0u);
  EXPECT_EQ(summary.self_intersections_left, summary.self_intersections_found);
  options.remove_self_intersections = true;
  RepairMesh(a, options, &summary);
  EXPECT_GT(summary.self_intersections_found, 0u);
  EXPECT_EQ(summary.self_intersections_left, 0u) << summary.Report();
}

TEST(MeshSimplify, HitsTheFaceTargetAndStaysClosed) {
  const TriangleMesh mesh = testing::IcoSphere(5);  // 20480 faces
  MeshSimplifyOptions options;
  options.target_faces = 2000;
  MeshSimplifySummary summary;
  const TriangleMesh simple = SimplifyMesh(mesh, options, &summary);
  EXPECT_LE(simple.faces.size(), 2000u);
  EXPECT_GE(simple.faces.size(), 1900u) << summary.Report();
  const MeshTopology topology = AnalyzeTopology(simple);
  EXPECT_TRUE(topology.IsWatertight()) << topology.Report();
  EXPECT_NEAR(SignedVolume(simple), SignedVolume(mesh),
              0.02 * SignedVolume(mesh));
}

TEST(MeshSimplify, ErrorBoundLimitsCollapses) {
  const TriangleMesh mesh = testing::IcoSphere(4);
  MeshSimplifyOptions loose, tight;
  loose.max_error_mm = 0.05;
  tight.max_error_mm = 0.005;
  const TriangleMesh a = SimplifyMesh(mesh, loose, nullptr);
  const TriangleMesh b = SimplifyMesh(mesh, tight, nullptr);
  EXPECT_LT(a.faces.size(), b.faces.size());
  EXPECT_LT(b.faces.size(), mesh.faces.size());
  for (const Eigen::Vector3f& v : a.vertices)
    EXPECT_NEAR(v.norm(), 1.0f, 0.03f);
}

TEST(MeshRepair, BadInputGivesClearErrors) {
  EXPECT_THROW(RepairMesh(TriangleMesh{}, MeshRepairOptions{}, nullptr), Error);
  TriangleMesh bad = testing::IcoSphere(1);
  bad.faces.emplace_back(0, 1, 999);
  EXPECT_THROW(RepairMesh(bad, MeshRepairOptions{}, nullptr), Error);
  TriangleMesh nan = testing::IcoSphere(1);
  nan.vertices[2].x() = std::nanf("");
  EXPECT_THROW(RepairMesh(nan, MeshRepairOptions{}, nullptr), Error);
  // Three faces on one edge: not manifold, so no simplification.
  TriangleMesh fin = testing::BoxMesh({1, 1, 1});
  fin.vertices.push_back({0.5f, 0.5f, 3.0f});
  fin.faces.emplace_back(0, 1, 8);
  MeshSimplifyOptions options;
  options.target_faces = 4;
  EXPECT_THROW(SimplifyMesh(fin, options, nullptr), Error);
}

}  // namespace
}  // namespace ento3d
