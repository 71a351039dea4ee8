// Uniform, area-weighted random samples of a triangle mesh's surface, as the
// completeness half of the cloud and mesh metrics needs. Deterministic for a
// seed, whatever the thread count: each face draws from its own generator.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/point_cloud.h"

namespace ento3d {

struct SurfaceSamplingOptions {
  // Expected samples per square millimetre (0.001 mm^2 each by default,
  // i.e. about 0.03 mm apart: finer than the default threshold of 0.05 mm).
  double samples_per_mm2 = 1000.0;
  // Upper bound on the total; the density is lowered to respect it.
  int64_t max_samples = 20'000'000;
  // Seed of the per-face generators.
  uint64_t seed = 1;

  bool Check(std::string* error) const;
};

struct SurfaceSamples {
  std::vector<Eigen::Vector3f> points;  // on the surface, millimetres
  std::vector<int32_t> faces;           // the face each sample lies on
  double area_mm2 = 0.0;                // total surface area
  double samples_per_mm2 = 0.0;         // density actually used
};

// Throws OptionError for bad options and Error for an inconsistent mesh.
// Each face gets floor(area * density) samples plus one more with
// probability equal to the remainder, so counts are exact in expectation.
SurfaceSamples SampleSurface(const TriangleMesh& mesh,
                             const SurfaceSamplingOptions& options);

// Unit normal of a face (zero for a degenerate face), counter-clockwise.
Eigen::Vector3f FaceNormal(const TriangleMesh& mesh, int32_t face);

}  // namespace ento3d
