// 3x4 projection matrices P = K [R | t] (Middlebury, DTU, most MVS sets) to
// and from a pinhole camera and a pose, and the image-size lookup the
// converters need because those files do not store it.
#pragma once

#include <filesystem>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"

namespace ento3d {

using ProjectionMatrix = Eigen::Matrix<double, 3, 4>;

struct DecomposedProjection {
  // Upper triangular with a positive diagonal and K(2,2) = 1.
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Rigid3 cam_from_world;  // det R = +1
};

// Splits P (any non-zero scale, either sign) into K and [R | t] by an RQ
// decomposition. Throws Error when P's left 3x3 block is singular.
DecomposedProjection DecomposeProjectionMatrix(const ProjectionMatrix& P);

// K [R | t] for a camera (distortion ignored) and a pose.
ProjectionMatrix ComposeProjectionMatrix(const Eigen::Matrix3d& K,
                                         const Rigid3& cam_from_world);

// A PINHOLE camera (fx, fy, cx, cy) from K. Throws FormatError naming
// `source` when K has a skew above max_skew_ratio * fx, since PINHOLE has
// no skew parameter.
Camera PinholeCameraFromK(const Eigen::Matrix3d& K, int width, int height,
                          double max_skew_ratio, const std::string& source);

// Width and height of an image file: from the header for PNG, otherwise by
// decoding. Throws FileError / FormatError naming the file.
Eigen::Vector2i ImageSizeOfFile(const std::filesystem::path& path);

}  // namespace ento3d
