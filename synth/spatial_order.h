// A spatially coherent visiting order for points (Morton / Z-order), so that
// consecutive nearest-neighbour or closest-face queries touch the same parts
// of a tree and can warm-start from each other.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace ento3d {

// Indices of `points` sorted by their Morton code on a 2^21 grid over the
// bounding box. Non-finite points go last.
std::vector<int64_t> SpatialOrder(const std::vector<Eigen::Vector3f>& points);

}  // namespace ento3d
