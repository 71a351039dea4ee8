#include "core/principal_axes.h"

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(PrincipalAxes, PointsOnATiltedPlaneGiveItsNormalFirst) {
  // A 5 x 3 grid on the plane z = 1 + 0.5 x, spread most along x.
  std::vector<Eigen::Vector3d> points;
  for (int i = -2; i <= 2; ++i)
    for (int j = -1; j <= 1; ++j)
      points.emplace_back(i, 0.5 * j, 1.0 + 0.5 * i);
  const PrincipalAxes pa = ComputePrincipalAxes(points);
  EXPECT_TRUE(pa.centroid.isApprox(Eigen::Vector3d(0, 0, 1), 1e-12));
  EXPECT_NEAR(pa.eigenvalues(0), 0.0, 1e-12);
  EXPECT_LT(pa.eigenvalues(1), pa.eigenvalues(2));
  const Eigen::Vector3d normal = Eigen::Vector3d(-0.5, 0, 1).normalized();
  EXPECT_NEAR(std::abs(pa.axes.col(0).dot(normal)), 1.0, 1e-12);
  // Along x (and z with it): 15 points, x = -2..2 three times each.
  const Eigen::Vector3d along = Eigen::Vector3d(1, 0, 0.5).normalized();
  EXPECT_NEAR(std::abs(pa.axes.col(2).dot(along)), 1.0, 1e-12);
  EXPECT_NEAR(pa.eigenvalues(2), 3 * (4 + 1 + 0 + 1 + 4) * 1.25, 1e-9);
}

}  // namespace
}  // namespace ento3d
