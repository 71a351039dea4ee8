#include "core/principal_axes.h"

#include <Eigen/Eigenvalues>

namespace ento3d {

PrincipalAxes ComputePrincipalAxes(const std::vector<Eigen::Vector3d>& points) {
  PrincipalAxes out;
  for (const Eigen::Vector3d& p : points) out.centroid += p;
  out.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points)
    scatter += (p - out.centroid) * (p - out.centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  out.eigenvalues = solver.eigenvalues();
  out.axes = solver.eigenvectors();
  return out;
}

}  // namespace ento3d
