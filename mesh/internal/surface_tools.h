// Private to mesh/: pieces that mesh_repair.cc and mesh_close.cc share (ray
// queries on faces, hole filling). Header-only so as not to add a CGAL
// translation unit (each costs a minute to compile).
#pragma once

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>

#include <cmath>
#include <cstddef>
#include <iterator>
#include <vector>

#include "mesh/internal/cgal_mesh.h"

namespace ento3d::internal {

// An AABB tree over a mesh's faces, for ray queries.
using FaceTree = CGAL::AABB_tree<CGAL::AABB_traits<
    Kernel, CGAL::AABB_face_graph_triangle_primitive<SurfaceMesh>>>;

inline Point3 FaceCentroid(const SurfaceMesh& sm, SurfaceMesh::Face_index f) {
  const SurfaceMesh::Halfedge_index h = sm.halfedge(f);
  return CGAL::centroid(sm.point(sm.source(h)), sm.point(sm.target(h)),
                        sm.point(sm.target(sm.next(h))));
}

// Edges of the boundary cycle through halfedge `h`.
inline int BoundaryCycleEdges(const SurfaceMesh& sm,
                              SurfaceMesh::Halfedge_index h) {
  int edges = 0;
  for (SurfaceMesh::Halfedge_index e : CGAL::halfedges_around_face(h, sm)) {
    (void)e;
    ++edges;
  }
  return edges;
}
// Diagonal of the bounding box of the boundary cycle through `h`: the
// opening's size. Its length is not: a jagged border around a small
// opening (where a wing's root was cut out) can be ten times longer.
inline double BoundaryCycleExtent(const SurfaceMesh& sm,
                                  SurfaceMesh::Halfedge_index h) {
  CGAL::Bbox_3 box;
  for (SurfaceMesh::Halfedge_index e : CGAL::halfedges_around_face(h, sm))
    box += sm.point(sm.target(e)).bbox();
  return std::sqrt(CGAL::square(box.xmax() - box.xmin()) +
                   CGAL::square(box.ymax() - box.ymin()) +
                   CGAL::square(box.zmax() - box.zmin()));
}

// Fills every boundary cycle that `small_enough(sm, h)` accepts:
// triangulated and refined, and faired too when `fair` (smooth caps where
// the surface around is curved); counts filled and left holes.
template <class SmallEnough>
void FillBoundaryCycles(const SmallEnough& small_enough, bool fair,
                        SurfaceMesh* sm, size_t* filled, size_t* left) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  std::vector<SurfaceMesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(*sm, std::back_inserter(cycles));
  for (SurfaceMesh::Halfedge_index h : cycles) {
    if (!small_enough(*sm, h)) {
      ++*left;
      continue;
    }
    std::vector<SurfaceMesh::Face_index> faces;
    std::vector<SurfaceMesh::Vertex_index> vertices;
    if (fair) {
      PMP::triangulate_refine_and_fair_hole(*sm, h, std::back_inserter(faces),
                                            std::back_inserter(vertices));
    } else {
      PMP::triangulate_and_refine_hole(*sm, h, std::back_inserter(faces),
                                       std::back_inserter(vertices));
    }
    ++*filled;
  }
}

}  // namespace ento3d::internal
