#include "core/rig_config_io.h"

#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseRigConfig(yaml, "rig.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RigConfig, EmptyFileMeansDefaults) {
  const RigConfig config = ParseRigConfig("", "rig.yaml");
  EXPECT_EQ(config.camera.width, 2736);
  EXPECT_EQ(config.acquisition.pan_count, 20);
}

TEST(RigConfig, ReadsEveryKindOfValue) {
  const RigConfig config = ParseRigConfig(R"(
camera:
  model: PINHOLE
  width: 640
  height: 480
  focal_length_mm: 60
  pixel_size_mm: 0.02
  principal_point_offset_px: [1.5, -2]
geometry:
  distance_mm: 120.5
  pan_axis_offset_mm: [0.1, 0.2, 0.3]
  rail_step_mm: 0.5
acquisition:
  tilts_deg: [-30, 30]
  pan_count: 12
  pan_step_deg: 30
  focus_slices: 4
  reference_slice: 2
uncertainty:
  rotation_deg: 0.5
pipeline:
  anything: goes here   # owned by another module
)",
                                          "rig.yaml");
  EXPECT_EQ(config.camera.model, "PINHOLE");
  EXPECT_DOUBLE_EQ(config.camera.principal_point_offset_px.y(), -2);
  EXPECT_DOUBLE_EQ(config.geometry.distance_mm, 120.5);
  EXPECT_DOUBLE_EQ(config.geometry.pan_axis_offset_mm.z(), 0.3);
  EXPECT_EQ(config.acquisition.tilts_deg.size(), 2u);
  EXPECT_EQ(config.acquisition.reference_slice, 2);
  EXPECT_DOUBLE_EQ(config.uncertainty.rotation_deg, 0.5);
  EXPECT_DOUBLE_EQ(config.uncertainty.position_mm, 1.0);  // default kept
}

TEST(RigConfig, WrittenYamlReadsBackIdentically) {
  RigConfig config;
  config.camera.model = "RADIAL";
  config.camera.distortion = {-0.01, 0.002};
  config.geometry.camera_rotation_deg = Eigen::Vector3d(0.25, -0.5, 0.125);
  config.geometry.distance_mm = 87.125;
  config.acquisition.tilts_deg = {-40, 10};
  config.camera.focal_length_mm = 65.0 * 1.01;  // not short in decimal
  config.geometry.pan_axis_tilt_deg = Eigen::Vector2d(0.1 + 0.2, 1.0 / 3.0);
  const RigConfig back = ParseRigConfig(RigConfigToYaml(config), "rig.yaml");
  EXPECT_EQ(back.camera.focal_length_mm, config.camera.focal_length_mm);
  EXPECT_EQ(back.geometry.pan_axis_tilt_deg, config.geometry.pan_axis_tilt_deg);
  EXPECT_NE(RigConfigToYaml(config).find("pixel_size_mm: 0.00822 "),
            std::string::npos);
  EXPECT_EQ(RigConfigToYaml(back), RigConfigToYaml(config));
  EXPECT_EQ(back.camera.distortion, config.camera.distortion);
  EXPECT_EQ(PackRigGeometry(back.geometry), PackRigGeometry(config.geometry));
}

TEST(RigConfig, UnknownKeyIsNamedWithItsLine) {
  const std::string error =
      ErrorOf("geometry:\n  distance_mm: 100\n  distanse: 3\n");
  EXPECT_NE(error.find("rig.yaml:3"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown key 'distanse'"), std::string::npos) << error;
  EXPECT_NE(ErrorOf("camra:\n  width: 3\n").find("unknown key 'camra'"),
            std::string::npos);
}

TEST(RigConfig, WrongTypeIsNamed) {
  const std::string error = ErrorOf("camera:\n  width: wide\n");
  EXPECT_NE(error.find("camera.width: expected a whole number, got 'wide'"),
            std::string::npos)
      << error;
  EXPECT_NE(ErrorOf("geometry:\n  pan_axis_offset_mm: [1, 2]\n")
                .find("list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf("acquisition:\n  tilts_deg: 45\n").find("list of numbers"),
            std::string::npos);
}

TEST(RigConfig, OutOfRangeValuesAreNamed) {
  EXPECT_NE(
      ErrorOf("geometry:\n  distance_mm: -150\n").find("geometry.distance_mm"),
      std::string::npos);
  EXPECT_NE(
      ErrorOf("camera:\n  pixel_size_mm: 0\n").find("camera.pixel_size_mm"),
      std::string::npos);
  EXPECT_NE(ErrorOf("camera:\n  model: FANCY\n").find("unknown model 'FANCY'"),
            std::string::npos);
  EXPECT_THROW(ParseRigConfig("geometry:\n  distance_mm: -1\n", "x"),
               OptionError);
}

TEST(RigConfig, SyntaxErrorIsAFormatError) {
  EXPECT_THROW(ParseRigConfig("camera: [unclosed\n", "rig.yaml"), FormatError);
  EXPECT_THROW(ParseRigConfig("- just\n- a list\n", "rig.yaml"), FormatError);
}

TEST(RigConfig, MissingFileIsAFileError) {
  EXPECT_THROW(LoadRigConfig("/nonexistent/rig.yaml"), FileError);
}

TEST(RigConfig, SaveThenLoad) {
  const auto dir = testing::FreshTempDir("rig_config_save");
  RigConfig config;
  config.geometry.distance_mm = 99;
  SaveRigConfig(config, dir / "rig.yaml");
  EXPECT_DOUBLE_EQ(LoadRigConfig(dir / "rig.yaml").geometry.distance_mm, 99);
  EXPECT_EQ(testing::CountFiles(dir), 1u);
}

}  // namespace
}  // namespace ento3d
