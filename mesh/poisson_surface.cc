// Poisson surface reconstruction (Kazhdan et al.) with CGAL: the implicit
// function is solved on a refined Delaunay triangulation and its zero level
// is meshed by CGAL's Surface_mesher.
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Poisson_reconstruction_function.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/Surface_mesher/Surface_mesher.h>
#include <CGAL/make_surface_mesh.h>
#include <CGAL/version.h>

#include <cctype>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>

#include "core/error.h"
#include "core/logging.h"
#include "mesh/internal/cgal_mesh.h"
#include "mesh/surface.h"

namespace ento3d::internal {
namespace {

using PointWithNormal = std::pair<Point3, Vector3>;
using PoissonFunction = CGAL::Poisson_reconstruction_function<Kernel>;
using MesherTriangulation =
    CGAL::Surface_mesher::Surface_mesh_default_triangulation_3_generator<
        Kernel>::Type;
using Complex =
    CGAL::Surface_mesh_complex_2_in_triangulation_3<MesherTriangulation>;
using ImplicitSurface = CGAL::Implicit_surface_3<Kernel, PoissonFunction>;

}  // namespace

std::string CgalVersion() { return CGAL_VERSION_STR; }

TriangleMesh PoissonSurface(const PointCloud& cloud,
                            const SurfaceOptions& options, double spacing) {
  std::vector<PointWithNormal> points;
  points.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const Eigen::Vector3f& n = cloud.normals[i];
    points.emplace_back(Point3(p.x(), p.y(), p.z()),
                        Vector3(n.x(), n.y(), n.z()));
  }
  PoissonFunction function(
      points.begin(), points.end(),
      CGAL::First_of_pair_property_map<PointWithNormal>(),
      CGAL::Second_of_pair_property_map<PointWithNormal>());
  Require(function.compute_implicit_function(), "Poisson reconstruction of ",
          cloud.size(),
          " points failed (the solver did not converge): check that the "
          "normals are oriented consistently");

  const Point3 inner_point = function.get_inner_point();
  // As CGAL's poisson_surface_reconstruction_delaunay: mesh inside a sphere
  // five times the points' bounding sphere, bisecting to 1/1000 of the
  // approximation distance.
  const double radius =
      std::sqrt(CGAL::to_double(function.bounding_sphere().squared_radius()));
  const double sphere_radius = 5.0 * radius;
  const double dichotomy_error = options.poisson_distance * spacing / 1000.0;
  ImplicitSurface surface(
      function, Kernel::Sphere_3(inner_point, sphere_radius * sphere_radius),
      dichotomy_error / sphere_radius);
  CGAL::Surface_mesh_default_criteria_3<MesherTriangulation> criteria(
      options.poisson_angle_deg, options.poisson_radius * spacing,
      options.poisson_distance * spacing);
  // The mesher seeds its initial points from CGAL's default generator, which
  // is seeded from the clock: fix it so the same cloud gives the same mesh.
  // On dense clouds with thin parts a refinement point can land on an
  // existing vertex (inexact constructions) and the mesher stops ("already
  // inserted on surface"); another seed starts from other points. Seen on
  // the synthetic specimen's true-depth cloud at 1600 px (765 k points),
  // where seeds 0 and 1 both failed.
  constexpr int kSeeds = 3;
  MesherTriangulation triangulation;
  Complex complex(triangulation);
  for (int seed = 0;; ++seed) {
    try {
      CGAL::get_default_random() = CGAL::Random(seed);
      CGAL::make_surface_mesh(complex, surface, criteria,
                              CGAL::Manifold_with_boundary_tag());
      break;
    } catch (const CGAL::Failure_exception& e) {
      std::string why = e.message();  // ends with a newline
      while (!why.empty() &&
             std::isspace(static_cast<unsigned char>(why.back())))
        why.pop_back();
      Require(seed + 1 < kSeeds, "Poisson reconstruction of ", cloud.size(),
              " points: CGAL's surface mesher failed with ", kSeeds, " seeds (",
              why, "); try a larger --voxel or --method advancing-front");
      LogWarning("Poisson surface: CGAL's mesher failed with seed ", seed, " (",
                 why, "); trying seed ", seed + 1);
      complex.clear();
      triangulation.clear();
    }
  }
  Require(triangulation.number_of_vertices() > 0, "Poisson reconstruction of ",
          cloud.size(),
          " points produced no surface: check the normals' orientation");
  SurfaceMesh sm;
  CGAL::facets_in_complex_2_to_triangle_mesh(complex, sm);
  return FromSurfaceMesh(sm);
}

}  // namespace ento3d::internal
