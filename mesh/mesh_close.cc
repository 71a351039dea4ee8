// Closing a repaired surface: membranes made two-sided, remaining holes
// filled under a size bound (see internal/mesh_close.h).
#include "mesh/internal/mesh_close.h"

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/compute_normal.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/stitch_borders.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/helpers.h>

#include <array>
#include <cmath>
#include <set>
#include <vector>

#include <Eigen/Eigenvalues>

#include "core/logging.h"
#include "mesh/internal/surface_tools.h"

namespace ento3d::internal {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Face = SurfaceMesh::Face_index;
using Halfedge = SurfaceMesh::Halfedge_index;
using Vertex = SurfaceMesh::Vertex_index;

// Faces whose inward ray leaves the surface or meets it from the front.
std::vector<char> OutsideBehind(const SurfaceMesh& sm) {
  std::vector<Face> faces(sm.faces().begin(), sm.faces().end());
  std::vector<Vector3> normals(sm.num_faces());
  for (Face f : faces) normals[f.idx()] = PMP::compute_face_normal(f, sm);
  const FaceTree tree(sm.faces().begin(), sm.faces().end(), sm);
  std::vector<char> outside(sm.num_faces(), 0);
#pragma omp parallel for schedule(dynamic, 1024)
  for (long i = 0; i < static_cast<long>(faces.size()); ++i) {
    const Face f = faces[i];
    const Point3 c = FaceCentroid(sm, f);
    const Vector3& n = normals[f.idx()];
    const auto hit = tree.first_intersection(Kernel::Ray_3(c, -n),
                                             [f](Face g) { return g == f; });
    outside[f.idx()] = !hit || normals[hit->second.idx()] * n > 0.0;
  }
  return outside;
}

// How well one axis explains the faces' normals, either sign: the largest
// eigenvalue of their area-weighted scatter over its trace (1 for a plane,
// 1/2 for a half-tube or a whole one, 1/3 for a sphere).
double NormalFlatness(const SurfaceMesh& sm, const std::vector<Face>& faces) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (Face f : faces) {
    const Vector3 n = PMP::compute_face_normal(f, sm);
    const Eigen::Vector3d e(n.x(), n.y(), n.z());
    scatter += PMP::face_area(f, sm) * e * e.transpose();
  }
  const double trace = scatter.trace();
  if (!(trace > 0)) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(
      scatter, Eigen::EigenvaluesOnly);
  return solver.eigenvalues()(2) / trace;
}

// What the closing does with a face.
enum RegionKind : char {
  kSurface = 0,   // left as it is
  kMembrane = 1,  // on a sheet seen from both sides: made two-sided
  kFold = 2,      // on a region folded inside out: turned around
};

// Pieces of surface smaller than this, left between folds and membranes,
// go with the region around them (AbsorbSmallIslands), and what the cuts
// still leave that small is dropped: once its opening was filled, each
// became a closed pillow of zero volume counting its area twice more. On
// the 1600 px DAISY mesh of the synthetic specimen such pieces were 10,500
// of its 10,600 components. Every component before the closing is far
// larger: the repair removes those under 1 % of the largest.
constexpr size_t kMinPieceFaces = 64;

// Per face, a RegionKind. Regions are connected `outside` faces. Those
// connected to a border edge are membranes where enough of their vertices
// were seen from behind, and folds where almost all were. The others are
// folds where almost all were: a part turned inside out within a closed
// stretch of surface (an antenna joined to the head through a fold, its tip
// closed by the hole filling) has no border to be found from.
std::vector<char> Membranes(const SurfaceMesh& sm,
                            const std::vector<char>& outside,
                            const std::set<Point3>& seen_from_behind) {
  constexpr double kMinBehindFraction = 0.25;
  // A membrane is a sheet: its face normals (either sign) share one axis. A
  // leg's open half-tube, whose vertices are also seen from both sides where
  // it is partly folded, spreads them around half a circle (flatness about
  // 0.5; the wings of the 1600 px DAISY mesh are 0.85). Doubling those made
  // 6 mm^2 of that mesh's legs two-sided (the true legs have 40 mm^2).
  constexpr double kMinSheetFlatness = 0.75;
  std::vector<char> membrane(sm.num_faces(), kSurface);
  std::vector<char> visited(sm.num_faces(), 0);
  // Grows the region of `seed` and marks its faces with its kind, from its
  // vertices' share seen from behind (surface faces stay unmarked).
  auto classify = [&](Face seed, bool on_border) {
    std::vector<Face> region = {seed}, stack = {seed};
    visited[seed.idx()] = 1;
    while (!stack.empty()) {
      const Face f = stack.back();
      stack.pop_back();
      for (Halfedge h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) {
        const Face g = sm.face(sm.opposite(h));
        if (g == SurfaceMesh::null_face() || visited[g.idx()] ||
            !outside[g.idx()])
          continue;
        visited[g.idx()] = 1;
        region.push_back(g);
        stack.push_back(g);
      }
    }
    std::set<Vertex> vertices;
    for (Face f : region)
      for (Vertex v : CGAL::vertices_around_face(sm.halfedge(f), sm))
        vertices.insert(v);
    size_t behind = 0;
    for (Vertex v : vertices) behind += seen_from_behind.count(sm.point(v));
    const double fraction = double(behind) / vertices.size();
    // Seen almost only from behind: a fold turned the part inside out.
    char kind = kSurface;
    if (fraction > 1.0 - kMinBehindFraction) {
      kind = kFold;
    } else if (on_border && fraction >= kMinBehindFraction) {
      const double flatness = NormalFlatness(sm, region);
      LogDebug("closing: sheet candidate of ", region.size(), " faces, ",
               fraction, " seen from behind, flatness ", flatness);
      if (flatness >= kMinSheetFlatness) kind = kMembrane;
    }
    if (kind != kSurface)
      for (Face f : region) membrane[f.idx()] = kind;
  };
  for (Halfedge b : sm.halfedges()) {
    if (!sm.is_border(b)) continue;
    const Face seed = sm.face(sm.opposite(b));
    if (outside[seed.idx()] && !visited[seed.idx()]) classify(seed, true);
  }
  for (Face f : sm.faces())
    if (outside[f.idx()] && !visited[f.idx()]) classify(f, false);
  return membrane;
}

// Connected surface faces fewer than kMinPieceFaces, bordered by membrane or
// fold faces, take the kind most of their neighbours have: a few faces of a
// wing whose rays met the surface stay on the wing (both sides counted, as
// the wing's), a few unturned faces inside a fold turn with it (no hole).
void AbsorbSmallIslands(const SurfaceMesh& sm, std::vector<char>* kind) {
  std::vector<char> visited(sm.num_faces(), 0);
  for (Face seed : sm.faces()) {
    if ((*kind)[seed.idx()] != kSurface || visited[seed.idx()]) continue;
    std::vector<Face> island = {seed}, stack = {seed};
    visited[seed.idx()] = 1;
    size_t membrane_edges = 0, fold_edges = 0;
    while (!stack.empty()) {
      const Face f = stack.back();
      stack.pop_back();
      for (Halfedge h : CGAL::halfedges_around_face(sm.halfedge(f), sm)) {
        const Face g = sm.face(sm.opposite(h));
        if (g == SurfaceMesh::null_face()) continue;
        if ((*kind)[g.idx()] == kMembrane) ++membrane_edges;
        if ((*kind)[g.idx()] == kFold) ++fold_edges;
        if ((*kind)[g.idx()] != kSurface || visited[g.idx()]) continue;
        visited[g.idx()] = 1;
        island.push_back(g);
        stack.push_back(g);
      }
    }
    if (island.size() >= kMinPieceFaces || membrane_edges + fold_edges == 0)
      continue;
    const char absorbed = membrane_edges >= fold_edges ? kMembrane : kFold;
    for (Face f : island) (*kind)[f.idx()] = absorbed;
  }
}

// The membrane faces and a reversed copy, sharing the vertices on the
// membrane's border: a closed sheet of zero volume. Where an edge between
// two border vertices crosses the membrane (a chord), four faces would share
// it; the soup conversion splits it and the split is stitched back.
SurfaceMesh TwoSided(const SurfaceMesh& sm, const std::vector<char>& membrane) {
  auto in = [&](Face f) {
    return f != SurfaceMesh::null_face() && membrane[f.idx()] == kMembrane;
  };
  std::vector<Point3> points;
  std::vector<int> top(sm.num_vertices(), -1), bottom(sm.num_vertices(), -1);
  std::vector<std::array<size_t, 3>> polygons;
  auto index = [&](Vertex v, std::vector<int>& map) {
    if (map[v.idx()] < 0) {
      map[v.idx()] = static_cast<int>(points.size());
      points.push_back(sm.point(v));
    }
    return size_t(map[v.idx()]);
  };
  for (Vertex v : sm.vertices()) {
    bool border = false;
    for (Halfedge h : CGAL::halfedges_around_target(v, sm))
      border = border || (in(sm.face(h)) != in(sm.face(sm.opposite(h))));
    if (border) bottom[v.idx()] = static_cast<int>(index(v, top));
  }
  for (Face f : sm.faces()) {
    if (membrane[f.idx()] != kMembrane) continue;
    std::array<Vertex, 3> v;
    int k = 0;
    for (Vertex u : CGAL::vertices_around_face(sm.halfedge(f), sm)) v[k++] = u;
    polygons.push_back({index(v[0], top), index(v[1], top), index(v[2], top)});
    polygons.push_back(
        {index(v[0], bottom), index(v[2], bottom), index(v[1], bottom)});
  }
  // Duplicates vertices where the membrane's border pinches.
  PMP::orient_polygon_soup(points, polygons);
  SurfaceMesh sheet;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, sheet);
  PMP::stitch_borders(sheet);
  // Pinches and chords leave slivers of a few faces (a corner triangle and
  // its copy) as components of their own.
  constexpr size_t kMinSheetFaces = 8;
  PMP::keep_large_connected_components(sheet, kMinSheetFaces);
  sheet.collect_garbage();
  return sheet;
}

// The fold faces, reversed, with vertices of their own: cut off from the
// surface they were folded into, so both openings can be filled.
SurfaceMesh Reversed(const SurfaceMesh& sm, const std::vector<char>& kind) {
  std::vector<Point3> points;
  std::vector<int> map(sm.num_vertices(), -1);
  std::vector<std::array<size_t, 3>> polygons;
  for (Face f : sm.faces()) {
    if (kind[f.idx()] != kFold) continue;
    std::array<size_t, 3> p;
    int k = 0;
    for (Vertex v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      if (map[v.idx()] < 0) {
        map[v.idx()] = static_cast<int>(points.size());
        points.push_back(sm.point(v));
      }
      p[k++] = size_t(map[v.idx()]);
    }
    polygons.push_back({p[0], p[2], p[1]});
  }
  PMP::orient_polygon_soup(points, polygons);
  SurfaceMesh out;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, out);
  // A crumple of a few faces is noise, not a part turned inside out: its
  // opening in the surface is filled like any small hole, and keeping it
  // too (closed by filling its own opening) counted its area three times.
  PMP::keep_large_connected_components(out, kMinPieceFaces);
  out.collect_garbage();
  return out;
}

void FillHoles(double max_hole_mm, SurfaceMesh* sm, CloseStats* stats) {
  FillBoundaryCycles(
      [max_hole_mm](const SurfaceMesh& mesh, Halfedge h) {
        return BoundaryCycleExtent(mesh, h) <= max_hole_mm;
      },
      /*fair=*/true, sm, &stats->holes_filled, &stats->holes_left);
}

}  // namespace

void CloseSurface(const std::set<Point3>& seen_from_behind, double max_hole_mm,
                  SurfaceMesh* sm, CloseStats* stats) {
  *stats = CloseStats();
  sm->collect_garbage();
  if (CGAL::is_closed(*sm) || sm->is_empty()) return;
  std::vector<char> membrane =
      Membranes(*sm, OutsideBehind(*sm), seen_from_behind);
  AbsorbSmallIslands(*sm, &membrane);
  SurfaceMesh sheet, folds;
  std::vector<Face> doomed;
  for (Face f : sm->faces()) {
    if (membrane[f.idx()] == kSurface) continue;
    doomed.push_back(f);
    if (membrane[f.idx()] == kMembrane) {
      ++stats->membrane_faces;
      stats->membrane_area_mm2 += PMP::face_area(f, *sm);
    } else {
      ++stats->fold_faces;
    }
  }
  if (!doomed.empty()) {
    if (stats->membrane_faces > 0) sheet = TwoSided(*sm, membrane);
    if (stats->fold_faces > 0) folds = Reversed(*sm, membrane);
    for (Face f : doomed) CGAL::Euler::remove_face(sm->halfedge(f), *sm);
    PMP::duplicate_non_manifold_vertices(*sm);
    PMP::keep_large_connected_components(*sm, kMinPieceFaces);
    sm->collect_garbage();
    if (!folds.is_empty()) CGAL::copy_face_graph(folds, *sm);
  }
  FillHoles(max_hole_mm, sm, stats);
  if (CGAL::is_closed(*sm) && !sm->is_empty() && !PMP::is_outward_oriented(*sm))
    PMP::reverse_face_orientations(*sm);
  if (!sheet.is_empty()) CGAL::copy_face_graph(sheet, *sm);
  sm->collect_garbage();
}

}  // namespace ento3d::internal
