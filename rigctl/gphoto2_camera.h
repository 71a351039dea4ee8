// A camera over libgphoto2 (gphoto.org: most Canon, Nikon and Sony DSLRs and
// mirrorless bodies by USB): auto-detected or picked by model or port, set
// up with the capture options rig.yaml names where the camera offers them,
// each shot downloaded to raw/ and deleted from the card only once it is
// synced to disk. libgphoto2 stays inside gphoto2_camera.cc.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rigctl/still_camera.h"

namespace ento3d {

struct Gphoto2Options {
  // Camera model as libgphoto2 names it ("Canon EOS 70D"); empty: the only
  // (or first) camera found.
  std::string model;
  // Port ("usb:001,004"); empty: where the model is found.
  std::string port;
  // Capture settings, each as the camera lists it (gphoto2
  // --get-config iso); empty leaves the camera's own setting.
  std::string iso;           // "100"
  std::string shutter;       // "1/10"
  std::string aperture;      // "11"
  std::string image_format;  // "Large Fine JPEG" (stacking reads JPEG)
  // Delete each picture from the card after it is safe on disk.
  bool delete_from_card = true;
};

// A camera libgphoto2 detected.
struct DetectedCamera {
  std::string model;
  std::string port;
};

// Cameras on the USB bus now (empty when none).
std::vector<DetectedCamera> DetectGphoto2Cameras();

// Opens the camera. Throws DeviceError (hard) in one line when none is
// attached or the chosen one is missing, with the camera's own error text.
std::unique_ptr<StillCamera> OpenGphoto2Camera(const Gphoto2Options& options);

}  // namespace ento3d
