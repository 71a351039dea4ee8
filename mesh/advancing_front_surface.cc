// Advancing-front surface reconstruction (Cohen-Steiner and Da, 2004) with
// CGAL: triangles are picked from the points' Delaunay triangulation, so the
// surface interpolates the points and thin tubes stay as thin as sampled.
#include <CGAL/Advancing_front_surface_reconstruction.h>

#include <array>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "mesh/internal/cgal_mesh.h"
#include "mesh/surface.h"

namespace ento3d::internal {
namespace {

// CGAL's priority: the smallest Delaunay-sphere radius of the candidate
// facet, or "never" when one of its edges is longer than max_edge.
struct MaxEdgePriority {
  double max_edge = 0.0;  // 0: no limit

  template <typename AdvancingFront, typename CellHandle>
  double operator()(const AdvancingFront& front, CellHandle& cell,
                    const int& index) const {
    if (max_edge > 0.0) {
      const double bound = max_edge * max_edge;
      // The facet opposite vertex `index` has the cell's other three.
      const auto& a = cell->vertex((index + 1) % 4)->point();
      const auto& b = cell->vertex((index + 2) % 4)->point();
      const auto& c = cell->vertex((index + 3) % 4)->point();
      if (CGAL::squared_distance(a, b) > bound ||
          CGAL::squared_distance(b, c) > bound ||
          CGAL::squared_distance(c, a) > bound) {
        return front.infinity();
      }
    }
    return front.smallest_radius_delaunay_sphere(cell, index);
  }
};

}  // namespace

TriangleMesh AdvancingFrontSurface(const PointCloud& cloud,
                                   const SurfaceOptions& options,
                                   double spacing) {
  std::vector<Point3> points;
  points.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points)
    points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::array<std::size_t, 3>> facets;
  MaxEdgePriority priority{options.af_max_edge_factor * spacing};
  CGAL::advancing_front_surface_reconstruction(
      points.begin(), points.end(), std::back_inserter(facets), priority,
      options.af_radius_ratio_bound, options.af_beta);
  TriangleMesh mesh;
  mesh.vertices = cloud.points;
  mesh.faces.reserve(facets.size());
  for (const auto& f : facets) {
    mesh.faces.emplace_back(static_cast<int>(f[0]), static_cast<int>(f[1]),
                            static_cast<int>(f[2]));
  }
  return mesh;
}

}  // namespace ento3d::internal
