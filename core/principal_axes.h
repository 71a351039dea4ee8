// Principal axes of a set of points: their centroid and the eigenvectors
// of their scatter about it. The first axis is the normal of the plane that
// fits them best (least squares), the last their direction of most spread.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace ento3d {

struct PrincipalAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  // Eigenvalues of the scatter (sum of squared deviations), ascending, and
  // the unit eigenvectors as the matching columns of `axes`.
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
};

// `points` must not be empty.
PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points);

}  // namespace ento3d
