#include "synth/surface_sampling.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"
#include "core/split_mix.h"

namespace ento3d {
namespace {

double FaceArea(const TriangleMesh& mesh, size_t f) {
  const Eigen::Vector3i& face = mesh.faces[f];
  const Eigen::Vector3d a = mesh.vertices[face[0]].cast<double>();
  const Eigen::Vector3d b = mesh.vertices[face[1]].cast<double>();
  const Eigen::Vector3d c = mesh.vertices[face[2]].cast<double>();
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace

bool SurfaceSamplingOptions::Check(std::string* error) const {
  if (!(samples_per_mm2 > 0.0) || !std::isfinite(samples_per_mm2)) {
    *error = StrCat("samples_per_mm2 = ", samples_per_mm2,
                    ": must be a positive number");
    return false;
  }
  if (max_samples < 1) {
    *error = StrCat("max_samples = ", max_samples, ": must be at least 1");
    return false;
  }
  return true;
}

Eigen::Vector3f FaceNormal(const TriangleMesh& mesh, int32_t face) {
  const Eigen::Vector3i& f = mesh.faces[face];
  const Eigen::Vector3f n =
      (mesh.vertices[f[1]] - mesh.vertices[f[0]])
          .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]);
  const float norm = n.norm();
  return norm > 0.0f ? Eigen::Vector3f(n / norm) : Eigen::Vector3f::Zero();
}

SurfaceSamples SampleSurface(const TriangleMesh& mesh,
                             const SurfaceSamplingOptions& options) {
  std::string why;
  Require<OptionError>(options.Check(&why), "surface sampling: ", why);
  Require(mesh.IsConsistent(),
          "surface sampling: the mesh has a face index out of range");
  const int64_t n = static_cast<int64_t>(mesh.faces.size());
  std::vector<double> areas(n);
  SurfaceSamples samples;
  for (int64_t f = 0; f < n; ++f) {
    areas[f] = FaceArea(mesh, f);
    samples.area_mm2 += areas[f];
  }
  samples.samples_per_mm2 = options.samples_per_mm2;
  if (samples.area_mm2 * options.samples_per_mm2 > options.max_samples) {
    samples.samples_per_mm2 = options.max_samples / samples.area_mm2;
  }
  // Counts per face first (cheap, serial), then the samples in parallel.
  std::vector<int64_t> offsets(n + 1, 0);
  for (int64_t f = 0; f < n; ++f) {
    const double expected = areas[f] * samples.samples_per_mm2;
    SplitMix64 rng(options.seed * 0x2545f4914f6cdd1dULL + f);
    const double whole = std::floor(expected);
    offsets[f + 1] = offsets[f] + static_cast<int64_t>(whole) +
                     (rng.Uniform() < expected - whole ? 1 : 0);
  }
  samples.points.resize(offsets[n]);
  samples.faces.resize(offsets[n]);
#pragma omp parallel for schedule(dynamic, 1024)
  for (int64_t f = 0; f < n; ++f) {
    SplitMix64 rng(options.seed * 0x2545f4914f6cdd1dULL + f);
    rng.Next();  // the draw used for the count above
    const Eigen::Vector3i& face = mesh.faces[f];
    const Eigen::Vector3d a = mesh.vertices[face[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[face[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[face[2]].cast<double>();
    for (int64_t s = offsets[f]; s < offsets[f + 1]; ++s) {
      // Uniform on the triangle (Osada et al. 2002).
      const double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
      const Eigen::Vector3d p =
          (1.0 - r1) * a + r1 * (1.0 - r2) * b + r1 * r2 * c;
      samples.points[s] = p.cast<float>();
      samples.faces[s] = static_cast<int32_t>(f);
    }
  }
  return samples;
}

}  // namespace ento3d
