// Dispatch, checks and the method-independent steps of surface
// reconstruction: spacing, trimming and outward orientation.
#include "mesh/surface.h"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/progress.h"
#include "mesh/cloud_search.h"

namespace ento3d {
namespace {

constexpr size_t kMinPoints = 10;

}  // namespace

// Advancing front orients components consistently but not necessarily
// outward.
void internal::OrientComponentsByNormals(const PointCloud& cloud,
                                         TriangleMesh* mesh) {
  if (!cloud.HasNormals() || mesh->faces.empty()) return;
  // Components by shared vertices (cheaper than edges and enough here).
  std::vector<int> parent(mesh->vertices.size());
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Eigen::Vector3i& f : mesh->faces) {
    parent[find(f[0])] = find(f[1]);
    parent[find(f[1])] = find(f[2]);
  }
  std::vector<double> vote(mesh->vertices.size(), 0.0);
  for (const Eigen::Vector3i& f : mesh->faces) {
    const Eigen::Vector3f& a = mesh->vertices[f[0]];
    const Eigen::Vector3f n =
        (mesh->vertices[f[1]] - a).cross(mesh->vertices[f[2]] - a);
    const Eigen::Vector3f m =
        cloud.normals[f[0]] + cloud.normals[f[1]] + cloud.normals[f[2]];
    vote[find(f[0])] += n.dot(m);
  }
  for (Eigen::Vector3i& f : mesh->faces) {
    if (vote[find(f[0])] < 0.0) std::swap(f[1], f[2]);
  }
}

std::string SurfaceMethodName(SurfaceMethod method) {
  switch (method) {
    case SurfaceMethod::kPoisson:
      return "poisson";
    case SurfaceMethod::kAdvancingFront:
      return "advancing-front";
    case SurfaceMethod::kHybrid:
      return "hybrid";
  }
  return "?";
}

SurfaceMethod ParseSurfaceMethod(const std::string& name) {
  if (name == "poisson") return SurfaceMethod::kPoisson;
  if (name == "advancing-front" || name == "af")
    return SurfaceMethod::kAdvancingFront;
  if (name == "hybrid") return SurfaceMethod::kHybrid;
  throw OptionError(StrCat("surface method '", name,
                           "' is unknown: use poisson, advancing-front or "
                           "hybrid"));
}

void DescribeOptions(OptionSet<SurfaceOptions>* set) {
  using O = SurfaceOptions;
  set->AddChoice("method", &O::method, {"poisson", "advancing-front", "hybrid"},
                 "poisson (closed, trimmed far from the points), "
                 "advancing-front (interpolating; keeps thin legs thin) or "
                 "hybrid (Poisson body, advancing-front legs and antennae)");
  set->Add("spacing-k", &O::spacing_k,
           "Neighbours defining the average point spacing that scales the "
           "surface criteria")
      .AtLeast(1);
  set->Add("poisson-angle-deg", &O::poisson_angle_deg,
           "Poisson: smallest triangle angle, degrees (the mesher may not "
           "terminate above 30)")
      .Above(0)
      .AtMost(30);
  set->Add("poisson-radius", &O::poisson_radius,
           "Poisson: largest triangle size, in point spacings (smaller: finer "
           "mesh, finer colours)")
      .Above(0);
  set->Add("poisson-distance", &O::poisson_distance,
           "Poisson: surface approximation error, in point spacings")
      .Above(0);
  set->Add("trim", &O::trim_factor,
           "Poisson: remove faces farther than this many point spacings from "
           "the cloud (0: keep all)")
      .AtLeast(0);
  set->Add("af-radius-ratio-bound", &O::af_radius_ratio_bound,
           "Advancing front: radius-ratio bound of candidate triangles")
      .Above(0);
  set->Add("af-beta", &O::af_beta,
           "Advancing front: largest dihedral angle between neighbouring "
           "triangles, radians")
      .Above(0)
      .Below(M_PI);
  set->Add("af-max-edge", &O::af_max_edge_factor,
           "Advancing front: longest triangle edge, in point spacings (0: no "
           "limit; larger bridges gaps between legs)")
      .AtLeast(0);
  set->Add("af-stop-after", &O::af_stop_after_small_components,
           "Advancing front: stop seeding new pieces after this many in a row "
           "stayed under af-small-component-fraction of the largest (noise "
           "islands; 0: seed until nothing is left)")
      .AtLeast(0);
  set->Add("af-small-component-fraction", &O::af_small_component_fraction,
           "Advancing front: share of the largest piece's faces under which "
           "a new piece is small")
      .AtLeast(0)
      .Below(1);
  set->Add("hybrid-unexplained-factor", &O::hybrid_unexplained_factor,
           "Hybrid: point spacings from the Poisson surface beyond which a "
           "point is unexplained")
      .Above(0);
  set->Add("hybrid-region-factor", &O::hybrid_region_factor,
           "Hybrid: point spacings around unexplained points re-meshed by "
           "advancing front (at least hybrid-unexplained-factor)")
      .Above(0);
}

bool SurfaceOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (hybrid_region_factor < hybrid_unexplained_factor) {
    *error = StrCat("hybrid-unexplained-factor = ", hybrid_unexplained_factor,
                    ", hybrid-region-factor = ", hybrid_region_factor,
                    ": need hybrid-unexplained-factor <= "
                    "hybrid-region-factor");
    return false;
  }
  return true;
}

std::string SurfaceSummary::Report() const {
  return StrCat(
      "surface (", method, "): ", input_points, " points, spacing ", spacing_mm,
      " mm -> ", vertices, " vertices, ", faces, " faces",
      faces_trimmed > 0 ? StrCat(" (", faces_trimmed, " of ", faces_before_trim,
                                 " trimmed far from the points)")
                        : std::string(),
      front_faces > 0
          ? StrCat("; ", unexplained_points,
                   " points off the Poisson surface, ", front_points,
                   " re-meshed by advancing front into ", front_faces, " faces")
          : std::string(),
      " (", FormatDuration(seconds), ")");
}

size_t internal::TrimFarFaces(const PointCloud& cloud, double max_distance,
                              TriangleMesh* mesh) {
  const CloudSearch search(cloud.points);
  std::vector<int> nearest;
  std::vector<float> distances;
  search.Nearest(mesh->vertices, &nearest, &distances);
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(mesh->faces.size());
  for (const Eigen::Vector3i& f : mesh->faces) {
    if (distances[f[0]] <= max_distance && distances[f[1]] <= max_distance &&
        distances[f[2]] <= max_distance) {
      kept.push_back(f);
    }
  }
  const size_t removed = mesh->faces.size() - kept.size();
  mesh->faces = std::move(kept);
  mesh->face_labels.clear();
  RemoveUnusedVertices(mesh);
  return removed;
}

TriangleMesh ReconstructSurface(const PointCloud& cloud,
                                const SurfaceOptions& options,
                                SurfaceSummary* summary,
                                const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(cloud.IsConsistent(), source,
          ": attribute lengths differ from the point count");
  Require(cloud.size() >= kMinPoints, source, ": has ", cloud.size(),
          " points; a surface needs at least ", kMinPoints,
          " (is it the right file? was everything removed as outliers?)");
  for (size_t i = 0; i < cloud.size(); ++i) {
    Require(cloud.points[i].allFinite(), source, ": point ", i,
            " has a non-finite coordinate; run the clean-up first");
  }
  if (options.method != SurfaceMethod::kAdvancingFront) {
    Require(cloud.HasNormals(), source,
            ": has no normals, which Poisson reconstruction needs; run the "
            "clean-up (it estimates them) or use advancing-front");
  }
  SurfaceSummary s;
  s.method = SurfaceMethodName(options.method);
  s.input_points = cloud.size();
  const CloudSearch search(cloud.points);
  s.spacing_mm = search.AverageSpacing(options.spacing_k);
  Require(s.spacing_mm > 0.0, source,
          ": all points coincide (average spacing 0)");
  TriangleMesh mesh;
  if (options.method == SurfaceMethod::kPoisson) {
    mesh = internal::PoissonSurface(cloud, options, s.spacing_mm);
    s.faces_before_trim = mesh.faces.size();
    if (options.trim_factor > 0.0) {
      s.faces_trimmed = internal::TrimFarFaces(
          cloud, options.trim_factor * s.spacing_mm, &mesh);
    }
  } else if (options.method == SurfaceMethod::kHybrid) {
    internal::HybridStats stats;
    mesh = internal::HybridSurface(cloud, options, s.spacing_mm, &stats);
    s.faces_before_trim = stats.poisson_faces + stats.front_faces;
    s.faces_trimmed = stats.faces_cut;
    s.unexplained_points = stats.unexplained_points;
    s.front_points = stats.thin_points;
    s.front_faces = stats.front_faces;
  } else {
    mesh = internal::AdvancingFrontSurface(cloud, options, s.spacing_mm);
    s.faces_before_trim = mesh.faces.size();
    internal::OrientComponentsByNormals(cloud, &mesh);
    // The cloud's normals tell the repair which side each point was seen
    // from (membranes are seen from both).
    if (cloud.HasNormals()) mesh.normals = cloud.normals;
    RemoveUnusedVertices(&mesh);
  }
  Require(!mesh.faces.empty(), "surface reconstruction of ", source, " (",
          cloud.size(), " points) produced no faces",
          options.method == SurfaceMethod::kPoisson
              ? "; try a larger trim factor or check the normals"
              : "; the points may be too sparse or noisy");
  s.vertices = mesh.vertices.size();
  s.faces = mesh.faces.size();
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (summary) *summary = s;
  return mesh;
}

}  // namespace ento3d
