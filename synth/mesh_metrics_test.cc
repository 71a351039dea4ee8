#include "synth/mesh_metrics.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/error.h"
#include "core/test_meshes.h"

namespace ento3d {
namespace {

MeshMetricsOptions Options() {
  MeshMetricsOptions options;
  options.thresholds_mm = {0.05, 0.2};
  options.sampling.samples_per_mm2 = 20000;
  return options;
}

// Mean distance from the surface of a cube of side 1.2 to a concentric cube
// of side 1, by the midpoint rule on one side of the big cube (all six are
// alike): sqrt(0.1^2 + excess_u^2 + excess_v^2).
double ScaledCubeMeanDistance() {
  const int n = 1200;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double u = -0.6 + 1.2 * (i + 0.5) / n,
                   v = -0.6 + 1.2 * (j + 0.5) / n;
      const double eu = std::max(std::abs(u) - 0.5, 0.0);
      const double ev = std::max(std::abs(v) - 0.5, 0.0);
      sum += std::sqrt(0.01 + eu * eu + ev * ev);
    }
  }
  return sum / (static_cast<double>(n) * n);
}

TEST(EvaluateMesh, IdenticalMeshesHaveZeroDistance) {
  const TriangleMesh cube = testing::MakeCube(1.0);
  const MeshMetrics m = EvaluateMesh(cube, cube, Options());
  EXPECT_LT(m.hausdorff_mm, 1e-6);
  EXPECT_LT(m.chamfer_mm, 1e-6);
  EXPECT_NEAR(m.normal_consistency, 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(m.scores[0].fscore, 1.0);
}

TEST(EvaluateMesh, ChamferAndHausdorffOfAScaledCube) {
  const TriangleMesh truth = testing::MakeCube(1.0);
  const TriangleMesh estimate = testing::MakeCube(1.2);
  const MeshMetrics m = EvaluateMesh(estimate, truth, Options());
  const double expected_accuracy = ScaledCubeMeanDistance();
  EXPECT_NEAR(m.accuracy.mean, expected_accuracy, 1e-3);
  // Every point of the small cube is 0.1 from the big one.
  EXPECT_NEAR(m.completeness.mean, 0.1, 1e-6);
  EXPECT_NEAR(m.completeness.max, 0.1, 1e-6);
  EXPECT_NEAR(m.chamfer_mm, 0.5 * (expected_accuracy + 0.1), 1e-3);
  // Attained at the big cube's corners: 0.1 * sqrt(3), approached by samples.
  EXPECT_NEAR(m.hausdorff_mm, 0.1 * std::sqrt(3.0), 5e-3);
  EXPECT_LE(m.hausdorff_mm, 0.1 * std::sqrt(3.0) + 1e-6);
  EXPECT_DOUBLE_EQ(m.scores[0].precision, 0.0);
  EXPECT_DOUBLE_EQ(m.scores[1].completeness, 1.0);
  EXPECT_NEAR(m.estimate.area_mm2, 6 * 1.44, 1e-5);
  EXPECT_NEAR(m.estimate.signed_volume_mm3, 1.728, 1e-5);
}

TEST(EvaluateMesh, NormalConsistencyOfATiltedPlaneIsTheCosine) {
  const TriangleMesh truth = testing::MakeSquare(4.0);
  TriangleMesh tilted = testing::MakeSquare(1.0);
  const double angle = 0.3;
  const Eigen::Matrix3f r =
      Eigen::AngleAxisf(static_cast<float>(angle), Eigen::Vector3f::UnitX())
          .toRotationMatrix();
  for (Eigen::Vector3f& v : tilted.vertices) v = r * v;
  const MeshMetrics m = EvaluateMesh(tilted, truth, Options());
  EXPECT_NEAR(m.normal_consistency, std::cos(angle), 1e-5);
}

TEST(EvaluateMesh, RejectsEmptyMeshes) {
  EXPECT_THROW(EvaluateMesh(TriangleMesh{}, testing::MakeCube(), Options()),
               Error);
  MeshMetricsOptions bad = Options();
  bad.thresholds_mm = {0.0};
  EXPECT_THROW(EvaluateMesh(testing::MakeCube(), testing::MakeCube(), bad),
               OptionError);
}

}  // namespace
}  // namespace ento3d
