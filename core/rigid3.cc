#include "core/rigid3.h"

#include <cmath>

#include <Eigen/LU>

#include "core/error.h"

namespace ento3d {

Rigid3 Rigid3::FromMatrix(const Eigen::Matrix<double, 3, 4>& matrix) {
  return Rigid3(Eigen::Quaterniond(Eigen::Matrix3d(matrix.leftCols<3>())),
                matrix.col(3));
}

Eigen::Matrix<double, 3, 4> Rigid3::ToMatrix() const {
  Eigen::Matrix<double, 3, 4> matrix;
  matrix.leftCols<3>() = rotation.toRotationMatrix();
  matrix.col(3) = translation;
  return matrix;
}

Rigid3 Rigid3::Inverse() const {
  const Eigen::Quaterniond inverse = rotation.conjugate();
  return Rigid3(inverse, -(inverse * translation));
}

double RotationDistanceDeg(const Eigen::Quaterniond& a,
                           const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized()) * 180.0 / M_PI;
}

Sim3 Sim3::Inverse() const {
  Sim3 inverse;
  inverse.scale = 1.0 / scale;
  inverse.rotation = rotation.conjugate();
  inverse.translation = -(inverse.scale * (inverse.rotation * translation));
  return inverse;
}

Rigid3 Sim3::TransformPose(const Rigid3& cam_from_a) const {
  // A point x_b = s R x_a + t. cam_from_b(x_b) = cam_from_a(x_a) * s, i.e. the
  // camera frame is scaled with the world so distances stay consistent.
  const Eigen::Quaterniond r = cam_from_a.rotation * rotation.conjugate();
  const Eigen::Vector3d t = scale * cam_from_a.translation - r * translation;
  return Rigid3(r, t);
}

Sim3 Sim3::Estimate(const Eigen::Matrix3Xd& source,
                    const Eigen::Matrix3Xd& target) {
  Require(source.cols() == target.cols(), "Sim3::Estimate: ", source.cols(),
          " source points but ", target.cols(), " target points");
  Require(source.cols() >= 3, "Sim3::Estimate: needs at least 3 points, got ",
          source.cols());
  const Eigen::Vector3d centroid = source.rowwise().mean();
  const double spread = (source.colwise() - centroid).norm();
  Require(spread > 1e-12, "Sim3::Estimate: source points are all identical");
  const Eigen::Matrix4d m = Eigen::umeyama(source, target, true);
  Require(m.allFinite(), "Sim3::Estimate: degenerate point configuration");
  Sim3 sim3;
  const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
  sim3.scale = std::cbrt(sr.determinant());
  sim3.rotation =
      Eigen::Quaterniond(Eigen::Matrix3d(sr / sim3.scale)).normalized();
  sim3.translation = m.topRightCorner<3, 1>();
  return sim3;
}

}  // namespace ento3d
