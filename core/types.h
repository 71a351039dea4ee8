// Typed ids, as COLMAP uses them (and stores them in its files).
#pragma once

#include <cstdint>
#include <limits>

#include <Eigen/Core>

namespace ento3d {

using camera_t = uint32_t;
using image_t = uint32_t;
using point2D_t = uint32_t;
using point3D_t = uint64_t;

constexpr camera_t kInvalidCameraId = std::numeric_limits<camera_t>::max();
constexpr image_t kInvalidImageId = std::numeric_limits<image_t>::max();
constexpr point2D_t kInvalidPoint2DIdx = std::numeric_limits<point2D_t>::max();
// COLMAP writes -1 for "no 3D point" in images.txt; as uint64 that is max().
constexpr point3D_t kInvalidPoint3DId = std::numeric_limits<point3D_t>::max();

using Vector3ub = Eigen::Matrix<uint8_t, 3, 1>;

}  // namespace ento3d
