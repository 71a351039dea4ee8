// Ceres cost functors of the adjustments: reprojection error through the
// rig model or through a free pose, and priors that hold a pose near the
// rig's prediction. Templated on the camera model (core/camera_models.h).
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/rotation.h>

#include <Eigen/Core>

#include "core/camera_models.h"
#include "core/rig_model.h"

namespace ento3d {

// Projects a point in camera coordinates and writes the weighted residual.
template <typename Model, typename T>
bool ProjectionResidual(const T* camera_params,
                        const Eigen::Matrix<T, 3, 1>& point_in_cam,
                        const Eigen::Vector2d& observed, double weight,
                        T* residual) {
  if (point_in_cam.z() <= T(0)) return false;
  T x, y;
  ImgFromCam<Model, T>(camera_params, point_in_cam.x() / point_in_cam.z(),
                       point_in_cam.y() / point_in_cam.z(), &x, &y);
  residual[0] = T(weight) * (x - T(observed.x()));
  residual[1] = T(weight) * (y - T(observed.y()));
  return true;
}

// Reprojection error of an observation whose pose is the rig model's pose
// for (tilt, pan, slice), optionally followed by a small per-view correction
// (angle-axis rotation and translation, applied in camera coordinates).
template <typename Model>
struct RigReprojectionCost {
  RigReprojectionCost(const Eigen::Vector2d& observed, double tilt_deg,
                      double pan_deg, double slice, double weight)
      : observed(observed),
        tilt_deg(tilt_deg),
        pan_deg(pan_deg),
        slice(slice),
        weight(weight) {}

  template <typename T>
  Eigen::Matrix<T, 3, 1> PointInCam(const T* geometry, const T* point) const {
    Eigen::Matrix<T, 3, 3> rotation;
    Eigen::Matrix<T, 3, 1> translation;
    RigCamFromWorld<T>(geometry, T(tilt_deg), T(pan_deg), T(slice), &rotation,
                       &translation);
    return rotation * Eigen::Matrix<T, 3, 1>(point[0], point[1], point[2]) +
           translation;
  }

  template <typename T>
  bool operator()(const T* geometry, const T* camera_params, const T* point,
                  T* residual) const {
    return ProjectionResidual<Model, T>(
        camera_params, PointInCam(geometry, point), observed, weight, residual);
  }

  template <typename T>
  bool operator()(const T* geometry, const T* camera_params, const T* point,
                  const T* correction, T* residual) const {
    const Eigen::Matrix<T, 3, 1> in_rig = PointInCam(geometry, point);
    Eigen::Matrix<T, 3, 1> in_cam;
    ceres::AngleAxisRotatePoint(correction, in_rig.data(), in_cam.data());
    in_cam +=
        Eigen::Matrix<T, 3, 1>(correction[3], correction[4], correction[5]);
    return ProjectionResidual<Model, T>(camera_params, in_cam, observed, weight,
                                        residual);
  }

  Eigen::Vector2d observed;
  double tilt_deg, pan_deg, slice, weight;
};

// Reprojection error with a free pose: quaternion (x, y, z, w as Eigen
// stores it) and translation, as two blocks or as one of 7.
template <typename Model>
struct PoseReprojectionCost {
  PoseReprojectionCost(const Eigen::Vector2d& observed, double weight)
      : observed(observed), weight(weight) {}

  template <typename T>
  bool operator()(const T* pose, const T* camera_params, const T* point,
                  T* residual) const {
    return (*this)(pose, pose + 4, camera_params, point, residual);
  }

  template <typename T>
  bool operator()(const T* quaternion, const T* translation,
                  const T* camera_params, const T* point, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(quaternion);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Matrix<T, 3, 1> in_cam =
        q * Eigen::Matrix<T, 3, 1>(point[0], point[1], point[2]) + t;
    return ProjectionResidual<Model, T>(camera_params, in_cam, observed, weight,
                                        residual);
  }

  Eigen::Vector2d observed;
  double weight;
};

// Holds a free pose near a prior: the rotation difference (radians, as an
// angle-axis vector) over its sigma, and the camera centre difference over
// its sigma.
struct PosePriorCost {
  PosePriorCost(const Eigen::Quaterniond& prior_rotation,
                const Eigen::Vector3d& prior_centre, double rotation_sigma_rad,
                double position_sigma)
      : prior_inverse(prior_rotation.conjugate()),
        prior_centre(prior_centre),
        rotation_sigma_rad(rotation_sigma_rad),
        position_sigma(position_sigma) {}

  template <typename T>
  bool operator()(const T* quaternion, const T* translation,
                  T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(quaternion);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(translation);
    const Eigen::Quaternion<T> delta = q * prior_inverse.cast<T>();
    const T wxyz[4] = {delta.w(), delta.x(), delta.y(), delta.z()};
    T angle_axis[3];
    ceres::QuaternionToAngleAxis(wxyz, angle_axis);
    const Eigen::Matrix<T, 3, 1> centre = -(q.conjugate() * t);
    for (int k = 0; k < 3; ++k) {
      residual[k] = angle_axis[k] / T(rotation_sigma_rad);
      residual[3 + k] = (centre[k] - T(prior_centre[k])) / T(position_sigma);
    }
    return true;
  }

  Eigen::Quaterniond prior_inverse;
  Eigen::Vector3d prior_centre;
  double rotation_sigma_rad, position_sigma;
};

// Pulls a per-view correction (angle-axis + translation) toward zero.
struct CorrectionPriorCost {
  CorrectionPriorCost(double rotation_sigma_rad, double position_sigma)
      : rotation_sigma_rad(rotation_sigma_rad),
        position_sigma(position_sigma) {}
  template <typename T>
  bool operator()(const T* correction, T* residual) const {
    for (int k = 0; k < 3; ++k) {
      residual[k] = correction[k] / T(rotation_sigma_rad);
      residual[3 + k] = correction[3 + k] / T(position_sigma);
    }
    return true;
  }
  double rotation_sigma_rad, position_sigma;
};

// A diagonal Gaussian prior on a whole parameter block: residual k is
// (x_k - prior_k) * weight_k; weight 0 leaves a parameter free of it.
class DiagonalPriorCost : public ceres::CostFunction {
 public:
  DiagonalPriorCost(std::vector<double> prior, std::vector<double> weight)
      : prior_(std::move(prior)), weight_(std::move(weight)) {
    set_num_residuals(static_cast<int>(prior_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(prior_.size()));
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const size_t n = prior_.size();
    for (size_t k = 0; k < n; ++k)
      residuals[k] = (parameters[0][k] - prior_[k]) * weight_[k];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + n * n, 0.0);
      for (size_t k = 0; k < n; ++k) jacobians[0][k * n + k] = weight_[k];
    }
    return true;
  }

 private:
  std::vector<double> prior_, weight_;
};

}  // namespace ento3d
