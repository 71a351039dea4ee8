#include "synth/scene_rig.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

struct PoseDifferences {
  double mean_rotation_deg = 0, max_rotation_deg = 0;
  double mean_centre_mm = 0, max_centre_mm = 0;
};

PoseDifferences Compare(const RigModel& a, const RigModel& b) {
  PoseDifferences d;
  for (const RigView& view : a.views()) {
    const Rigid3 pa = a.CamFromWorld(view), pb = b.CamFromWorld(view);
    const double r = RotationDistanceDeg(pa.rotation, pb.rotation);
    const double c = (pa.Centre() - pb.Centre()).norm();
    d.mean_rotation_deg += r / a.views().size();
    d.mean_centre_mm += c / a.views().size();
    d.max_rotation_deg = std::max(d.max_rotation_deg, r);
    d.max_centre_mm = std::max(d.max_centre_mm, c);
  }
  return d;
}

TEST(SynthRigTest, ReferenceProtocolAndFieldOfView) {
  const RigConfig rig = MakeSynthRig({});
  EXPECT_EQ(rig.acquisition.tilts_deg, (std::vector<double>{-45, 0, 45}));
  EXPECT_EQ(rig.acquisition.pan_count, 20);
  EXPECT_DOUBLE_EQ(rig.acquisition.pan_step_deg, 18.0);
  EXPECT_EQ(RigModel(rig).views().size(), 60u);
  // The field of view is the 2736 px camera's at any width.
  for (int width : {160, 640, 2736}) {
    SynthRigOptions o;
    o.width = width;
    o.height = width * 2 / 3;
    const RigConfig r = MakeSynthRig(o);
    EXPECT_NEAR(r.camera.width * r.camera.pixel_size_mm, 2736 * 0.00822, 1e-9);
  }
  // The 15 mm body fills about 43 % of the width.
  const double field =
      rig.geometry.distance_mm / rig.camera.FocalLengthPx() * rig.camera.width;
  EXPECT_NEAR(15.0 / field, 0.43, 0.03);
}

TEST(SynthRigTest, RailStepDefaultsToOneMillimetre) {
  SynthRigOptions o;
  EXPECT_EQ(o.slices, 0);  // from the specimen's depth range
  const RigConfig rig = MakeSynthRig(o);
  EXPECT_DOUBLE_EQ(rig.geometry.rail_step_mm, 1.0);
  EXPECT_EQ(rig.acquisition.focus_slices, 1);  // set later by the sweep
  o.slices = 7;
  EXPECT_EQ(MakeSynthRig(o).acquisition.focus_slices, 7);
}

TEST(SynthRigTest, PerturbationMovesPosesByTheExpectedAmount) {
  const RigConfig nominal = MakeSynthRig({});
  const RigModel nominal_rig(nominal);
  const RigModel unchanged(PerturbRig(nominal, 0.0, 3));
  EXPECT_EQ(Compare(nominal_rig, unchanged).max_centre_mm, 0.0);

  const RigModel one(PerturbRig(nominal, 1.0, 3));
  const PoseDifferences d1 = Compare(nominal_rig, one);
  // About a degree of rotation and a millimetre or two of camera centre.
  EXPECT_GT(d1.mean_rotation_deg, 0.3);
  EXPECT_LT(d1.max_rotation_deg, 3.0);
  EXPECT_GT(d1.mean_centre_mm, 0.5);
  EXPECT_LT(d1.max_centre_mm, 6.0);
  // Focal error between 0.5 % and 1 %.
  const double focal_error =
      std::abs(one.config().camera.focal_length_mm / 65.0 - 1.0);
  EXPECT_GE(focal_error, 0.005);
  EXPECT_LE(focal_error, 0.01);

  // Twice the scale, twice the deviation (small angles: nearly linear).
  const RigModel two(PerturbRig(nominal, 2.0, 3));
  const PoseDifferences d2 = Compare(nominal_rig, two);
  EXPECT_NEAR(d2.mean_rotation_deg / d1.mean_rotation_deg, 2.0, 0.1);
  EXPECT_NEAR(d2.mean_centre_mm / d1.mean_centre_mm, 2.0, 0.1);

  // Seeded.
  const RigModel same(PerturbRig(nominal, 1.0, 3));
  EXPECT_EQ(Compare(one, same).max_centre_mm, 0.0);
  const RigModel other(PerturbRig(nominal, 1.0, 4));
  EXPECT_GT(Compare(one, other).mean_centre_mm, 0.1);
}

TEST(SynthRigTest, CheckRejectsBadOptions) {
  std::string error;
  SynthRigOptions o;
  EXPECT_TRUE(o.Check(&error));
  o.tilt_count = 0;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("views"), std::string::npos);
  o = SynthRigOptions{};
  o.width = 8;
  EXPECT_FALSE(o.Check(&error));
  o = SynthRigOptions{};
  o.slices = -1;
  EXPECT_FALSE(o.Check(&error));
  o = SynthRigOptions{};
  o.rail_step_mm = 0;
  EXPECT_FALSE(o.Check(&error));
  o = SynthRigOptions{};
  o.slices = 40;
  o.rail_step_mm = 2;  // 78 mm of rail at 100 mm distance
  EXPECT_FALSE(o.Check(&error));
  EXPECT_THROW(MakeSynthRig(o), OptionError);
  EXPECT_THROW(PerturbRig(MakeSynthRig({}), -1, 1), OptionError);
}

}  // namespace
}  // namespace ento3d
