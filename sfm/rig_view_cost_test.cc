#include "sfm/rig_view_cost.h"

#include <gtest/gtest.h>

#include <ceres/autodiff_cost_function.h>

#include "core/rig_config_io.h"
#include "sfm/bundle_costs.h"
#include "sfm/synthetic_tracks.h"

namespace ento3d {
namespace {

// The cached-pose cost must give the residuals and Jacobians of the plain
// autodiff cost through the whole rig model, at several parameter values
// (so that the cache is recomputed) and for two views sharing no cache.
TEST(RigViewReprojectionCost, MatchesTheAutodiffCostOfTheRigModel) {
  const RigModel truth(testing::PerturbedRig(testing::SmallRig(), true));
  using Model = SimpleRadialModel;
  const std::vector<double> cam = {1500.0, 320.0, 240.0, 0.01};
  auto geometry = PackRigGeometry(truth.config().geometry);
  const Eigen::Vector2d observed(310.0, 205.0);
  double point[3] = {1.5, -2.0, 0.7};
  for (const RigView& view : {truth.views()[1], truth.views().back()}) {
    const RigViewPose pose(view.tilt_deg, view.pan_deg, 0.0);
    const RigViewReprojectionCost<Model> fast(&pose, observed, 1.0);
    ceres::AutoDiffCostFunction<RigReprojectionCost<Model>, 2,
                                kNumRigGeometryParams, Model::kNumParams, 3>
        slow(new RigReprojectionCost<Model>(observed, view.tilt_deg,
                                            view.pan_deg, 0.0, 1.0));
    for (int trial = 0; trial < 3; ++trial) {
      geometry[kRigPanAxisTiltX] += 0.1 * trial;
      geometry[kRigCameraOffsetY] -= 0.05 * trial;
      const double* params[3] = {geometry.data(), cam.data(), point};
      double r_fast[2], r_slow[2];
      std::vector<double> j_fast[3], j_slow[3];
      double* jf[3];
      double* js[3];
      const int sizes[3] = {kNumRigGeometryParams, Model::kNumParams, 3};
      for (int b = 0; b < 3; ++b) {
        j_fast[b].assign(2 * sizes[b], 0.0);
        j_slow[b].assign(2 * sizes[b], 0.0);
        jf[b] = j_fast[b].data();
        js[b] = j_slow[b].data();
      }
      ASSERT_TRUE(fast.Evaluate(params, r_fast, jf));
      ASSERT_TRUE(slow.Evaluate(params, r_slow, js));
      EXPECT_NEAR(r_fast[0], r_slow[0], 1e-9);
      EXPECT_NEAR(r_fast[1], r_slow[1], 1e-9);
      for (int b = 0; b < 3; ++b) {
        for (size_t k = 0; k < j_fast[b].size(); ++k)
          EXPECT_NEAR(j_fast[b][k], j_slow[b][k],
                      1e-7 * (1.0 + std::abs(j_slow[b][k])))
              << "block " << b << " entry " << k;
      }
      // Residuals alone, from the cache.
      double r_only[2];
      ASSERT_TRUE(fast.Evaluate(params, r_only, nullptr));
      EXPECT_EQ(r_only[0], r_fast[0]);
    }
  }
}

}  // namespace
}  // namespace ento3d
