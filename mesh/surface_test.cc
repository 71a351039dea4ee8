#include "mesh/surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "mesh/mesh_repair.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

SurfaceOptions Poisson() {
  SurfaceOptions options;
  options.method = SurfaceMethod::kPoisson;
  return options;
}

TEST(Surface, PoissonSphereMatchesAreaAndVolume) {
  const double r = 1.0;
  const PointCloud cloud = testing::SampleEllipsoid(20000, {r, r, r});
  SurfaceSummary summary;
  TriangleMesh mesh = ReconstructSurface(cloud, Poisson(), &summary);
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

TEST(Surface, PoissonGivesTheSameMeshTwice) {
  // CGAL's mesher draws its initial points at random; a rerun of a specimen
  // must not change its mesh or its measurements.
  const PointCloud cloud = testing::SampleEllipsoid(4000, {1.0, 0.6, 0.4});
  const TriangleMesh first = ReconstructSurface(cloud, Poisson(), nullptr);
  const TriangleMesh second = ReconstructSurface(cloud, Poisson(), nullptr);
  ASSERT_EQ(first.vertices.size(), second.vertices.size());
  ASSERT_EQ(first.faces.size(), second.faces.size());
  // The same mesh up to the solver's rounding (its sums may run in another
  // order under load), which moves a vertex within the mesher's bisection
  // tolerance (spacing / 4000, 6e-6 here): at most 1e-4 of the radius.
  for (size_t i = 0; i < first.vertices.size(); ++i)
    ASSERT_LT((first.vertices[i] - second.vertices[i]).norm(), 1e-4f)
        << "vertex " << i;
}

TEST(Surface, PoissonTorusKeepsItsHole) {
  const double big = 2.0, small = 0.6;
  const PointCloud cloud = testing::SampleTorus(25000, big, small);
  TriangleMesh mesh = ReconstructSurface(cloud, Poisson(), nullptr);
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
  const TriangleMesh mesh = ReconstructSurface(half, Poisson(), &summary);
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

// `count` blocks of 16 to 271 bytes, half of them freed in a shuffled
// order: later allocations of those sizes come out of the free lists in
// an order unrelated to their addresses.
std::vector<std::unique_ptr<char[]>> ScatterHeap(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::unique_ptr<char[]>> kept;
  for (int i = 0; i < count; ++i) kept.emplace_back(new char[16 + rng() % 256]);
  std::vector<size_t> order(kept.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i = 0; i < order.size() / 2; ++i) kept[order[i]].reset();
  return kept;
}

// Many candidate facets have exactly the same Delaunay radius (those of
// one cell), and CGAL breaks ties by heap addresses: the surface changed
// with what the process had allocated before (a resumed `ento3d run` gave
// another mesh; CI, stop 27). The same cloud, meshed with the heap in
// different states, must give the same faces (without the fix they
// differed by some 20 of 18,700).
TEST(Surface, AdvancingFrontDoesNotDependOnTheHeap) {
  const PointCloud cloud =
      testing::SampleEllipsoid(10000, Eigen::Vector3d(1.0, 0.6, 0.4), 0.01);
  SurfaceOptions options;
  options.method = SurfaceMethod::kAdvancingFront;
  auto faces = [&]() {
    const TriangleMesh mesh = ReconstructSurface(cloud, options, nullptr);
    std::vector<std::array<int, 3>> sorted;
    for (const Eigen::Vector3i& f : mesh.faces) {
      std::array<int, 3> key = {f[0], f[1], f[2]};
      std::sort(key.begin(), key.end());
      sorted.push_back(key);
    }
    std::sort(sorted.begin(), sorted.end());
    return sorted;
  };
  const auto before = ScatterHeap(30000, 1);
  const auto first = faces();
  ASSERT_GT(first.size(), size_t(18000));
  // Another scatter, on this thread and on one that has ended (whose
  // allocator arena a later thread may take over).
  const auto between = ScatterHeap(30000, 2);
  std::vector<std::unique_ptr<char[]>> elsewhere;
  std::thread([&] { elsewhere = ScatterHeap(30000, 3); }).join();
  const auto second = faces();
  EXPECT_TRUE(first == second)
      << first.size() << " and " << second.size() << " faces";
}

// A sphere and 200 islands of a few points each around it (noise that
// survived the clean-up): seeding stops after the islands that come first
// in CGAL's order, the sphere stays whole, and with the rule off every
// island becomes a piece of its own.
TEST(Surface, AdvancingFrontStopsSeedingAfterRunsOfIslands) {
  PointCloud cloud = testing::SampleEllipsoid(4000, Eigen::Vector3d(1, 1, 1));
  std::mt19937 rng(3);
  std::normal_distribution<float> jitter(0.0f, 0.004f);
  std::uniform_real_distribution<float> angle(0.0f, 2.0f * float(M_PI));
  for (int i = 0; i < 200; ++i) {
    const float a = angle(rng), b = angle(rng);
    const Eigen::Vector3f centre =
        2.0f * Eigen::Vector3f(std::cos(a) * std::cos(b),
                               std::sin(a) * std::cos(b), std::sin(b));
    for (int j = 0; j < 4; ++j) {
      cloud.points.push_back(
          centre + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
      cloud.normals.push_back(centre.normalized());
    }
  }
  SurfaceOptions options;
  options.method = SurfaceMethod::kAdvancingFront;
  options.af_stop_after_small_components = 0;
  SurfaceSummary all_summary, stopped_summary;
  const TriangleMesh all = ReconstructSurface(cloud, options, &all_summary);
  options.af_stop_after_small_components = 10;
  const TriangleMesh stopped =
      ReconstructSurface(cloud, options, &stopped_summary);
  const size_t all_pieces = AnalyzeTopology(all).components;
  const size_t stopped_pieces = AnalyzeTopology(stopped).components;
  EXPECT_GT(all_pieces, 100u) << all_summary.Report();
  EXPECT_LT(stopped_pieces, all_pieces / 2)
      << stopped_pieces << " of " << all_pieces << "; "
      << stopped_summary.Report();
  // The sphere: its area whether or not the islands were seeded.
  auto sphere_area = [](const TriangleMesh& mesh) {
    double area = 0.0;
    for (const Eigen::Vector3i& f : mesh.faces) {
      const Eigen::Vector3f& a = mesh.vertices[f[0]];
      if (a.norm() > 1.5f) continue;
      area +=
          0.5 * (mesh.vertices[f[1]] - a).cross(mesh.vertices[f[2]] - a).norm();
    }
    return area;
  };
  EXPECT_NEAR(sphere_area(stopped), 4 * M_PI, 0.05 * 4 * M_PI);
  EXPECT_NEAR(sphere_area(stopped), sphere_area(all), 1e-6);
}

// The default (Poisson, trimmed) on a leg-like tube: thin tubes are where
// Poisson inflates; the mean radius must stay within 30% of the truth.
TEST(Surface, PoissonKeepsAThinTubeNearItsRadius) {
  const double radius = 0.1, length = 2.0;
  const PointCloud cloud = testing::SampleCapsule(radius, length, 0.012);
  SurfaceSummary summary;
  const TriangleMesh mesh = ReconstructSurface(cloud, Poisson(), &summary);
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

// A body with a thin leg: the hybrid keeps the body's Poisson surface and
// re-meshes by advancing front where points are off it. A small
// unexplained factor forces that path here (this clean leg is one Poisson
// keeps by itself); the leg must then be covered along its length, thin,
// and the body still there.
TEST(Surface, HybridMeshesTheLegByAdvancingFront) {
  const double radius = 0.05, length = 1.5, body = 1.0;
  PointCloud cloud;
  const PointCloud sphere = testing::SampleEllipsoid(8000, {body, body, body});
  for (size_t i = 0; i < sphere.size(); ++i) {
    if (std::hypot(sphere.points[i].x(), sphere.points[i].y()) < radius &&
        sphere.points[i].z() > 0)
      continue;  // under the leg
    cloud.points.push_back(sphere.points[i]);
    cloud.normals.push_back(sphere.normals[i]);
  }
  const PointCloud leg = testing::SampleCapsule(radius, length, 0.015);
  std::vector<Eigen::Vector3f> leg_surface;
  for (size_t i = 0; i < leg.size(); ++i) {
    Eigen::Vector3f p = leg.points[i];
    p.z() += 0.9f;  // from inside the body to 1.4 mm above it
    if (p.norm() < body) continue;
    cloud.points.push_back(p);
    cloud.normals.push_back(leg.normals[i]);
    if (p.z() > 1.2f && p.z() < 2.3f && i % 4 == 0) leg_surface.push_back(p);
  }
  SurfaceOptions options;
  options.method = SurfaceMethod::kHybrid;
  options.hybrid_unexplained_factor = 0.5;
  options.hybrid_region_factor = 3.0;
  SurfaceSummary summary;
  const TriangleMesh mesh = ReconstructSurface(cloud, options, &summary);
  EXPECT_EQ(summary.method, "hybrid");
  EXPECT_GT(summary.front_faces, 0u) << summary.Report();
  size_t covered = 0;
  for (const Eigen::Vector3f& p : leg_surface) {
    float best = 1e9f;
    for (const Eigen::Vector3f& v : mesh.vertices)
      if (std::abs(v.z() - p.z()) < 0.05f)
        best = std::min(best, (v - p).norm());
    if (best < 0.02f) ++covered;
  }
  EXPECT_GT(covered, leg_surface.size() * 9 / 10) << summary.Report();
  double sum = 0.0;
  size_t count = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    if (v.z() < 1.3f || v.z() > 2.2f) continue;
    sum += std::hypot(v.x(), v.y());
    ++count;
  }
  ASSERT_GT(count, 50u) << summary.Report();
  EXPECT_NEAR(sum / count, radius, 0.3 * radius) << summary.Report();
  size_t body_vertices = 0;
  for (const Eigen::Vector3f& v : mesh.vertices)
    if (v.z() < -0.5f && std::abs(v.norm() - body) < 0.02f) ++body_vertices;
  EXPECT_GT(body_vertices, 20u) << summary.Report();
}

TEST(Surface, BadInputGivesClearErrors) {
  PointCloud cloud = testing::SampleEllipsoid(500, {1, 1, 1});
  PointCloud no_normals = cloud;
  no_normals.normals.clear();
  try {
    ReconstructSurface(no_normals, Poisson(), nullptr, "fused.ply");
    FAIL() << "no error without normals";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has no normals"), std::string::npos);
  }
  PointCloud three;
  three.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  three.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  EXPECT_THROW(ReconstructSurface(three, Poisson(), nullptr), Error);
  PointCloud nan = cloud;
  nan.points[3].y() = std::nanf("");
  EXPECT_THROW(ReconstructSurface(nan, Poisson(), nullptr), Error);
  EXPECT_THROW(ParseSurfaceMethod("marching-cubes"), OptionError);
  EXPECT_EQ(ParseSurfaceMethod("advancing-front"),
            SurfaceMethod::kAdvancingFront);
  EXPECT_EQ(ParseSurfaceMethod("hybrid"), SurfaceMethod::kHybrid);
  PointCloud hybrid_no_normals = no_normals;
  SurfaceOptions hybrid;
  hybrid.method = SurfaceMethod::kHybrid;
  EXPECT_THROW(ReconstructSurface(hybrid_no_normals, hybrid, nullptr), Error);
}

}  // namespace
}  // namespace ento3d
