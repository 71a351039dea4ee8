#include "core/rig_model.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/reconstruction.h"

namespace ento3d {
namespace {

// f = 50 mm, μ = 0.01 mm -> 5000 px; 1000 x 800 -> principal point (500, 400).
RigConfig HandRig() {
  RigConfig config;
  config.camera.model = "SIMPLE_PINHOLE";
  config.camera.width = 1000;
  config.camera.height = 800;
  config.camera.focal_length_mm = 50.0;
  config.camera.pixel_size_mm = 0.01;
  config.geometry.distance_mm = 100.0;
  return config;
}

Eigen::Vector2d ProjectWith(const RigModel& rig, double tilt, double pan,
                            const Eigen::Vector3d& point, double slice = 0) {
  Eigen::Vector2d xy;
  EXPECT_TRUE(rig.MakeCamera().Project(
      rig.CamFromWorld(tilt, pan, slice) * point, &xy));
  return xy;
}

TEST(RigModel, ProjectsHandComputedPointsAtZeroTilt) {
  const RigModel rig(HandRig());
  // Camera at (100, 0, 0) looking at the origin, image x along +y, up = +z.
  EXPECT_NEAR(
      (ProjectWith(rig, 0, 0, {0, 0, 0}) - Eigen::Vector2d(500, 400)).norm(), 0,
      1e-9);
  EXPECT_NEAR(
      (ProjectWith(rig, 0, 0, {0, 1, 0}) - Eigen::Vector2d(550, 400)).norm(), 0,
      1e-9);
  EXPECT_NEAR(
      (ProjectWith(rig, 0, 0, {0, 0, 2}) - Eigen::Vector2d(500, 300)).norm(), 0,
      1e-9);
  // Pan 90: camera at (0, 100, 0); image right is world -x.
  EXPECT_NEAR(
      (ProjectWith(rig, 0, 90, {-1, 0, 0}) - Eigen::Vector2d(550, 400)).norm(),
      0, 1e-9);
  // A point 10 mm toward the camera: magnified by 100 / 90.
  EXPECT_NEAR((ProjectWith(rig, 0, 0, {10, 1, 0}) -
               Eigen::Vector2d(500 + 5000.0 / 90, 400))
                  .norm(),
              0, 1e-9);
}

TEST(RigModel, ProjectsHandComputedPointAtTilt45) {
  const RigModel rig(HandRig());
  // Camera at 100 (cos45, 0, sin45); the point (0, 0, 1) is 1 mm up the pan
  // axis: depth d - sin45, image offset -cos45 (up) -> y = 400 - 5000 c/(d -
  // s).
  const double s = std::sqrt(0.5);
  const Eigen::Vector2d xy = ProjectWith(rig, 45, 0, {0, 0, 1});
  EXPECT_NEAR(xy.x(), 500, 1e-9);
  EXPECT_NEAR(xy.y(), 400 - 5000 * s / (100 - s), 1e-9);
  // From below (tilt -45) image up still points toward +z, so the point is
  // again above the centre, now at depth d + sin45.
  const Eigen::Vector2d low = ProjectWith(rig, -45, 0, {0, 0, 1});
  EXPECT_NEAR(low.y(), 400 - 5000 * s / (100 + s), 1e-9);
}

TEST(RigModel, NominalPoseMatchesPaperFormula) {
  const RigModel rig(HandRig());
  for (double tilt : {-45.0, 0.0, 30.0, 45.0}) {
    for (double pan = 0; pan < 360; pan += 18) {
      const Rigid3 pose = rig.CamFromWorld(tilt, pan, 0);
      const double phi = tilt * M_PI / 180, theta = pan * M_PI / 180;
      const Eigen::Vector3d v(std::cos(phi) * std::cos(theta),
                              std::cos(phi) * std::sin(theta), std::sin(phi));
      // t = -R d v, i.e. the centre is d v, and the camera looks at the origin.
      EXPECT_NEAR((pose.translation + pose.rotation * (100.0 * v)).norm(), 0,
                  1e-9);
      EXPECT_NEAR((pose.Centre() - 100.0 * v).norm(), 0, 1e-9);
      EXPECT_NEAR(
          (pose * Eigen::Vector3d::Zero() - Eigen::Vector3d(0, 0, 100)).norm(),
          0, 1e-9);
    }
  }
}

TEST(RigModel, FocusSlicesMoveTheCameraAlongTheRail) {
  RigConfig config = HandRig();
  config.geometry.rail_step_mm = 1.5;
  const RigModel rig(config);
  for (int slice = 0; slice < 5; ++slice) {
    EXPECT_NEAR(rig.CamFromWorld(45, 36, slice).Centre().norm(),
                100 - 1.5 * slice, 1e-9);
  }
}

TEST(RigModel, DeviationsAreParameters) {
  RigConfig config = HandRig();
  config.geometry.pan_zero_offset_deg = 5.0;
  const RigModel shifted(config);
  const RigModel nominal(HandRig());
  // A pan zero offset is the same as commanding a larger pan.
  const Rigid3 a = shifted.CamFromWorld(45, 10, 0),
               b = nominal.CamFromWorld(45, 15, 0);
  EXPECT_NEAR(RotationDistanceDeg(a.rotation, b.rotation), 0, 1e-9);
  EXPECT_NEAR((a.translation - b.translation).norm(), 0, 1e-9);

  // A pan-axis offset moves the rotation centre: the world origin projects
  // off the principal point by the offset's magnification.
  config = HandRig();
  config.geometry.pan_axis_offset_mm = Eigen::Vector3d(0, 0.3, 0);
  const Eigen::Vector2d xy = ProjectWith(RigModel(config), 0, 0, {0, 0, 0});
  EXPECT_NEAR(xy.x(), 500 + 5000 * 0.3 / 100, 1e-9);

  // A camera roll rotates the image about the principal point.
  config = HandRig();
  config.geometry.camera_rotation_deg = Eigen::Vector3d(0, 0, 90);
  const Eigen::Vector2d rolled = ProjectWith(RigModel(config), 0, 0, {0, 1, 0});
  EXPECT_NEAR((rolled - Eigen::Vector2d(500, 450)).norm(), 0, 1e-9);
}

TEST(RigModel, PackUnpackRoundTrip) {
  RigGeometry g;
  g.distance_mm = 123;
  g.pan_axis_tilt_deg = {0.1, -0.2};
  g.camera_offset_mm = {0.5, 0.25};
  g.rail_direction_deg = {1, 2};
  const RigGeometry back = UnpackRigGeometry(PackRigGeometry(g));
  EXPECT_EQ(PackRigGeometry(back), PackRigGeometry(g));
  EXPECT_STREQ(RigGeometryParamName(kRigPanAxisOffsetZ),
               "pan_axis_offset_mm.z");
}

TEST(RigModel, ViewPlanIsTheReferenceProtocol) {
  const RigModel rig{RigConfig{}};
  ASSERT_EQ(rig.views().size(), 60u);
  EXPECT_EQ(rig.views()[0].name, "t0_p00");
  EXPECT_EQ(rig.views()[21].name, "t1_p01");
  EXPECT_DOUBLE_EQ(rig.views()[21].pan_deg, 18.0);
  EXPECT_DOUBLE_EQ(rig.views()[59].tilt_deg, 45.0);
  const Reconstruction reconstruction = rig.MakeReconstruction(0);
  EXPECT_EQ(reconstruction.images().size(), 60u);
  EXPECT_EQ(reconstruction.image(1).name, "t0_p00.png");
  // Reference rig: 65 mm / 0.00822 mm = 7907.5 px.
  EXPECT_NEAR(rig.MakeCamera().FocalLengthX(), 65.0 / 0.00822, 1e-9);
}

TEST(RigModel, RejectsImpossibleRigs) {
  RigConfig config = HandRig();
  config.geometry.distance_mm = -5;
  EXPECT_THROW(RigModel{config}, OptionError);
  config = HandRig();
  config.camera.pixel_size_mm = 0;
  EXPECT_THROW(RigModel{config}, OptionError);
  config = HandRig();
  config.acquisition.focus_slices =
      200;  // 199 mm of rail past a 100 mm distance
  std::string error;
  EXPECT_FALSE(config.Check(&error));
  EXPECT_NE(error.find("rail_step_mm"), std::string::npos);
}

}  // namespace
}  // namespace ento3d
