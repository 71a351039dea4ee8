// Private to mesh/: jet smoothing of a cloud's points (cloud_smoothing.cc),
// a step of CleanCloud.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace ento3d::internal {

// Moves each point onto the quadric (a degree-2 jet, as CGAL's Monge fit)
// through its `k` nearest neighbours: depth noise along the surface normal
// is averaged away while the surface's curvature, a leg's roundness
// included, is kept. Points whose fit fails stay where they are; returns how
// many moved. OpenMP over points (`threads`, 0 = all).
size_t JetSmoothPoints(int k, int threads,
                       std::vector<Eigen::Vector3f>* points);

}  // namespace ento3d::internal
