#include "synth/mesh_distance.h"

#include <random>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/test_meshes.h"
#include "synth/point_kd_tree.h"

namespace ento3d {
namespace {

using Eigen::Vector3d;

const Vector3d kA(0, 0, 0), kB(2, 0, 0), kC(0, 2, 0);

TEST(ClosestPointOnTriangle, InsideTheFaceProjectsOntoThePlane) {
  const Vector3d q = ClosestPointOnTriangle({0.5, 0.5, 3.0}, kA, kB, kC);
  EXPECT_NEAR((q - Vector3d(0.5, 0.5, 0)).norm(), 0.0, 1e-12);
}

TEST(ClosestPointOnTriangle, EdgeRegionsProjectOntoTheEdge) {
  // Below edge AB (y < 0): the foot on AB.
  EXPECT_NEAR(
      (ClosestPointOnTriangle({1.0, -1.0, 1.0}, kA, kB, kC) - Vector3d(1, 0, 0))
          .norm(),
      0.0, 1e-12);
  // Beyond the hypotenuse BC (x + y > 2): the foot on BC.
  EXPECT_NEAR(
      (ClosestPointOnTriangle({2.0, 2.0, 0.0}, kA, kB, kC) - Vector3d(1, 1, 0))
          .norm(),
      0.0, 1e-12);
  // Left of AC.
  EXPECT_NEAR((ClosestPointOnTriangle({-3.0, 1.5, -1.0}, kA, kB, kC) -
               Vector3d(0, 1.5, 0))
                  .norm(),
              0.0, 1e-12);
}

TEST(ClosestPointOnTriangle, VertexRegionsReturnTheVertex) {
  EXPECT_EQ(ClosestPointOnTriangle({-1, -1, 5}, kA, kB, kC), kA);
  EXPECT_EQ(ClosestPointOnTriangle({5, -0.5, 0}, kA, kB, kC), kB);
  EXPECT_EQ(ClosestPointOnTriangle({-0.5, 4, 1}, kA, kB, kC), kC);
}

TEST(ClosestPointOnTriangle, DegenerateTriangleIsASegment) {
  const Vector3d q =
      ClosestPointOnTriangle({1, 1, 0}, {0, 0, 0}, {2, 0, 0}, {1, 0, 0});
  EXPECT_NEAR((q - Vector3d(1, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(TriangleBvh, DistancesToAUnitCube) {
  const TriangleBvh bvh(testing::MakeCube(1.0));
  // Outside a face, an edge and a vertex; inside (to the nearest face).
  EXPECT_NEAR(bvh.Closest({1.5, 0.1, -0.2}).distance, 1.0, 1e-6);
  EXPECT_NEAR(bvh.Closest({1.5, 1.5, 0.0}).distance, std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(bvh.Closest({1.5, 1.5, 1.5}).distance, std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(bvh.Closest({0.1, 0.0, 0.0}).distance, 0.4, 1e-6);
  EXPECT_NEAR(bvh.Closest({0.0, 0.0, 0.0}).distance, 0.5, 1e-6);
}

TEST(TriangleBvh, ReturnsTheFaceAndItsLabel) {
  TriangleMesh mesh = testing::MakeCube(1.0, {0, 0, 0}, 1);
  mesh.Append(testing::MakeCube(1.0, {5, 0, 0}, 2));
  const TriangleBvh bvh(mesh);
  const MeshHit hit = bvh.Closest({6.0, 0.1, 0.1});
  ASSERT_GE(hit.face, 0);
  EXPECT_EQ(mesh.face_labels[hit.face], 2);
  EXPECT_NEAR(hit.distance, 0.5, 1e-6);
  EXPECT_NEAR((hit.closest_point - Vector3d(5.5, 0.1, 0.1)).norm(), 0, 1e-6);
}

TEST(TriangleBvh, MatchesBruteForceOnATriangleSoup) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  TriangleMesh soup;
  for (int f = 0; f < 3000; ++f) {
    const Eigen::Vector3f p(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      soup.vertices.push_back(p +
                              0.1f * Eigen::Vector3f(u(rng), u(rng), u(rng)));
    }
    soup.faces.emplace_back(3 * f, 3 * f + 1, 3 * f + 2);
  }
  const TriangleBvh bvh(soup);
  std::vector<Eigen::Vector3f> queries;
  for (int i = 0; i < 300; ++i) queries.emplace_back(u(rng), u(rng), u(rng));
  std::vector<float> distances;
  std::vector<int32_t> faces;
  ClosestDistances(bvh, queries, &distances, &faces);
  for (size_t i = 0; i < queries.size(); ++i) {
    const Vector3d q = queries[i].cast<double>();
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3i& f : soup.faces) {
      const Vector3d c =
          ClosestPointOnTriangle(q, soup.vertices[f[0]].cast<double>(),
                                 soup.vertices[f[1]].cast<double>(),
                                 soup.vertices[f[2]].cast<double>());
      best = std::min(best, (c - q).norm());
    }
    ASSERT_NEAR(distances[i], best, 1e-5) << "query " << i;
    ASSERT_NEAR(bvh.Closest(q, 17).distance, best, 1e-9) << "hinted " << i;
  }
}

TEST(TriangleBvh, RejectsEmptyOrBrokenMeshes) {
  EXPECT_THROW(TriangleBvh(TriangleMesh{}), Error);
  TriangleMesh broken = testing::MakeCube();
  broken.faces[3][1] = 99;
  EXPECT_THROW(TriangleBvh{broken}, Error);
}

TEST(PointKdTree, MatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5.0f, 5.0f);
  std::vector<Eigen::Vector3f> points(5000);
  for (auto& p : points) p = {u(rng), u(rng), u(rng)};
  points[10] = Eigen::Vector3f::Constant(std::nanf(""));  // left out
  const PointKdTree tree(points);
  EXPECT_EQ(tree.size(), 4999u);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3f q(u(rng), u(rng), u(rng));
    float best = std::numeric_limits<float>::infinity();
    int64_t best_index = -1;
    for (size_t k = 0; k < points.size(); ++k) {
      const float d = (points[k] - q).norm();
      if (d < best) best = d, best_index = static_cast<int64_t>(k);
    }
    const NearestPoint nearest = tree.Nearest(q);
    ASSERT_EQ(nearest.index, best_index);
    ASSERT_NEAR(nearest.distance, best, 1e-6);
  }
}

TEST(PointKdTree, EmptyTreeFindsNothing) {
  const PointKdTree tree({});
  EXPECT_EQ(tree.Nearest({0, 0, 0}).index, -1);
  std::vector<float> d;
  NearestDistances(tree, {{1, 2, 3}}, &d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(std::isinf(d[0]));
}

}  // namespace
}  // namespace ento3d
