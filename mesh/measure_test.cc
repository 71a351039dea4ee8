#include "mesh/mesh_measure.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

TEST(Measure, UnitCube) {
  const MeshMeasurements m = MeasureMesh(testing::BoxMesh({1, 1, 1}));
  EXPECT_NEAR(m.area_mm2, 6.0, 1e-9);
  ASSERT_TRUE(m.has_volume) << m.volume_note;
  EXPECT_NEAR(m.volume_mm3, 1.0, 1e-9);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.axis_lengths[k], 1.0, 1e-9);
  EXPECT_NEAR((m.bbox_max - m.bbox_min).norm(), std::sqrt(3.0), 1e-9);
  EXPECT_NE(m.Table().find("6.0000"), std::string::npos) << m.Table();
  EXPECT_NE(m.Json().find("\"volume_mm3\": 1.0"), std::string::npos)
      << m.Json();
}

TEST(Measure, RotatedBoxPrincipalAxes) {
  TriangleMesh box = testing::BoxMesh({3, 2, 1});
  const Eigen::Matrix3f rotation =
      Eigen::AngleAxisf(0.7f, Eigen::Vector3f(1, 2, 3).normalized())
          .toRotationMatrix();
  for (Eigen::Vector3f& v : box.vertices)
    v = rotation * v + Eigen::Vector3f(5, -2, 1);
  const MeshMeasurements m = MeasureMesh(box);
  EXPECT_NEAR(m.axis_lengths[0], 3.0, 1e-4);
  EXPECT_NEAR(m.axis_lengths[1], 2.0, 1e-4);
  EXPECT_NEAR(m.axis_lengths[2], 1.0, 1e-4);
  EXPECT_NEAR(std::abs(m.axes.col(0).dot(rotation.col(0).cast<double>())), 1.0,
              1e-5);
  EXPECT_NEAR(m.area_mm2, 22.0, 1e-4);
  EXPECT_NEAR(m.volume_mm3, 6.0, 1e-4);
}

TEST(Measure, OpenMeshHasNoVolume) {
  TriangleMesh open = testing::BoxMesh({1, 1, 1});
  open.faces.pop_back();
  open.faces.pop_back();
  const MeshMeasurements m = MeasureMesh(open);
  EXPECT_FALSE(m.has_volume);
  EXPECT_NE(m.volume_note.find("open"), std::string::npos);
  EXPECT_NEAR(m.area_mm2, 5.0, 1e-9);
  EXPECT_NE(m.Json().find("\"volume_mm3\": null"), std::string::npos);
  EXPECT_NE(m.Table().find("none: open"), std::string::npos);
}

TEST(Measure, InconsistentOrientationHasNoVolume) {
  TriangleMesh mesh = testing::BoxMesh({1, 1, 1});
  std::swap(mesh.faces[0][1], mesh.faces[0][2]);
  const MeshMeasurements m = MeasureMesh(mesh);
  EXPECT_FALSE(m.has_volume);
  EXPECT_NE(m.volume_note.find("oriented"), std::string::npos);
}

TEST(Measure, IcosphereVolumeConverges) {
  const MeshMeasurements m = MeasureMesh(testing::IcoSphere(5, 2.0f));
  ASSERT_TRUE(m.has_volume);
  EXPECT_NEAR(m.volume_mm3, 4.0 / 3.0 * M_PI * 8.0, 0.005 * 33.5);
  EXPECT_NEAR(m.axis_lengths[0], 4.0, 0.01);
}

TEST(Measure, BadInputGivesClearErrors) {
  EXPECT_THROW(MeasureMesh(TriangleMesh{}), Error);
  TriangleMesh fin = testing::BoxMesh({1, 1, 1});
  fin.vertices.push_back({0.5f, 0.5f, 3.0f});
  fin.faces.emplace_back(0, 1, 8);  // a third face on edge 0-1
  try {
    MeasureMesh(fin, "fin.ply");
    FAIL() << "no error for a non-manifold mesh";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fin.ply: is not manifold"),
              std::string::npos)
        << e.what();
  }
  TriangleMesh nan = testing::BoxMesh({1, 1, 1});
  nan.vertices[0].x() = std::nanf("");
  EXPECT_THROW(MeasureMesh(nan), Error);
}

}  // namespace
}  // namespace ento3d
