// Mesh repair with CGAL Polygon_mesh_processing. The input goes through a
// polygon soup first, which turns any index list (duplicates, degenerate or
// non-manifold configurations) into a manifold, oriented Surface_mesh.
#include "mesh/mesh_repair.h"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <set>
#include <vector>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/progress.h"
#include "mesh/internal/cgal_mesh.h"

namespace ento3d {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using internal::Point3;
using internal::SurfaceMesh;
using Face = SurfaceMesh::Face_index;
using Halfedge = SurfaceMesh::Halfedge_index;

SurfaceMesh SoupToMesh(const TriangleMesh& mesh, size_t* repairs) {
  std::vector<Point3> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices)
    points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::array<size_t, 3>> polygons;
  polygons.reserve(mesh.faces.size());
  for (const Eigen::Vector3i& f : mesh.faces)
    polygons.push_back({size_t(f[0]), size_t(f[1]), size_t(f[2])});
  const size_t before = polygons.size();
  PMP::repair_polygon_soup(points, polygons);
  *repairs = before - polygons.size();
  PMP::orient_polygon_soup(points, polygons);
  SurfaceMesh sm;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sm);
  return sm;
}

size_t RemoveSmallComponents(double min_fraction, SurfaceMesh* sm) {
  if (min_fraction <= 0.0 || sm->number_of_faces() == 0) return 0;
  auto component =
      sm->add_property_map<Face, std::size_t>("f:component", 0).first;
  const size_t count = PMP::connected_components(*sm, component);
  std::vector<size_t> sizes(count, 0);
  for (Face f : sm->faces()) ++sizes[component[f]];
  const size_t largest = *std::max_element(sizes.begin(), sizes.end());
  sm->remove_property_map(component);
  const size_t min_faces =
      std::max<size_t>(1, static_cast<size_t>(min_fraction * largest));
  return PMP::keep_large_connected_components(*sm, min_faces);
}

std::vector<std::pair<Face, Face>> SelfIntersections(const SurfaceMesh& sm) {
  std::vector<std::pair<Face, Face>> pairs;
  PMP::self_intersections(sm.faces(), sm, std::back_inserter(pairs));
  return pairs;
}

// Removing faces can leave pinched (non-manifold) vertices. Duplicating them
// would leave faces that touch at a point, which count as intersections; so
// the faces around them are removed (a few rounds), and only what is left
// then is duplicated.
void RemovePinchedVertices(SurfaceMesh* sm) {
  for (int round = 0; round < 4; ++round) {
    std::vector<Halfedge> umbrellas;
    PMP::non_manifold_vertices(*sm, std::back_inserter(umbrellas));
    if (umbrellas.empty()) break;
    std::set<Face> doomed;
    for (Halfedge h : umbrellas) {
      for (Face f : CGAL::faces_around_target(h, *sm))
        if (f != SurfaceMesh::null_face()) doomed.insert(f);
    }
    for (Face f : doomed) CGAL::Euler::remove_face(sm->halfedge(f), *sm);
    sm->collect_garbage();
  }
  PMP::duplicate_non_manifold_vertices(*sm);
  sm->collect_garbage();
}

// Removes faces that intersect others; returns how many pairs were found.
size_t RemoveSelfIntersections(SurfaceMesh* sm) {
  const std::vector<std::pair<Face, Face>> pairs = SelfIntersections(*sm);
  std::set<Face> doomed;
  for (const auto& [a, b] : pairs) {
    doomed.insert(a);
    doomed.insert(b);
  }
  for (Face f : doomed) CGAL::Euler::remove_face(sm->halfedge(f), *sm);
  if (!doomed.empty()) RemovePinchedVertices(sm);
  return pairs.size();
}

void FillSmallHoles(int max_edges, SurfaceMesh* sm, size_t* filled,
                    size_t* left) {
  std::vector<Halfedge> cycles;
  PMP::extract_boundary_cycles(*sm, std::back_inserter(cycles));
  for (Halfedge h : cycles) {
    int edges = 0;
    for (Halfedge e : CGAL::halfedges_around_face(h, *sm)) {
      (void)e;
      ++edges;
    }
    if (edges > max_edges) {
      ++*left;
      continue;
    }
    std::vector<Face> new_faces;
    std::vector<SurfaceMesh::Vertex_index> new_vertices;
    PMP::triangulate_and_refine_hole(*sm, h, std::back_inserter(new_faces),
                                     std::back_inserter(new_vertices));
    ++*filled;
  }
}

}  // namespace

bool MeshRepairOptions::Check(std::string* error) const {
  if (!(min_component_fraction >= 0.0 && min_component_fraction <= 1.0)) {
    *error = StrCat("MeshRepairOptions::min_component_fraction = ",
                    min_component_fraction, ": must be in [0, 1]");
    return false;
  }
  if (max_hole_edges < 0) {
    *error = StrCat("MeshRepairOptions::max_hole_edges = ", max_hole_edges,
                    ": must be >= 0");
    return false;
  }
  return true;
}

std::string MeshRepairSummary::Report() const {
  return StrCat("repair: ", input_faces, " -> ", output_faces, " faces; ",
                soup_repairs, " bad polygons, ", components_removed,
                " small components removed; ", holes_filled, " holes filled, ",
                holes_left, " left open; self-intersections ",
                self_intersections_found, " found, ", self_intersections_left,
                " left; ", closed ? "closed" : "open", ", ",
                manifold ? "manifold" : "NOT manifold", " (",
                FormatDuration(seconds), ")");
}

TriangleMesh RepairMesh(const TriangleMesh& mesh,
                        const MeshRepairOptions& options,
                        MeshRepairSummary* summary, const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  RequireValidMesh(mesh, source);
  Require(!mesh.faces.empty(), source, ": has no faces to repair");
  MeshRepairSummary s;
  s.input_faces = mesh.faces.size();
  SurfaceMesh sm = SoupToMesh(mesh, &s.soup_repairs);
  Require(sm.number_of_faces() > 0, source,
          ": no valid face left after removing degenerate and duplicate "
          "faces");
  s.components_removed =
      RemoveSmallComponents(options.min_component_fraction, &sm);
  if (options.max_hole_edges > 0)
    FillSmallHoles(options.max_hole_edges, &sm, &s.holes_filled, &s.holes_left);
  s.self_intersections_found = SelfIntersections(sm).size();
  s.self_intersections_left = s.self_intersections_found;
  if (options.remove_self_intersections) {
    // Refilling the holes left by removed faces can cut through the surface
    // again: a few rounds, then the last removal stays open.
    constexpr int kRounds = 3;
    for (int round = 0; round < kRounds && s.self_intersections_left > 0;
         ++round) {
      RemoveSelfIntersections(&sm);
      if (round + 1 < kRounds && options.max_hole_edges > 0) {
        size_t filled = 0, left = 0;
        FillSmallHoles(options.max_hole_edges, &sm, &filled, &left);
      }
      sm.collect_garbage();
      s.self_intersections_left = SelfIntersections(sm).size();
    }
    // The holes that remain open after the removal.
    std::vector<Halfedge> cycles;
    PMP::extract_boundary_cycles(sm, std::back_inserter(cycles));
    s.holes_left = cycles.size();
  }
  sm.collect_garbage();
  s.closed = CGAL::is_closed(sm);
  if (s.closed && !PMP::is_outward_oriented(sm))
    PMP::reverse_face_orientations(sm);
  TriangleMesh out = internal::FromSurfaceMesh(sm);
  const MeshTopology topology = AnalyzeTopology(out);
  s.manifold = topology.IsManifold();
  s.output_faces = out.faces.size();
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (summary) *summary = s;
  return out;
}

}  // namespace ento3d
