// Surface reconstruction from an oriented cloud (CGAL): Poisson (default),
// trimmed where it strays from the points; advancing front, which
// interpolates the points and keeps thin parts (legs, antennae) thin; or a
// hybrid of the two (Poisson body, advancing-front thin parts).
#pragma once

#include <string>

#include "core/option_set.h"
#include "core/point_cloud.h"

namespace ento3d {

enum class SurfaceMethod {
  kPoisson,         // smooth, closed; trimmed far from the points
  kAdvancingFront,  // interpolating; keeps thin tubes; may be open
  kHybrid,          // Poisson where it explains the points, else front
};

// "poisson" / "advancing-front" / "hybrid"; ParseSurfaceMethod throws
// OptionError.
std::string SurfaceMethodName(SurfaceMethod method);
SurfaceMethod ParseSurfaceMethod(const std::string& name);

struct SurfaceOptions {
  // Advancing front by default: closer to the truth than Poisson, keeps every
  // leg and antenna, and is faster (docs/tuning.md: SurfaceOptions::method).
  SurfaceMethod method = SurfaceMethod::kAdvancingFront;
  // Neighbours defining the average spacing that scales the criteria below.
  int spacing_k = 6;
  // Poisson meshing criteria (CGAL Surface_mesher): minimum triangle angle
  // in degrees, maximum triangle radius and maximum distance to the implicit
  // surface, both in multiples of the average spacing.
  double poisson_angle_deg = 20.0;
  double poisson_radius = 30.0;
  double poisson_distance = 0.25;
  // Trimming: Poisson faces with a vertex farther than trim_factor * spacing
  // from every input point are removed (bubbles over gaps, fattened legs);
  // 0 keeps the whole closed surface.
  double trim_factor = 3.0;
  // Advancing front: the radius-ratio bound of candidate triangles and the
  // maximum dihedral angle (radians) between neighbouring triangles.
  double af_radius_ratio_bound = 5.0;
  double af_beta = 0.52;
  // Advancing front: triangles with an edge longer than this multiple of the
  // spacing are not created (0 = no limit); keeps gaps open, so noisy
  // clouds get no webs between legs.
  double af_max_edge_factor = 5.0;
  // Advancing front: seeding of new components stops once this many in a
  // row grew fewer faces than af_small_component_fraction of the largest
  // (noise islands, removed by the repair anyway; 0 = seed until no
  // triangle is left). CGAL scans the whole triangulation for each seed
  // (docs/tuning.md: SurfaceOptions::af_stop_after_small_components).
  int af_stop_after_small_components = 30;
  double af_small_component_fraction = 0.01;
  // Hybrid: points farther than this many spacings from the Poisson surface
  // are "unexplained" (a leg Poisson shrank or dropped); Poisson faces and
  // points within hybrid_region_factor spacings of them are re-meshed by
  // advancing front.
  double hybrid_unexplained_factor = 3.0;
  double hybrid_region_factor = 6.0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the surface flags of `ento3d
// mesh` and their ranges.
void DescribeOptions(OptionSet<SurfaceOptions>* set);

struct SurfaceSummary {
  std::string method;
  size_t input_points = 0;
  double spacing_mm = 0.0;
  size_t faces_before_trim = 0;
  size_t faces_trimmed = 0;
  // Hybrid only: points Poisson left out, points and faces re-meshed by
  // advancing front.
  size_t unexplained_points = 0;
  size_t front_points = 0;
  size_t front_faces = 0;
  size_t vertices = 0;
  size_t faces = 0;
  double seconds = 0.0;
  std::string Report() const;
};

// Throws Error naming `source` when the cloud is too small (< 10 points),
// has non-finite coordinates or (for Poisson) no normals, and when the
// reconstruction produces no surface.
TriangleMesh ReconstructSurface(const PointCloud& cloud,
                                const SurfaceOptions& options,
                                SurfaceSummary* summary,
                                const std::string& source = "the point cloud");

namespace internal {
// The method-specific halves (poisson_surface.cc, advancing_front_surface.cc).
TriangleMesh PoissonSurface(const PointCloud& cloud,
                            const SurfaceOptions& options, double spacing);
TriangleMesh AdvancingFrontSurface(const PointCloud& cloud,
                                   const SurfaceOptions& options,
                                   double spacing);
// Removes faces with a vertex farther than `max_distance` from the cloud,
// and then unused vertices; returns the number of faces removed.
size_t TrimFarFaces(const PointCloud& cloud, double max_distance,
                    TriangleMesh* mesh);
// Flips each face-connected component of `mesh` (whose vertices are the
// cloud's points) whose faces disagree with the cloud's normals.
void OrientComponentsByNormals(const PointCloud& cloud, TriangleMesh* mesh);

struct HybridStats {
  size_t poisson_faces = 0;       // before cutting
  size_t faces_cut = 0;           // Poisson faces replaced or trimmed
  size_t unexplained_points = 0;  // far from the Poisson surface
  size_t thin_points = 0;         // re-meshed by advancing front
  size_t front_faces = 0;
};
TriangleMesh HybridSurface(const PointCloud& cloud,
                           const SurfaceOptions& options, double spacing,
                           HybridStats* stats);
std::string CgalVersion();
}  // namespace internal

}  // namespace ento3d
