// Rigid transforms. Named by what they map: cam_from_world maps a point in
// world coordinates into camera coordinates (COLMAP's convention). Rotations
// are Hamilton quaternions stored w, x, y, z in files.
#pragma once

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ento3d {

struct Rigid3 {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3() = default;
  Rigid3(const Eigen::Quaterniond& r, const Eigen::Vector3d& t)
      : rotation(r.normalized()), translation(t) {}
  // From a 3x4 matrix [R | t].
  static Rigid3 FromMatrix(const Eigen::Matrix<double, 3, 4>& matrix);

  Eigen::Matrix<double, 3, 4> ToMatrix() const;
  Rigid3 Inverse() const;
  // For cam_from_world: the camera centre in world coordinates.
  Eigen::Vector3d Centre() const { return Inverse().translation; }

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return rotation * point + translation;
  }
  // Composition: (a_from_b * b_from_c) = a_from_c.
  Rigid3 operator*(const Rigid3& other) const {
    return Rigid3(rotation * other.rotation,
                  rotation * other.translation + translation);
  }
};

// Angle in degrees between two rotations.
double RotationDistanceDeg(const Eigen::Quaterniond& a,
                           const Eigen::Quaterniond& b);

// Similarity transform: x -> scale * R * x + t. Aligns one model onto another.
struct Sim3 {
  double scale = 1.0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const {
    return scale * (rotation * point) + translation;
  }
  Sim3 Inverse() const;
  // Maps a camera pose along with the world: if b_from_a is *this and
  // cam_from_a a pose in frame a, returns cam_from_b (translation rescaled).
  Rigid3 TransformPose(const Rigid3& cam_from_a) const;

  // Least-squares similarity mapping `source` points onto `target` points
  // (Umeyama). Throws Error when fewer than 3 points or they are degenerate.
  static Sim3 Estimate(const Eigen::Matrix3Xd& source,
                       const Eigen::Matrix3Xd& target);
};

}  // namespace ento3d
