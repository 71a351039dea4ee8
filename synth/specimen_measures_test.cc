#include "synth/specimen_measures.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/mesh_topology.h"
#include "synth/scene_shapes.h"

namespace ento3d {
namespace {

TEST(SpecimenMeasuresTest, EllipsoidMatchesItsAnalyticVolumeAndArea) {
  const double r = 2.0;
  const SurfaceMeasure sphere = MeasureSurface(MakeEllipsoidMesh(
      {1, 2, 3}, Eigen::Matrix3d::Identity(), {r, r, r}, 0.002));
  EXPECT_TRUE(sphere.watertight);
  EXPECT_NEAR(sphere.volume_mm3, 4.0 / 3.0 * M_PI * r * r * r, 3e-3 * 33.5);
  EXPECT_NEAR(sphere.area_mm2, 4.0 * M_PI * r * r, 3e-3 * 50.3);
  const SurfaceMeasure ellipsoid = MeasureSurface(MakeEllipsoidMesh(
      {0, 0, 0},
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).matrix(),
      {3, 1, 0.5}, 0.002));
  EXPECT_TRUE(ellipsoid.watertight);
  EXPECT_NEAR(ellipsoid.volume_mm3, 4.0 / 3.0 * M_PI * 3 * 1 * 0.5, 3e-3 * 6.3);
}

TEST(SpecimenMeasuresTest, SlabIsClosedWithItsThickness) {
  // A 4 x 1 mm rectangle, 0.02 mm thick.
  const double length = 4, half_width = 0.5, thickness = 0.02;
  const TriangleMesh slab = MakeSlabMesh(
      {0, 0, 0}, Eigen::Vector3d::UnitX(),
      Eigen::Vector3d(0, 1, 1).normalized(), length,
      [&](double) { return half_width; }, [](double) { return 0.0; }, thickness,
      16, 5);
  const SurfaceMeasure m = MeasureSurface(slab);
  EXPECT_TRUE(m.watertight);
  EXPECT_NEAR(m.volume_mm3, length * 2 * half_width * thickness, 1e-6);
  EXPECT_NEAR(
      m.area_mm2,
      2 * length * 2 * half_width + 2 * (length + 2 * half_width) * thickness,
      1e-5);
  EXPECT_EQ(AnalyzeTopology(slab, true).components, 1u);
}

TEST(SpecimenMeasuresTest, StraightTubeIsACylinderWithACone) {
  // Flat cap at the start; a cone one radius long at the end.
  const double r = 0.1, length = 3;
  const TriangleMesh tube =
      MakeTubeMesh({{0, 0, 0}, {length, 0, 0}}, {r, r}, 0.0005);
  const SurfaceMeasure m = MeasureSurface(tube);
  EXPECT_TRUE(m.watertight);
  const double volume = M_PI * r * r * length + M_PI * r * r * r / 3;
  const double area =
      2 * M_PI * r * length + M_PI * r * r + M_PI * r * r * std::sqrt(2.0);
  EXPECT_NEAR(m.volume_mm3, volume, 0.01 * volume);
  EXPECT_NEAR(m.area_mm2, area, 0.01 * area);
}

TEST(SpecimenMeasuresTest, DefaultSpecimenIsClosedPartByPart) {
  const Specimen specimen = MakeSpecimen({});
  const SpecimenMeasures m = MeasureSpecimen(specimen);
  ASSERT_EQ(m.primitives.size(), specimen.primitives.size());
  for (const PrimitiveMeasure& p : m.primitives) {
    EXPECT_TRUE(p.measure.watertight) << p.name;
    EXPECT_GT(p.measure.volume_mm3, 0) << p.name;
  }
  EXPECT_TRUE(m.total.watertight);
  // Two wings, each about length x width x thickness of membrane.
  const SurfaceMeasure& wings = m.parts[static_cast<int>(SpecimenPart::kWing)];
  EXPECT_NEAR(wings.volume_mm3,
              0.5 * wings.area_mm2 * specimen.options.wing_thickness_mm,
              0.05 * wings.volume_mm3);
  double sum = 0;
  for (int p = 1; p < 5; ++p) sum += m.parts[p].volume_mm3;
  EXPECT_NEAR(sum, m.total.volume_mm3, 1e-9 * sum);
  // The merged mesh is closed too (parts only touch, sharing no edges).
  EXPECT_TRUE(AnalyzeTopology(specimen.Mesh(), true).IsWatertight());
}

}  // namespace
}  // namespace ento3d
