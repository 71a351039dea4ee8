#include "synth/scene_specimen.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "core/error.h"
#include "synth/scene_shapes.h"

namespace ento3d {
namespace {

// Signed volume of a closed mesh: positive when faces point outward.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TEST(SceneShapesTest, SphereStaysWithinTolerance) {
  const double radius = 2.0, tolerance = 0.002;
  const TriangleMesh mesh =
      MakeEllipsoidMesh(Eigen::Vector3d(1, 2, 3), Eigen::Matrix3d::Identity(),
                        Eigen::Vector3d::Constant(radius), tolerance);
  ASSERT_TRUE(mesh.IsConsistent());
  const Eigen::Vector3d centre(1, 2, 3);
  double worst = 0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = mesh.vertices[f[k]].cast<double>();
      EXPECT_NEAR((v - centre).norm(), radius, 1e-5);
      sum += v;
      // Edge midpoints too.
      const Eigen::Vector3d w = mesh.vertices[f[(k + 1) % 3]].cast<double>();
      worst = std::max(worst, radius - ((v + w) / 2 - centre).norm());
    }
    worst = std::max(worst, radius - (sum / 3 - centre).norm());
  }
  EXPECT_LE(worst, tolerance);
  EXPECT_GT(worst, 0.1 * tolerance);  // not absurdly over-tessellated
  EXPECT_NEAR(SignedVolume(mesh), 4.0 / 3.0 * M_PI * 8.0, 0.01 * 33.5);
}

TEST(SceneShapesTest, TubeIsClosedAndOutward) {
  const TriangleMesh tube =
      MakeTubeMesh({{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {3, 3, 1}},
                   {0.2, 0.15, 0.1, 0.05}, 0.002);
  ASSERT_TRUE(tube.IsConsistent());
  EXPECT_GT(SignedVolume(tube), 0);
  // Roughly a tapered tube of ~5 mm and mean radius ~0.13 mm.
  EXPECT_NEAR(SignedVolume(tube), M_PI * 0.13 * 0.13 * 5.0, 0.1);
  EXPECT_THROW(MakeTubeMesh({{0, 0, 0}}, {0.1}, 0.002), OptionError);
}

TEST(SpecimenTest, HasEveryPartWithLabels) {
  const Specimen specimen = MakeSpecimen({});
  const TriangleMesh mesh = specimen.Mesh();
  ASSERT_TRUE(mesh.IsConsistent());
  ASSERT_EQ(mesh.face_labels.size(), mesh.faces.size());
  std::set<int> labels(mesh.face_labels.begin(), mesh.face_labels.end());
  EXPECT_EQ(labels, (std::set<int>{1, 2, 3, 4}));
  int legs = 0, antennae = 0, wings = 0;
  for (const SpecimenPrimitive& p : specimen.primitives) {
    legs += p.part == SpecimenPart::kLeg;
    antennae += p.part == SpecimenPart::kAntenna;
    wings += p.part == SpecimenPart::kWing;
    ASSERT_EQ(p.mesh.normals.size(), p.mesh.vertices.size()) << p.name;
    if (p.part != SpecimenPart::kWing) {
      EXPECT_GT(SignedVolume(p.mesh), 0) << p.name << " faces inward";
    }
  }
  EXPECT_EQ(legs, 6);
  EXPECT_EQ(antennae, 2);
  EXPECT_EQ(wings, 2);
}

TEST(SpecimenTest, BodyHasTheRequestedLengthAndIsCentred) {
  for (double length : {15.0, 6.0}) {
    SpecimenOptions options;
    options.body_length_mm = length;
    options.leg_base_radius_mm = 0.1;
    const Specimen specimen = MakeSpecimen(options);
    Eigen::AlignedBox3f body;
    for (const SpecimenPrimitive& p : specimen.primitives) {
      if (p.part != SpecimenPart::kBody) continue;
      for (const Eigen::Vector3f& v : p.mesh.vertices) body.extend(v);
    }
    EXPECT_NEAR(body.sizes().x(), length, 0.08 * length);
    EXPECT_LT(body.sizes().y(), 0.35 * length);
    EXPECT_LT(std::abs(body.center().x()), 0.05 * length);
    EXPECT_GT(specimen.BoundingRadius(), 0.5 * length);
    EXPECT_LT(specimen.BoundingRadius(), 1.0 * length);
  }
}

TEST(SpecimenTest, LegsAndAntennaeAreThin) {
  const Specimen specimen = MakeSpecimen({});
  for (const SpecimenPrimitive& p : specimen.primitives) {
    if (p.part != SpecimenPart::kLeg && p.part != SpecimenPart::kAntenna) {
      continue;
    }
    Eigen::AlignedBox3f box;
    for (const Eigen::Vector3f& v : p.mesh.vertices) box.extend(v);
    // Long (several mm) but each cross-section small: area / length ~ 2 pi r.
    const double area = p.mesh.SurfaceArea();
    EXPECT_GT(box.sizes().norm(), 4.0) << p.name;
    EXPECT_LT(area, 2 * M_PI * 0.15 * 14.0) << p.name;
  }
}

TEST(SpecimenTest, SeedDeterminesTheShape) {
  SpecimenOptions a, b;
  b.seed = 2;
  const TriangleMesh m1 = MakeSpecimen(a).Mesh();
  const TriangleMesh m2 = MakeSpecimen(a).Mesh();
  const TriangleMesh m3 = MakeSpecimen(b).Mesh();
  ASSERT_EQ(m1.vertices.size(), m2.vertices.size());
  for (size_t i = 0; i < m1.vertices.size(); ++i) {
    ASSERT_EQ(m1.vertices[i], m2.vertices[i]);
  }
  double moved = 0;
  const size_t n = std::min(m1.vertices.size(), m3.vertices.size());
  for (size_t i = 0; i < n; ++i) {
    moved = std::max(moved, (m1.vertices[i] - m3.vertices[i]).norm() * 1.0);
  }
  EXPECT_GT(moved, 0.1);
}

TEST(SpecimenTest, CheckRejectsBadOptions) {
  std::string error;
  EXPECT_TRUE(SpecimenOptions{}.Check(&error));
  SpecimenOptions o;
  o.body_length_mm = -1;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("body_length_mm"), std::string::npos);
  o = SpecimenOptions{};
  o.leg_tip_radius_mm = 0.5;  // thicker than the base
  EXPECT_FALSE(o.Check(&error));
  o = SpecimenOptions{};
  o.antenna_tip_radius_mm = 0;
  EXPECT_FALSE(o.Check(&error));
  o = SpecimenOptions{};
  o.wing_opacity = 1.5;
  EXPECT_FALSE(o.Check(&error));
  o = SpecimenOptions{};
  o.tessellation_tolerance_mm = 0;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THROW(MakeSpecimen(o), OptionError);
}

}  // namespace
}  // namespace ento3d
