// Private to mesh/: CGAL types and conversions between core's TriangleMesh
// and CGAL::Surface_mesh. Included only by the CGAL translation units.
#pragma once

#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include "core/point_cloud.h"

namespace ento3d::internal {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using Vector3 = Kernel::Vector_3;
using SurfaceMesh = CGAL::Surface_mesh<Point3>;

// Vertices and faces only; `colors` (when given) become a vertex property
// "v:color" of type Vector3ub.
inline SurfaceMesh ToSurfaceMesh(const TriangleMesh& mesh) {
  SurfaceMesh sm;
  sm.reserve(mesh.vertices.size(), mesh.faces.size() * 3 / 2,
             mesh.faces.size());
  std::vector<SurfaceMesh::Vertex_index> vertex_map;
  vertex_map.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices)
    vertex_map.push_back(sm.add_vertex(Point3(v.x(), v.y(), v.z())));
  for (const Eigen::Vector3i& f : mesh.faces)
    sm.add_face(vertex_map[f[0]], vertex_map[f[1]], vertex_map[f[2]]);
  return sm;
}

// Compacts (skips removed elements); returns the mesh without attributes.
inline TriangleMesh FromSurfaceMesh(const SurfaceMesh& sm,
                                    std::vector<int>* old_index = nullptr) {
  TriangleMesh mesh;
  std::vector<int> index(sm.num_vertices(), -1);
  for (SurfaceMesh::Vertex_index v : sm.vertices()) {
    index[v.idx()] = static_cast<int>(mesh.vertices.size());
    const Point3& p = sm.point(v);
    mesh.vertices.emplace_back(static_cast<float>(p.x()),
                               static_cast<float>(p.y()),
                               static_cast<float>(p.z()));
    if (old_index) old_index->push_back(static_cast<int>(v.idx()));
  }
  for (SurfaceMesh::Face_index f : sm.faces()) {
    Eigen::Vector3i tri;
    int k = 0;
    for (SurfaceMesh::Vertex_index v :
         CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (k < 3) tri[k] = index[v.idx()];
      ++k;
    }
    if (k == 3) mesh.faces.push_back(tri);
  }
  return mesh;
}

}  // namespace ento3d::internal
