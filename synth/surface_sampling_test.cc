#include "synth/surface_sampling.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/test_meshes.h"
#include "synth/mesh_distance.h"

namespace ento3d {
namespace {

TEST(SampleSurface, CountFollowsAreaAndDensityAndPointsLieOnTheSurface) {
  const TriangleMesh cube = testing::MakeCube(2.0);  // area 24 mm^2
  SurfaceSamplingOptions options;
  options.samples_per_mm2 = 500;
  const SurfaceSamples samples = SampleSurface(cube, options);
  EXPECT_NEAR(samples.area_mm2, 24.0, 1e-9);
  EXPECT_NEAR(static_cast<double>(samples.points.size()), 12000.0, 12.0);
  const TriangleBvh bvh(cube);
  for (size_t i = 0; i < samples.points.size(); i += 97) {
    EXPECT_LT(bvh.Closest(samples.points[i].cast<double>()).distance, 1e-6);
  }
}

TEST(SampleSurface, IsUniformOverFacesOfEqualArea) {
  SurfaceSamplingOptions options;
  options.samples_per_mm2 = 6000;
  const SurfaceSamples samples = SampleSurface(testing::MakeCube(1.0), options);
  // 6000 per cube side (two faces each); and within one side,
  // half of them in each half of the square.
  std::vector<int> per_side(6, 0);
  int left_half_of_top = 0;
  for (size_t i = 0; i < samples.points.size(); ++i) {
    ++per_side[samples.faces[i] / 2];
    if (samples.faces[i] / 2 == 1 && samples.points[i].x() < 0)
      ++left_half_of_top;
  }
  for (const int n : per_side) EXPECT_NEAR(n, 6000, 300);
  EXPECT_NEAR(left_half_of_top, per_side[1] / 2, 200);
}

TEST(SampleSurface, SameSeedSameSamplesAndTheCapLowersTheDensity) {
  SurfaceSamplingOptions options;
  options.samples_per_mm2 = 100;
  const TriangleMesh cube = testing::MakeCube(1.0);
  const SurfaceSamples a = SampleSurface(cube, options);
  const SurfaceSamples b = SampleSurface(cube, options);
  EXPECT_EQ(a.points, b.points);
  options.seed = 2;
  EXPECT_NE(SampleSurface(cube, options).points, a.points);
  options.max_samples = 60;
  const SurfaceSamples capped = SampleSurface(cube, options);
  EXPECT_NEAR(capped.samples_per_mm2, 10.0, 1e-9);
  EXPECT_NEAR(static_cast<double>(capped.points.size()), 60.0, 6.0);
}

TEST(SampleSurface, RejectsBadOptions) {
  SurfaceSamplingOptions options;
  options.samples_per_mm2 = 0;
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("samples_per_mm2"), std::string::npos);
  EXPECT_THROW(SampleSurface(testing::MakeCube(), options), OptionError);
}

}  // namespace
}  // namespace ento3d
