// Advancing-front surface reconstruction (Cohen-Steiner and Da, 2004) with
// CGAL: triangles are picked from the points' Delaunay triangulation, so the
// surface interpolates the points and thin tubes stay as thin as sampled.
#include <CGAL/Advancing_front_surface_reconstruction.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/split_mix.h"
#include "mesh/internal/cgal_mesh.h"
#include "mesh/surface.h"

namespace ento3d::internal {
namespace {

// Components grown so far and their sizes (shared by CGAL's copies of the
// priority).
struct ComponentTally {
  int component = 0;        // the one being grown
  int facets_at_start = 0;  // the surface's facets when it was seeded
  int largest = 0;          // facets of the largest component so far
  int small_in_a_row = 0;   // consecutive components below min_fraction
  bool stopped = false;
};

// CGAL's priority: the smallest Delaunay-sphere radius of the candidate
// facet, or "never" when one of its edges is longer than max_edge, or when
// seeding has stopped. CGAL seeds each new component by scanning every
// facet of the Delaunay triangulation, so a noisy cloud that leaves
// thousands of islands of a few triangles (which the repair removes) costs
// minutes; once `stop_after_small` components in a row stayed below
// `min_fraction` of the largest, the remaining facets are never wanted and
// the next scan ends the reconstruction.
struct MaxEdgePriority {
  double max_edge = 0.0;     // 0: no limit
  int stop_after_small = 0;  // 0: seed until no facet is left
  double min_fraction = 0.0;
  std::shared_ptr<ComponentTally> tally = std::make_shared<ComponentTally>();

  template <typename AdvancingFront>
  void Count(const AdvancingFront& front) const {
    ComponentTally& t = *tally;
    const int component = front.number_of_connected_components();
    if (component == t.component) return;
    // A new component is being seeded: the previous one is complete.
    const int grown = front.number_of_facets() - t.facets_at_start;
    t.largest = std::max(t.largest, grown);
    t.small_in_a_row = (t.component > 0 && grown < min_fraction * t.largest)
                           ? t.small_in_a_row + 1
                           : 0;
    t.component = component;
    t.facets_at_start = front.number_of_facets();
    t.stopped = stop_after_small > 0 && t.small_in_a_row >= stop_after_small;
  }

  template <typename AdvancingFront, typename CellHandle>
  double operator()(const AdvancingFront& front, CellHandle& cell,
                    const int& index) const {
    Count(front);
    if (tally->stopped) return front.infinity();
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
    const double radius = front.smallest_radius_delaunay_sphere(cell, index);
    if (!(radius < front.infinity())) return radius;
    // CGAL orders the front by (priority, pointer to the edge): facets of
    // equal radius (common, e.g. those of one Delaunay cell) were taken in
    // the order of their edges' heap addresses, so the surface changed with
    // the process's allocation history (thread count, steps run before).
    // A relative nudge below 1e-11, fixed by the facet's point indices,
    // breaks those ties the same way every time.
    std::array<std::size_t, 3> ids = {cell->vertex((index + 1) % 4)->info(),
                                      cell->vertex((index + 2) % 4)->info(),
                                      cell->vertex((index + 3) % 4)->info()};
    std::sort(ids.begin(), ids.end());
    uint64_t hash = SplitMix64::kGoldenGamma;
    for (const std::size_t id : ids) hash = SplitMix64Mix(hash ^ id);
    constexpr double kNudge = 0x1p-37;  // 7.3e-12
    return radius * (1.0 + kNudge * UnitFromBits(hash));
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
  MaxEdgePriority priority;
  priority.max_edge = options.af_max_edge_factor * spacing;
  priority.stop_after_small = options.af_stop_after_small_components;
  priority.min_fraction = options.af_small_component_fraction;
  // CGAL breaks the remaining ties (one facet that is the best candidate of
  // two border edges) by the edges' heap addresses. On a thread of its own
  // it allocates from an arena that holds nothing else, so those addresses
  // follow its own allocations and not what the process did before.
  std::exception_ptr failure;
  std::thread worker([&] {
    try {
      CGAL::advancing_front_surface_reconstruction(
          points.begin(), points.end(), std::back_inserter(facets), priority,
          options.af_radius_ratio_bound, options.af_beta);
    } catch (...) {
      failure = std::current_exception();
    }
  });
  worker.join();
  if (failure) std::rethrow_exception(failure);
  // CGAL's output order follows its own (address-ordered) sets.
  for (auto& f : facets)
    std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
  std::sort(facets.begin(), facets.end());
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
