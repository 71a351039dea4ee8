#include "rigctl/hardware_config.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rig_config_io.h"

namespace ento3d {
namespace {

std::string FormatErrorOf(const std::string& yaml) {
  try {
    ParseHardwareConfig(yaml, "rig.yaml");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no FormatError";
}

TEST(HardwareConfigTest, DefaultsWhenTheSectionIsAbsent) {
  const HardwareConfig c = ParseHardwareConfig("camera:\n  width: 640\n", "x");
  EXPECT_EQ(c.serial.baud, 115200);
  EXPECT_EQ(c.motion.tilt.letter, 'X');
  EXPECT_EQ(c.motion.rail.letter, 'Z');
  EXPECT_TRUE(c.camera.delete_from_card);
  EXPECT_EQ(c.run.max_retries, RunPolicy{}.max_retries);
}

TEST(HardwareConfigTest, ReadsEveryKey) {
  const HardwareConfig c = ParseHardwareConfig(
      "hardware:\n"
      "  serial: {port: /dev/ttyACM0, baud: 57600, transport: libserialport}\n"
      "  motion:\n"
      "    on_connect: home\n"
      "    tilt: {axis: y, scale: 2.5}\n"
      "    pan: {axis: Z, scale: -1}\n"
      "    rail: {axis: X, scale: 400}\n"
      "    boot_wait_ms: 100\n"
      "    reply_timeout_ms: 900\n"
      "    move_timeout_s: 30\n"
      "    poll_interval_ms: 20\n"
      "    position_tolerance: 0.01\n"
      "  camera: {model: Canon EOS 70D, port: 'usb:001,004', iso: '100',\n"
      "           shutter: 1/10, aperture: '11', image_format: Large Fine "
      "JPEG,\n"
      "           delete_from_card: false}\n"
      "  run: {max_retries: 5, retry_wait_ms: 10, settle_ms: 0}\n",
      "rig.yaml");
  EXPECT_EQ(c.serial.port, "/dev/ttyACM0");
  EXPECT_EQ(c.serial.baud, 57600);
  EXPECT_EQ(c.serial.transport, "libserialport");
  EXPECT_EQ(c.motion.on_connect, "home");
  EXPECT_EQ(c.motion.tilt.letter, 'Y');
  EXPECT_DOUBLE_EQ(c.motion.tilt.scale, 2.5);
  EXPECT_DOUBLE_EQ(c.motion.pan.scale, -1);
  EXPECT_EQ(c.motion.rail.letter, 'X');
  EXPECT_EQ(c.motion.reply_timeout_ms, 900);
  EXPECT_DOUBLE_EQ(c.motion.move_timeout_s, 30);
  EXPECT_DOUBLE_EQ(c.motion.position_tolerance, 0.01);
  EXPECT_EQ(c.camera.model, "Canon EOS 70D");
  EXPECT_EQ(c.camera.port, "usb:001,004");
  EXPECT_EQ(c.camera.shutter, "1/10");
  EXPECT_EQ(c.camera.image_format, "Large Fine JPEG");
  EXPECT_FALSE(c.camera.delete_from_card);
  EXPECT_EQ(c.run.max_retries, 5);
  EXPECT_EQ(c.run.settle_ms, 0);
}

TEST(HardwareConfigTest, UnknownKeysNameTheFileAndLine) {
  const std::string e = FormatErrorOf(
      "hardware:\n  serial:\n    port: /dev/x\n    baud_rate: 9\n");
  EXPECT_NE(e.find("rig.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("hardware.serial."), std::string::npos) << e;
  EXPECT_NE(e.find("baud_rate"), std::string::npos) << e;
  const std::string top = FormatErrorOf("hardware:\n  cammera: {}\n");
  EXPECT_NE(top.find("rig.yaml:2"), std::string::npos) << top;
  EXPECT_NE(top.find("cammera"), std::string::npos) << top;
  const std::string axis =
      FormatErrorOf("hardware:\n  motion:\n    tilt: {axis: X, steps: 3}\n");
  EXPECT_NE(axis.find("hardware.motion.tilt."), std::string::npos) << axis;
}

TEST(HardwareConfigTest, WrongTypesAndValuesAreErrors) {
  const std::string e = FormatErrorOf("hardware:\n  serial: {baud: fast}\n");
  EXPECT_NE(e.find("baud"), std::string::npos) << e;
  EXPECT_NE(e.find("whole number"), std::string::npos) << e;
  EXPECT_THROW(ParseHardwareConfig(
                   "hardware:\n  motion: {tilt: {axis: X}, pan: {axis: X}}\n",
                   "rig.yaml"),
               OptionError);
  EXPECT_THROW(
      ParseHardwareConfig("hardware:\n  motion: {tilt: {axis: Q}}\n", "r"),
      OptionError);
}

TEST(HardwareConfigTest, WrittenDefaultsReadBackAndCoreAcceptsThem) {
  HardwareConfig c;
  c.serial.port = "/dev/ttyUSB0";
  c.motion.pan = {'Z', -3.0};
  c.motion.rail = {'Y', 1.0};
  c.camera.iso = "200";
  const std::string yaml =
      RigConfigToYaml(RigConfig{}) + HardwareConfigToYaml(c);
  const HardwareConfig back = ParseHardwareConfig(yaml, "rig.yaml");
  EXPECT_EQ(back.serial.port, "/dev/ttyUSB0");
  EXPECT_EQ(back.motion.pan.letter, 'Z');
  EXPECT_DOUBLE_EQ(back.motion.pan.scale, -3.0);
  EXPECT_EQ(back.camera.iso, "200");
  EXPECT_EQ(back.camera.delete_from_card, c.camera.delete_from_card);
  EXPECT_NO_THROW(ParseRigConfig(yaml, "rig.yaml"));
}

}  // namespace
}  // namespace ento3d
