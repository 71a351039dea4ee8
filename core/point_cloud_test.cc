#include "core/point_cloud.h"

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(PointCloud, AppendKeepsSharedAttributesOnly) {
  PointCloud a, b;
  a.points = {{0, 0, 0}};
  a.colors = {{1, 2, 3}};
  b.points = {{1, 1, 1}, {2, 2, 2}};
  b.colors = {{4, 5, 6}, {7, 8, 9}};
  b.normals = {{0, 0, 1}, {0, 0, 1}};
  a.Append(b);
  EXPECT_EQ(a.size(), 3u);
  EXPECT_EQ(a.colors.size(), 3u);
  EXPECT_TRUE(a.normals.empty());  // a had none
  EXPECT_TRUE(a.IsConsistent());
  PointCloud empty;
  empty.Append(b);
  EXPECT_EQ(empty.normals.size(), 2u);
}

TEST(TriangleMesh, AppendOffsetsIndices) {
  TriangleMesh a;
  a.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  a.faces = {{0, 1, 2}};
  TriangleMesh b = a;
  a.Append(b);
  ASSERT_EQ(a.faces.size(), 2u);
  EXPECT_EQ(a.faces[1], Eigen::Vector3i(3, 4, 5));
  EXPECT_TRUE(a.IsConsistent());
  EXPECT_NEAR(a.SurfaceArea(), 1.0, 1e-12);
  a.faces.push_back({0, 1, 6});
  EXPECT_FALSE(a.IsConsistent());
}

}  // namespace
}  // namespace ento3d
