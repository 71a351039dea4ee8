// The hybrid surface: Poisson where it explains the points (the body: a
// smooth, closed surface), advancing front where it does not (legs and
// antennae that Poisson shrinks, merges or drops). Points farther than
// hybrid_unexplained_factor spacings from the Poisson surface mark those
// regions; there the Poisson faces are cut out and the advancing-front
// surface of the nearby points takes their place.
#include <algorithm>
#include <random>
#include <vector>

#include "core/mesh_topology.h"
#include "mesh/cloud_search.h"
#include "mesh/surface.h"

namespace ento3d::internal {
namespace {

// Area-weighted samples of the mesh, about one per spacing^2, plus the
// vertices: nearest-sample distances then approximate distances to the
// surface within about half a spacing.
std::vector<Eigen::Vector3f> DenseSamples(const TriangleMesh& mesh,
                                          double spacing) {
  std::vector<Eigen::Vector3f> samples = mesh.vertices;
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  const double per_mm2 = 1.0 / (spacing * spacing);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f& a = mesh.vertices[f[0]];
    const Eigen::Vector3f& b = mesh.vertices[f[1]];
    const Eigen::Vector3f& c = mesh.vertices[f[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const int n = static_cast<int>(area * per_mm2 + uniform(rng));
    for (int k = 0; k < n; ++k) {
      float u = uniform(rng), v = uniform(rng);
      if (u + v > 1.0f) {
        u = 1.0f - u;
        v = 1.0f - v;
      }
      samples.push_back(a + u * (b - a) + v * (c - a));
    }
  }
  return samples;
}

// The cloud restricted to the points whose flag is set.
PointCloud Subset(const PointCloud& cloud, const std::vector<char>& keep) {
  PointCloud out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!keep[i]) continue;
    out.points.push_back(cloud.points[i]);
    if (cloud.HasNormals()) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

}  // namespace

TriangleMesh HybridSurface(const PointCloud& cloud,
                           const SurfaceOptions& options, double spacing,
                           HybridStats* stats) {
  HybridStats s;
  TriangleMesh poisson = PoissonSurface(cloud, options, spacing);
  s.poisson_faces = poisson.faces.size();
  // Which points the Poisson surface leaves out.
  std::vector<int> nearest;
  std::vector<float> distances;
  {
    const CloudSearch surface(DenseSamples(poisson, spacing));
    surface.Nearest(cloud.points, &nearest, &distances);
  }
  const float unexplained = options.hybrid_unexplained_factor * spacing;
  std::vector<Eigen::Vector3f> seeds;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (distances[i] > unexplained) seeds.push_back(cloud.points[i]);
  s.unexplained_points = seeds.size();
  if (seeds.size() < 10) {
    s.faces_cut = TrimFarFaces(cloud, options.trim_factor * spacing, &poisson);
    if (stats) *stats = s;
    return poisson;
  }
  // The thin regions: every point and Poisson vertex near an unexplained
  // point.
  const float region = options.hybrid_region_factor * spacing;
  const CloudSearch seed_search(seeds);
  std::vector<char> thin(cloud.size(), 0);
  seed_search.Nearest(cloud.points, &nearest, &distances);
  for (size_t i = 0; i < cloud.size(); ++i) thin[i] = distances[i] <= region;
  seed_search.Nearest(poisson.vertices, &nearest, &distances);
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& f : poisson.faces) {
    if (distances[f[0]] > region && distances[f[1]] > region &&
        distances[f[2]] > region)
      kept.push_back(f);
  }
  s.faces_cut = poisson.faces.size() - kept.size();
  poisson.faces = std::move(kept);
  RemoveUnusedVertices(&poisson);
  if (options.trim_factor > 0.0 && !poisson.faces.empty())
    s.faces_cut += TrimFarFaces(cloud, options.trim_factor * spacing, &poisson);

  const PointCloud thin_points = Subset(cloud, thin);
  s.thin_points = thin_points.size();
  TriangleMesh front = AdvancingFrontSurface(thin_points, options, spacing);
  OrientComponentsByNormals(thin_points, &front);
  s.front_faces = front.faces.size();
  poisson.Append(front);
  RemoveUnusedVertices(&poisson);
  if (stats) *stats = s;
  return poisson;
}

}  // namespace ento3d::internal
