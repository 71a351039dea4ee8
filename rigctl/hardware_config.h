// rig.yaml's `hardware` section (core's loader skips it; rigctl owns it):
// the controller's serial port and axes, the camera, and the run's retry
// policy. Every key is optional; unknown keys are errors naming file:line.
//
//   hardware:
//     serial:  {port: /dev/ttyACM0, baud: 115200, transport: auto}
//     motion:
//       on_connect: unlock           # home | unlock | none
//       tilt: {axis: X, scale: 1}    # GRBL units per degree
//       pan:  {axis: Y, scale: 1}
//       rail: {axis: Z, scale: 1}    # GRBL units per mm
//       boot_wait_ms: 2000
//       reply_timeout_ms: 2000
//       move_timeout_s: 120
//       poll_interval_ms: 50
//       position_tolerance: 0.002    # or half a step, when more
//     camera: {model: "", port: "", iso: "", shutter: "", aperture: "",
//              image_format: "", delete_from_card: true}
//     run: {max_retries: 3, retry_wait_ms: 1000, settle_ms: 300}
#pragma once

#include <filesystem>
#include <string>

#include "rigctl/gphoto2_camera.h"
#include "rigctl/grbl_controller.h"
#include "rigctl/serial_transport.h"

namespace ento3d {

// How the run treats failures.
struct RunPolicy {
  // Attempts after the first for a transient error, per shot.
  int max_retries = 3;
  // Pause before a retry.
  int retry_wait_ms = 1000;
  // Pause after a move before the shot, for the specimen to stop swinging.
  int settle_ms = 300;

  bool Check(std::string* error) const;
};

struct HardwareConfig {
  SerialOptions serial;
  GrblOptions motion;
  Gphoto2Options camera;
  RunPolicy run;

  bool Check(std::string* error) const;  // serial.port may be empty here
};

// The `hardware` section of rig.yaml text (defaults when absent). Throws
// FormatError naming source:line for an unknown key or a wrong type,
// OptionError for a value out of range.
HardwareConfig ParseHardwareConfig(const std::string& yaml,
                                   const std::string& source_name);
// The same from a file; FileError when it cannot be read.
HardwareConfig LoadHardwareConfig(const std::filesystem::path& rig_yaml);

// The `hardware:` section as YAML with a comment on every key, to append to
// a rig.yaml.
std::string HardwareConfigToYaml(const HardwareConfig& config);

}  // namespace ento3d
