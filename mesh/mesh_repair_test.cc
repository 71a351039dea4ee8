#include "mesh/mesh_repair.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "mesh/internal/mesh_close.h"
#include "mesh/mesh_measure.h"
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

// A unit sphere with the cap above z = 0.6 cut off: an opening of about 65
// edges, more than max_hole_edges fills.
TriangleMesh OpenSphere() {
  TriangleMesh mesh = testing::IcoSphere(4);
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& f : mesh.faces)
    if (mesh.vertices[f[0]].z() < 0.6f || mesh.vertices[f[1]].z() < 0.6f ||
        mesh.vertices[f[2]].z() < 0.6f)
      kept.push_back(f);
  mesh.faces = kept;
  RemoveUnusedVertices(&mesh);
  return mesh;
}

TEST(MeshRepair, ClosingFillsHolesUnderTheBoundOnly) {
  const TriangleMesh open = OpenSphere();
  MeshRepairOptions options;
  options.close_max_hole_fraction = 0.0;
  MeshRepairSummary summary;
  const TriangleMesh still_open = RepairMesh(open, options, &summary);
  EXPECT_FALSE(summary.closed);
  EXPECT_FALSE(MeasureMesh(still_open).has_volume);
  // The opening's border (radius 0.8) has a bounding box 2.26 mm across;
  // the mesh's diagonal is 3.25 mm: a bound of 0.4 of it leaves the
  // opening open, 0.8 fills it.
  options.close_max_hole_fraction = 0.4;
  const TriangleMesh bounded = RepairMesh(open, options, &summary);
  EXPECT_FALSE(summary.closed);
  EXPECT_EQ(summary.closing_holes_left, 1u);
  EXPECT_FALSE(MeasureMesh(bounded).has_volume);
  options.close_max_hole_fraction = 0.8;
  const TriangleMesh closed = RepairMesh(open, options, &summary);
  EXPECT_TRUE(summary.closed) << summary.Report();
  EXPECT_EQ(summary.closing_holes_filled, 1u);
  EXPECT_EQ(summary.membrane_faces, 0u);  // no normals: no membranes
  const MeshMeasurements m = MeasureMesh(closed);
  ASSERT_TRUE(m.has_volume) << m.volume_note;
  // The faired patch continues the sphere: within 2% of the sphere.
  const double sphere = 4.0 / 3.0 * M_PI;
  EXPECT_NEAR(m.volume_mm3, sphere, 0.02 * sphere);
  EXPECT_NEAR(m.area_mm2, 4.0 * M_PI, 0.02 * 4.0 * M_PI);
}

// Open components come back outward: a cap given inside out by the sign
// of the volume it bounds (whatever the normals say), a flat sheet by the
// given vertex normals (the cloud's, facing the cameras).
TEST(MeshRepair, OrientsOpenComponentsOutward) {
  TriangleMesh cap = OpenSphere();
  for (Eigen::Vector3i& f : cap.faces) std::swap(f[1], f[2]);
  cap.normals.clear();
  for (const Eigen::Vector3f& v : cap.vertices) cap.normals.push_back(-v);
  auto outward = [](const TriangleMesh& m) {
    double sum = 0.0;  // face normals along the position (unit sphere)
    for (const Eigen::Vector3i& f : m.faces) {
      const Eigen::Vector3f& a = m.vertices[f[0]];
      sum += (m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a).dot(a);
    }
    return sum > 0.0;
  };
  ASSERT_FALSE(outward(cap));
  EXPECT_TRUE(outward(RepairMesh(cap, MeshRepairOptions{}, nullptr)));

  // 80 border edges: more than max_hole_edges, so the sheet is not filled.
  constexpr int kN = 21;
  TriangleMesh sheet;
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i) sheet.vertices.emplace_back(i, j, 0.0f);
  for (int j = 0; j + 1 < kN; ++j) {
    for (int i = 0; i + 1 < kN; ++i) {
      const int a = j * kN + i;
      sheet.faces.emplace_back(a, a + 1, a + kN + 1);
      sheet.faces.emplace_back(a, a + kN + 1, a + kN);
    }
  }
  for (float z : {1.0f, -1.0f}) {
    sheet.normals.assign(sheet.vertices.size(), {0.0f, 0.0f, z});
    const TriangleMesh out = RepairMesh(sheet, MeshRepairOptions{}, nullptr);
    ASSERT_EQ(out.faces.size(), sheet.faces.size());
    const Eigen::Vector3i& f = out.faces[0];
    const Eigen::Vector3f n =
        (out.vertices[f[1]] - out.vertices[f[0]])
            .cross(out.vertices[f[2]] - out.vertices[f[0]]);
    EXPECT_GT(n.z() * z, 0.0f) << "normals along z = " << z;
  }
}

// An open tube (radius 1, length 6, 64 segments: its ends exceed
// max_hole_edges) given inside out and without normals: the rays against
// its faces meet its far wall, so it comes back outward.
TEST(MeshRepair, OrientsAnOpenTubeByRays) {
  constexpr int kSegments = 64, kRings = 30;
  TriangleMesh tube;
  for (int r = 0; r <= kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const double a = 2.0 * M_PI * s / kSegments;
      tube.vertices.emplace_back(std::cos(a), std::sin(a), 6.0 * r / kRings);
    }
  for (int r = 0; r < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const int a = r * kSegments + s;
      const int b = r * kSegments + (s + 1) % kSegments;
      tube.faces.emplace_back(a, a + kSegments, b);  // facing the axis
      tube.faces.emplace_back(b, a + kSegments, b + kSegments);
    }
  auto outward = [](const TriangleMesh& m) {
    double sum = 0.0;  // face normals along the radius
    for (const Eigen::Vector3i& f : m.faces) {
      const Eigen::Vector3f& a = m.vertices[f[0]];
      const Eigen::Vector3f n =
          (m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a);
      sum += n.dot(Eigen::Vector3f(a.x(), a.y(), 0.0f));
    }
    return sum;
  };
  ASSERT_LT(outward(tube), 0.0);
  MeshRepairOptions options;
  options.close_max_hole_fraction = 0.0;
  const TriangleMesh out = RepairMesh(tube, options, nullptr);
  ASSERT_EQ(out.faces.size(), tube.faces.size());
  EXPECT_GT(outward(out), 0.0);
}

// A sphere of radius 1 and a flat 2 x 2 sheet above it at z = 3, with
// vertex normals: the sphere's outward, the sheet's up, or alternating up
// and down (seen from both sides, like a wing).
TriangleMesh SphereAndSheet(bool two_sided) {
  TriangleMesh mesh = testing::IcoSphere(3);
  mesh.normals = mesh.vertices;
  constexpr int kN = 21;  // 80 border edges: more than max_hole_edges
  const int base = static_cast<int>(mesh.vertices.size());
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i) {
      mesh.vertices.emplace_back(-1.0f + 2.0f * i / (kN - 1),
                                 -1.0f + 2.0f * j / (kN - 1), 3.0f);
      const bool down = two_sided && (i + j) % 2 == 1;
      mesh.normals.emplace_back(0.0f, 0.0f, down ? -1.0f : 1.0f);
    }
  }
  for (int j = 0; j + 1 < kN; ++j) {
    for (int i = 0; i + 1 < kN; ++i) {
      const int a = base + j * kN + i;
      mesh.faces.emplace_back(a, a + 1, a + kN + 1);
      mesh.faces.emplace_back(a, a + kN + 1, a + kN);
    }
  }
  return mesh;
}

TEST(MeshRepair, MembraneSeenFromBothSidesIsClosedWithoutVolume) {
  const TriangleMesh sphere = testing::IcoSphere(3);
  const double sphere_area = sphere.SurfaceArea();
  const double sphere_volume = SignedVolume(sphere);
  MeshRepairOptions options;
  options.close_max_hole_fraction = 1.0;
  MeshRepairSummary summary;
  const TriangleMesh wing = RepairMesh(SphereAndSheet(true), options, &summary);
  EXPECT_TRUE(summary.closed) << summary.Report();
  EXPECT_EQ(summary.membrane_faces, 800u);
  EXPECT_NEAR(summary.membrane_area_mm2, 4.0, 1e-4);
  const MeshMeasurements m = MeasureMesh(wing);
  ASSERT_TRUE(m.has_volume) << m.volume_note;
  // Both sides of the membrane count as surface; it holds no volume. The
  // two corner triangles (all three vertices on the border) come off as
  // slivers with the small components: 4 x 0.005 mm^2.
  EXPECT_NEAR(m.area_mm2, sphere_area + 8.0 - 0.02, 1e-3);
  EXPECT_NEAR(m.volume_mm3, sphere_volume, 1e-6 * sphere_volume);

  // Seen from one side only, the sheet may be the top of an unseen volume:
  // it stays open (its opening, 2.8 mm across, exceeds the hole bound of
  // the default 0.3 of the diagonal), no volume.
  options.close_max_hole_fraction = MeshRepairOptions().close_max_hole_fraction;
  const TriangleMesh cap = RepairMesh(SphereAndSheet(false), options, &summary);
  EXPECT_FALSE(summary.closed) << summary.Report();
  EXPECT_EQ(summary.membrane_faces, 0u);
  EXPECT_FALSE(MeasureMesh(cap).has_volume);
}

// A leg's open half-tube whose vertices are seen from both sides (a leg
// partly folded by the surface reconstruction) is no membrane: doubling it
// inflated the legs. The flat sheet beside it, seen the same way, is one.
TEST(MeshRepair, HalfTubeSeenFromBothSidesIsNoMembrane) {
  TriangleMesh mesh = SphereAndSheet(true);
  constexpr int kSegments = 24, kRings = 40;
  const int base = static_cast<int>(mesh.vertices.size());
  // Half a cylinder of radius 0.5 along x at y = 4, open toward -z.
  for (int r = 0; r <= kRings; ++r) {
    for (int s = 0; s <= kSegments; ++s) {
      const double a = M_PI * s / kSegments;
      const Eigen::Vector3f radial(0.0f, std::cos(a), std::sin(a));
      mesh.vertices.push_back(Eigen::Vector3f(-2.0f + 4.0f * r / kRings, 4, 0) +
                              0.5f * radial);
      mesh.normals.push_back((r + s) % 2 == 0 ? radial : -radial);
    }
  }
  for (int r = 0; r < kRings; ++r) {
    for (int s = 0; s < kSegments; ++s) {
      const int a = base + r * (kSegments + 1) + s;
      const int b = a + kSegments + 1;
      mesh.faces.emplace_back(a, a + 1, b);
      mesh.faces.emplace_back(a + 1, b + 1, b);
    }
  }
  MeshRepairOptions options;
  options.close_max_hole_fraction = 1.0;
  MeshRepairSummary summary;
  RepairMesh(mesh, options, &summary);
  // The sheet's 800 faces only, not the tube's 1920.
  EXPECT_EQ(summary.membrane_faces, 800u) << summary.Report();
}

// A flat annulus (radii 1 to 4 at z = 0, seen from above) from whose inner
// rim a tube (radius 1) hangs down to z = -3, seen from outside: a leg
// under a plate. Oriented consistently with the annulus' top, the tube's
// faces point at its axis, as advancing front leaves a leg folded at its
// root. 96 segments: the openings exceed max_hole_edges. The closing turns
// the tube outward and leaves the plate as it is (without it the rays turn
// the whole piece over, plate included).
TEST(MeshRepair, FoldedTubeIsTurnedOutward) {
  constexpr int kSegments = 96, kTubeRings = 24, kPlateRings = 12;
  TriangleMesh mesh;
  // Ring 0 is the tube's open end, ring kTubeRings the rim, then the plate.
  for (int ring = 0; ring <= kTubeRings + kPlateRings; ++ring) {
    const bool tube = ring < kTubeRings;
    const double z = tube ? -3.0 * (kTubeRings - ring) / kTubeRings : 0.0;
    const double r = tube ? 1.0 : 1.0 + 3.0 * (ring - kTubeRings) / kPlateRings;
    for (int s = 0; s < kSegments; ++s) {
      const double a = 2.0 * M_PI * s / kSegments;
      mesh.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
      mesh.normals.push_back(tube ? Eigen::Vector3f(std::cos(a), std::sin(a), 0)
                                  : Eigen::Vector3f(0, 0, 1));
    }
  }
  for (int ring = 0; ring < kTubeRings + kPlateRings; ++ring) {
    for (int s = 0; s < kSegments; ++s) {
      const int a = ring * kSegments + s;
      const int b = ring * kSegments + (s + 1) % kSegments;
      mesh.faces.emplace_back(a, a + kSegments, b);  // the plate's up
      mesh.faces.emplace_back(b, a + kSegments, b + kSegments);
    }
  }
  struct Sides {
    double plate_up = 0, tube_out = 0;
  };
  auto sides = [](const TriangleMesh& m) {
    Sides out;
    for (const Eigen::Vector3i& f : m.faces) {
      const Eigen::Vector3f& a = m.vertices[f[0]];
      const Eigen::Vector3f n =
          (m.vertices[f[1]] - a).cross(m.vertices[f[2]] - a);
      const Eigen::Vector3f c =
          (a + m.vertices[f[1]] + m.vertices[f[2]]) / 3.0f;
      const double radius = std::hypot(c.x(), c.y());
      if (c.z() > -1e-4 && radius > 1.1) out.plate_up += n.z();
      if (c.z() < -0.2 && c.z() > -2.8 && radius > 0.9)
        out.tube_out += n.dot(Eigen::Vector3f(c.x(), c.y(), 0.0f));
    }
    return out;
  };
  ASSERT_GT(sides(mesh).plate_up, 0.0);
  ASSERT_LT(sides(mesh).tube_out, 0.0);
  MeshRepairSummary summary;
  const TriangleMesh out = RepairMesh(mesh, MeshRepairOptions{}, &summary);
  EXPECT_GT(summary.fold_faces, 0u) << summary.Report();
  EXPECT_GT(sides(out).plate_up, 0.0) << summary.Report();
  EXPECT_GT(sides(out).tube_out, 0.0) << summary.Report();
  EXPECT_TRUE(summary.manifold);
}

// A closed part turned inside out has no border to find it from (an
// antenna joined to the head through a fold, its tip closed by the hole
// filling): a sphere of radius 1 with its faces pointing at its centre, seen
// from outside, beside an open sheet (so the surface is not closed).
// A few faces of a wing whose rays meet some surface from behind are not
// "outside", yet they belong to the wing: a 2 x 2 sheet at z = 0 facing up,
// seen from both sides, over a small closed part turned inside out (so the
// rays of the sheet's middle meet its back). The island goes with the
// membrane around it instead of staying a few faces of one-sided surface.
TEST(MeshClose, SmallIslandInAMembraneStaysOnIt) {
  TriangleMesh mesh = testing::IcoSphere(2);
  for (Eigen::Vector3f& v : mesh.vertices)
    v = 0.2f * v + Eigen::Vector3f(0, 0, -0.5f);
  for (Eigen::Vector3i& f : mesh.faces) std::swap(f[1], f[2]);
  constexpr int kN = 21;
  const int base = static_cast<int>(mesh.vertices.size());
  std::set<internal::Point3> behind;
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i) {
      const float x = -1.0f + 2.0f * i / (kN - 1),
                  y = -1.0f + 2.0f * j / (kN - 1);
      mesh.vertices.emplace_back(x, y, 0.0f);
      if ((i + j) % 2 == 1) behind.insert(internal::Point3(x, y, 0.0));
    }
  }
  for (int j = 0; j + 1 < kN; ++j) {
    for (int i = 0; i + 1 < kN; ++i) {
      const int a = base + j * kN + i;
      mesh.faces.emplace_back(a, a + 1, a + kN + 1);
      mesh.faces.emplace_back(a, a + kN + 1, a + kN);
    }
  }
  internal::SurfaceMesh sm = internal::ToSurfaceMesh(mesh);
  internal::CloseStats stats;
  internal::CloseSurface(behind, /*max_hole_mm=*/0.0, &sm, &stats);
  // All 800 faces of the sheet, the island's included.
  EXPECT_EQ(stats.membrane_faces, 800u);
  EXPECT_EQ(stats.holes_left, 0u);
}

TEST(MeshClose, FoldWithoutABorderIsTurnedOutward) {
  const TriangleMesh sphere = testing::IcoSphere(3);
  TriangleMesh mesh = sphere;
  for (Eigen::Vector3i& f : mesh.faces) std::swap(f[1], f[2]);
  // The sheet: 2 x 2 in the plane x = 3, facing the sphere (-x), so that
  // the sphere's rays that meet it meet its front.
  constexpr int kN = 11;
  const int base = static_cast<int>(mesh.vertices.size());
  for (int j = 0; j < kN; ++j)
    for (int i = 0; i < kN; ++i)
      mesh.vertices.emplace_back(3.0f, -1.0f + 2.0f * j / (kN - 1),
                                 -1.0f + 2.0f * i / (kN - 1));
  for (int j = 0; j + 1 < kN; ++j) {
    for (int i = 0; i + 1 < kN; ++i) {
      const int a = base + j * kN + i;
      mesh.faces.emplace_back(a, a + 1, a + kN + 1);
      mesh.faces.emplace_back(a, a + kN + 1, a + kN);
    }
  }
  std::set<internal::Point3> behind;
  for (const Eigen::Vector3f& v : sphere.vertices)
    behind.insert(internal::Point3(v.x(), v.y(), v.z()));
  internal::SurfaceMesh sm = internal::ToSurfaceMesh(mesh);
  internal::CloseStats stats;
  internal::CloseSurface(behind, /*max_hole_mm=*/0.0, &sm, &stats);
  EXPECT_EQ(stats.fold_faces, sphere.faces.size());
  EXPECT_EQ(stats.membrane_faces, 0u);
  // The sphere's faces now point outward; the sheet is as it was.
  const TriangleMesh out = internal::FromSurfaceMesh(sm);
  ASSERT_EQ(out.faces.size(), mesh.faces.size());
  double sphere_volume = 0.0, sheet_x = 0.0;
  for (const Eigen::Vector3i& f : out.faces) {
    const Eigen::Vector3f &a = out.vertices[f[0]], &b = out.vertices[f[1]],
                          &c = out.vertices[f[2]];
    if (a.x() > 2.5f)
      sheet_x += (b - a).cross(c - a).x();
    else
      sphere_volume += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_NEAR(sphere_volume, SignedVolume(sphere), 1e-5);
  EXPECT_LT(sheet_x, 0.0);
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
