// Private to mesh/: jet smoothing of a cloud's points (cloud_smoothing.cc),
// a step of CleanCloud.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace ento3d::internal {

// Moves each point onto the quadric (a degree-2 jet, as CGAL's Monge fit)
// through its `k` nearest neighbours: depth noise along the surface normal
// is averaged away while the surface's curvature, a leg's roundness
// included, is kept. With `robust_rounds` > 0 the fit is repeated that many
// times with Tukey's biweight of each neighbour's residual (3 robust sigmas,
// from the median residual): points a few pixels inside the surface, which
// stereo leaves behind silhouettes, no longer pull it in. With
// `spatial_sigma` > 0 neighbours are weighted by a Gaussian of their
// distance from the point, sigma = spatial_sigma x the median neighbour
// distance, so the fit is local (a leg's jet is not flattened by the far
// side of the tube). Points whose fit fails stay where they are; returns how
// many moved. OpenMP over points (`threads`, 0 = all).
size_t JetSmoothPoints(int k, int robust_rounds, double spatial_sigma,
                       int threads, std::vector<Eigen::Vector3f>* points);

}  // namespace ento3d::internal
