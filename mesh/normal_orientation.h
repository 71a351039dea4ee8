// Consistent orientation of unoriented normals by CGAL's minimum spanning
// tree propagation (Hoppe et al. 1992), outward for closed shapes.
#pragma once

#include "core/point_cloud.h"

namespace ento3d {

// Flips normals of `cloud` so that neighbours agree. Points the tree cannot
// reach keep no consistent orientation and are removed; returns how many.
// Throws Error when the cloud has no normals or fewer than k + 1 points.
size_t OrientNormalsMst(PointCloud* cloud, int k);

}  // namespace ento3d
