// The rig adjustment's reprojection cost, fast: every observation of a view
// shares the view's rig pose, so the pose and its Jacobian with respect to
// the rig's parameters are computed once per view and parameter value (a
// RigViewPose shared by the view's residual blocks) instead of once per
// observation, and chained onto the projection's small Jacobian. On the
// reference rig this made the adjustment several times faster than
// differentiating the whole rig model in every residual.
#pragma once

#include <array>
#include <mutex>

#include <ceres/cost_function.h>
#include <ceres/jet.h>

#include <Eigen/Core>

#include "core/camera_models.h"
#include "core/rig_model.h"

namespace ento3d {

// One view's rig pose at the last geometry it was asked for, with
// d(R, t)/d(geometry). Thread-safe: Ceres evaluates blocks in parallel.
class RigViewPose {
 public:
  RigViewPose(double tilt_deg, double pan_deg, double slice)
      : tilt_deg_(tilt_deg), pan_deg_(pan_deg), slice_(slice) {}

  // R (row-major, 9) then t (3), and their derivatives: 12 rows of
  // kNumRigGeometryParams columns, row-major.
  struct Value {
    std::array<double, 12> pose;
    std::array<double, 12 * kNumRigGeometryParams> jacobian;
  };
  void Get(const double* geometry, Value* out) const;

 private:
  double tilt_deg_, pan_deg_, slice_;
  mutable std::mutex mutex_;
  mutable bool valid_ = false;
  mutable std::array<double, kNumRigGeometryParams> geometry_{};
  mutable Value value_{};
};

// Residual blocks: geometry (kNumRigGeometryParams), camera parameters
// (Model::kNumParams), point (3).
template <typename Model>
class RigViewReprojectionCost : public ceres::CostFunction {
 public:
  RigViewReprojectionCost(const RigViewPose* view,
                          const Eigen::Vector2d& observed, double weight)
      : view_(view), observed_(observed), weight_(weight) {
    set_num_residuals(2);
    mutable_parameter_block_sizes()->push_back(kNumRigGeometryParams);
    mutable_parameter_block_sizes()->push_back(Model::kNumParams);
    mutable_parameter_block_sizes()->push_back(3);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool want = jacobians != nullptr;
    RigViewPose::Value pose;
    view_->Get(parameters[0], &pose);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> r(
        pose.pose.data());
    const Eigen::Map<const Eigen::Vector3d> t(pose.pose.data() + 9);
    const Eigen::Map<const Eigen::Vector3d> x(parameters[2]);
    const Eigen::Vector3d p = r * x + t;
    if (!(p.z() > 0)) return false;

    // The projection and its derivatives in the camera parameters and p.
    constexpr int kN = Model::kNumParams + 3;
    using Jet = ceres::Jet<double, kN>;
    std::array<Jet, Model::kNumParams> cam;
    for (int i = 0; i < Model::kNumParams; ++i)
      cam[i] = Jet(parameters[1][i], i);
    const Jet px(p.x(), Model::kNumParams), py(p.y(), Model::kNumParams + 1),
        pz(p.z(), Model::kNumParams + 2);
    Jet u, v;
    ImgFromCam<Model, Jet>(cam.data(), px / pz, py / pz, &u, &v);
    residuals[0] = weight_ * (u.a - observed_.x());
    residuals[1] = weight_ * (v.a - observed_.y());
    if (!want) return true;

    Eigen::Matrix<double, 2, 3> d_p;  // d residual / d p
    for (int k = 0; k < 3; ++k) {
      d_p(0, k) = weight_ * u.v[Model::kNumParams + k];
      d_p(1, k) = weight_ * v.v[Model::kNumParams + k];
    }
    if (jacobians[0] != nullptr) {
      // d p / d g = dR/dg * x + dt/dg.
      const Eigen::Map<const Eigen::Matrix<double, 12, kNumRigGeometryParams,
                                           Eigen::RowMajor>>
          d_pose(pose.jacobian.data());
      Eigen::Matrix<double, 3, kNumRigGeometryParams> d_pg;
      for (int row = 0; row < 3; ++row) {
        d_pg.row(row) = d_pose.row(9 + row) + d_pose.row(3 * row) * x.x() +
                        d_pose.row(3 * row + 1) * x.y() +
                        d_pose.row(3 * row + 2) * x.z();
      }
      Eigen::Map<
          Eigen::Matrix<double, 2, kNumRigGeometryParams, Eigen::RowMajor>>
          d_geometry(jacobians[0]);
      d_geometry = d_p * d_pg;
    }
    if (jacobians[1] != nullptr) {
      for (int i = 0; i < Model::kNumParams; ++i) {
        jacobians[1][i] = weight_ * u.v[i];
        jacobians[1][Model::kNumParams + i] = weight_ * v.v[i];
      }
    }
    if (jacobians[2] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> d_point(
          jacobians[2]);
      d_point = d_p * r;
    }
    return true;
  }

 private:
  const RigViewPose* view_;
  Eigen::Vector2d observed_;
  double weight_;
};

}  // namespace ento3d
