#include "core/rigid3.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

Rigid3 SomePose() {
  return Rigid3(Eigen::Quaterniond(Eigen::AngleAxisd(
                    0.3, Eigen::Vector3d(1, 2, 3).normalized())),
                Eigen::Vector3d(4, -5, 60));
}

TEST(Rigid3, InverseComposesToIdentity) {
  const Rigid3 pose = SomePose();
  const Rigid3 identity = pose * pose.Inverse();
  EXPECT_NEAR(identity.translation.norm(), 0.0, 1e-12);
  EXPECT_NEAR(
      RotationDistanceDeg(identity.rotation, Eigen::Quaterniond::Identity()),
      0.0, 1e-9);
}

TEST(Rigid3, CentreMapsToCameraOrigin) {
  const Rigid3 cam_from_world = SomePose();
  EXPECT_NEAR((cam_from_world * cam_from_world.Centre()).norm(), 0.0, 1e-12);
}

TEST(Rigid3, CompositionAppliesRightFirst) {
  const Rigid3 a = SomePose();
  const Rigid3 b(
      Eigen::Quaterniond(Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(1, 0, 0));
  const Eigen::Vector3d x(0.5, 0.25, -2);
  EXPECT_NEAR(((a * b) * x - a * (b * x)).norm(), 0.0, 1e-12);
}

TEST(Rigid3, MatrixRoundTrip) {
  const Rigid3 pose = SomePose();
  const Rigid3 back = Rigid3::FromMatrix(pose.ToMatrix());
  EXPECT_NEAR((back.translation - pose.translation).norm(), 0.0, 1e-12);
  EXPECT_NEAR(RotationDistanceDeg(back.rotation, pose.rotation), 0.0, 1e-9);
}

TEST(RotationDistance, KnownAngle) {
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond b(
      Eigen::AngleAxisd(0.1 + M_PI / 180.0, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(RotationDistanceDeg(a, b), 1.0, 1e-9);
}

TEST(Sim3, EstimateRecoversKnownTransform) {
  Sim3 truth;
  truth.scale = 2.5;
  truth.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()));
  truth.translation = Eigen::Vector3d(10, -3, 2);
  Eigen::Matrix3Xd source(3, 6), target(3, 6);
  source << 0, 1, 0, 0, 2, -1,  //
      0, 0, 1, 0, 3, 0.5,       //
      0, 0, 0, 1, -1, 2;
  for (int i = 0; i < 6; ++i)
    target.col(i) = truth * Eigen::Vector3d(source.col(i));
  const Sim3 estimate = Sim3::Estimate(source, target);
  EXPECT_NEAR(estimate.scale, 2.5, 1e-9);
  EXPECT_NEAR(RotationDistanceDeg(estimate.rotation, truth.rotation), 0.0,
              1e-7);
  EXPECT_NEAR((estimate.translation - truth.translation).norm(), 0.0, 1e-9);
  const Sim3 inverse = estimate.Inverse();
  EXPECT_NEAR((inverse * (estimate * Eigen::Vector3d(1, 2, 3)) -
               Eigen::Vector3d(1, 2, 3))
                  .norm(),
              0.0, 1e-9);
}

TEST(Sim3, TransformPoseKeepsProjections) {
  // A point and a camera moved by the same similarity: the point lands at the
  // same normalised image coordinates.
  Sim3 sim3;
  sim3.scale = 0.001;  // millimetres -> metres
  sim3.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  sim3.translation = Eigen::Vector3d(0.1, 0.2, 0.3);
  const Rigid3 cam_from_a = SomePose();
  const Eigen::Vector3d x_a(1, 2, 3);
  const Eigen::Vector3d in_cam_a = cam_from_a * x_a;
  const Eigen::Vector3d in_cam_b =
      sim3.TransformPose(cam_from_a) * (sim3 * x_a);
  EXPECT_NEAR(
      (in_cam_a.head<2>() / in_cam_a.z() - in_cam_b.head<2>() / in_cam_b.z())
          .norm(),
      0, 1e-12);
  EXPECT_NEAR(in_cam_b.norm(), 0.001 * in_cam_a.norm(), 1e-12);
}

TEST(Sim3, EstimateRejectsTooFewPoints) {
  Eigen::Matrix3Xd two(3, 2);
  two.setRandom();
  EXPECT_THROW(Sim3::Estimate(two, two), Error);
}

}  // namespace
}  // namespace ento3d
