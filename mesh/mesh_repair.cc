// Mesh repair with CGAL Polygon_mesh_processing. The input goes through a
// polygon soup first, which turns any index list (duplicates, degenerate or
// non-manifold configurations) into a manifold, oriented Surface_mesh.
#include "mesh/mesh_repair.h"

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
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
#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/progress.h"
#include "mesh/internal/cgal_mesh.h"
#include "mesh/internal/mesh_close.h"
#include "mesh/internal/surface_tools.h"

namespace ento3d {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using internal::Point3;
using internal::SurfaceMesh;
using Face = SurfaceMesh::Face_index;
using Halfedge = SurfaceMesh::Halfedge_index;
using Vertex = SurfaceMesh::Vertex_index;
using internal::Vector3;
using Tree = internal::FaceTree;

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
  internal::FillBoundaryCycles(
      [max_edges](const SurfaceMesh& mesh, Halfedge h) {
        return internal::BoundaryCycleEdges(mesh, h) <= max_edges;
      },
      /*fair=*/false, sm, filled, left);
}

// The input's vertex normals (the cloud's, oriented toward the cameras) by
// position: the soup repair renumbers vertices but keeps coordinates.
std::map<Point3, Vector3> GivenNormals(const TriangleMesh& mesh) {
  std::map<Point3, Vector3> normals;
  if (mesh.normals.size() != mesh.vertices.size()) return normals;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    const Eigen::Vector3f& n = mesh.normals[i];
    normals.emplace(Point3(v.x(), v.y(), v.z()), Vector3(n.x(), n.y(), n.z()));
  }
  return normals;
}

// Orients each connected component outward. On a solid, a face's ray
// along its outward normal leaves without meeting the component again and
// the ray against it meets the far wall; so per component, sampled faces
// vote by which of their two rays meets the component. Where the rays cannot
// tell (a sheet: both leave), the given vertex normals (the cloud's, facing
// the cameras that saw each point) vote. Both are needed: the soup repair
// picks a side per component at random; normals that face the nearest
// camera are wrong far from the rig's centre (the synthetic specimen's head
// and antennae), and the sign of the volume a component encloses is wrong
// for open, bent tubes (legs of the DAISY cloud came out inside out).
void OrientComponents(const std::map<Point3, Vector3>& normals,
                      SurfaceMesh* sm) {
  if (sm->is_empty()) return;
  auto component =
      sm->add_property_map<Face, std::size_t>("f:orient_component", 0).first;
  const size_t count = PMP::connected_components(*sm, component);
  std::vector<std::vector<Face>> faces(count);
  for (Face f : sm->faces()) faces[component[f]].push_back(f);
  // Evenly spread samples per component (the rays are the cost).
  constexpr size_t kSamples = 256;
  std::vector<Face> samples;
  std::vector<int> sampled(count, 0);
  for (size_t k = 0; k < count; ++k) {
    const size_t step = std::max<size_t>(1, faces[k].size() / kSamples);
    for (size_t i = 0; i < faces[k].size(); i += step, ++sampled[k])
      samples.push_back(faces[k][i]);
  }
  const Tree tree(sm->faces().begin(), sm->faces().end(), *sm);
  std::vector<int> meets_front(count, 0), meets_back(count, 0);
#pragma omp parallel for schedule(dynamic, 64)
  for (long i = 0; i < static_cast<long>(samples.size()); ++i) {
    const Face f = samples[i];
    const size_t k = component[f];
    const Point3 c = internal::FaceCentroid(*sm, f);
    const Vector3 n = PMP::compute_face_normal(f, *sm);
    auto meets_own = [&](const Vector3& d) {
      std::vector<Tree::Primitive_id> hits;
      tree.all_intersected_primitives(internal::Kernel::Ray_3(c, d),
                                      std::back_inserter(hits));
      for (Face g : hits)
        if (g != f && component[g] == k) return true;
      return false;
    };
    const bool front = meets_own(n), back = meets_own(-n);
#pragma omp atomic
    meets_front[k] += front;
#pragma omp atomic
    meets_back[k] += back;
  }
  std::vector<double> vote(count, 0.0);
  if (!normals.empty()) {
    for (Face f : sm->faces()) {
      const Vector3 n = PMP::compute_face_normal(f, *sm);
      for (Vertex v : CGAL::vertices_around_face(sm->halfedge(f), *sm)) {
        const auto it = normals.find(sm->point(v));
        if (it != normals.end()) vote[component[f]] += n * it->second;
      }
    }
  }
  std::vector<Face> flip;
  for (size_t k = 0; k < count; ++k) {
    const int more = std::max(meets_front[k], meets_back[k]);
    const int less = std::min(meets_front[k], meets_back[k]);
    // Rays decide when a tenth of the samples meet the component and one
    // direction meets it at least twice as often as the other.
    const bool rays_tell = more >= 0.1 * sampled[k] && more >= 2 * less;
    const bool inside_out =
        rays_tell ? meets_front[k] > meets_back[k] : vote[k] < 0.0;
    if (inside_out) flip.insert(flip.end(), faces[k].begin(), faces[k].end());
  }
  sm->remove_property_map(component);
  if (!flip.empty()) PMP::reverse_face_orientations(flip, *sm);
}

// Positions of vertices whose given normal points against the surface
// around them: seen from the other side (a membrane's far side).
std::set<Point3> SeenFromBehind(const std::map<Point3, Vector3>& normals,
                                const SurfaceMesh& sm) {
  std::set<Point3> behind;
  if (normals.empty()) return behind;
  for (Vertex v : sm.vertices()) {
    const auto it = normals.find(sm.point(v));
    if (it != normals.end() &&
        PMP::compute_vertex_normal(v, sm) * it->second < 0.0)
      behind.insert(sm.point(v));
  }
  return behind;
}

}  // namespace

void DescribeOptions(OptionSet<MeshRepairOptions>* set) {
  using O = MeshRepairOptions;
  set->Add("min-component-fraction", &O::min_component_fraction,
           "Remove pieces with fewer faces than this share of the largest "
           "(0: keep all)")
      .Range(0, 1);
  set->Add("hole-edges", &O::max_hole_edges,
           "Fill holes bounded by at most this many edges (0: none)")
      .AtLeast(0);
  set->Add("remove-self-intersections", &O::remove_self_intersections,
           "Remove self-intersecting faces and refill the holes");
  set->Add("close", &O::close_max_hole_fraction,
           "Close the surface: make wings (sheets seen from both sides) "
           "two-sided and fill holes at most this fraction of the "
           "bounding-box diagonal across (0: leave open)")
      .AtLeast(0);
}

bool MeshRepairOptions::Check(std::string* error) const {
  // Each field's range is all there is to check.
  return CheckDeclaredRanges(*this, error);
}

std::string MeshRepairSummary::Report() const {
  return StrCat(
      "repair: ", input_faces, " -> ", output_faces, " faces; ", soup_repairs,
      " bad polygons, ", components_removed, " small components removed; ",
      holes_filled, " holes filled, ", holes_left,
      " left open; self-intersections ", self_intersections_found, " found, ",
      self_intersections_left, " left; ",
      membrane_faces + closing_holes_filled + closing_holes_left > 0
          ? StrCat("closing: ", fold_faces, " inside-out faces turned, ",
                   membrane_faces, " membrane faces (", membrane_area_mm2,
                   " mm^2) made two-sided, ", closing_holes_filled,
                   " holes filled, ", closing_holes_left, " left open; ")
          : std::string(),
      closed ? "closed" : "open", ", ", manifold ? "manifold" : "NOT manifold",
      " (", FormatDuration(seconds), ")");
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
  const std::map<Point3, Vector3> given = GivenNormals(mesh);
  OrientComponents(given, &sm);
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
  if (options.close_max_hole_fraction > 0.0 && !CGAL::is_closed(sm)) {
    const CGAL::Bbox_3 box = PMP::bbox(sm);
    const double diagonal = std::sqrt(CGAL::square(box.xmax() - box.xmin()) +
                                      CGAL::square(box.ymax() - box.ymin()) +
                                      CGAL::square(box.zmax() - box.zmin()));
    internal::CloseStats close;
    internal::CloseSurface(SeenFromBehind(given, sm),
                           options.close_max_hole_fraction * diagonal, &sm,
                           &close);
    s.membrane_faces = close.membrane_faces;
    s.fold_faces = close.fold_faces;
    s.membrane_area_mm2 = close.membrane_area_mm2;
    s.closing_holes_filled = close.holes_filled;
    s.closing_holes_left = close.holes_left;
  }
  s.closed = CGAL::is_closed(sm);
  // CloseSurface orients the solid before adding the (orientation-free)
  // two-sided membranes, which would confuse the test.
  if (s.closed && s.membrane_faces == 0 && !PMP::is_outward_oriented(sm))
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
