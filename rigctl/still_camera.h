// What the acquisition needs from the camera: take one picture and put it,
// complete and synced to disk, into raw/. (Named StillCamera: core's Camera
// is the intrinsics model.)
#pragma once

#include <filesystem>
#include <string>

#include "rigctl/motion_controller.h"

namespace ento3d {

// One picture to take.
struct CaptureRequest {
  // Folder to write into (the specimen's raw/).
  std::filesystem::path folder;
  // File name without extension ("t0_p00_s00"); the camera adds its own
  // (".jpg", ".cr2", ".png").
  std::string stem;
  // Where the motors reported they are at the shot (a simulated camera
  // renders from there).
  RigPosition position;
};

class StillCamera {
 public:
  virtual ~StillCamera() = default;
  // Takes the picture and writes folder/stem.ext durably (WriteFileDurably)
  // before it returns; returns the file name (stem.ext). Throws DeviceError
  // (transient for a busy camera, hard otherwise) with the camera's own
  // error text; FileError when the disk fails.
  virtual std::string Capture(const CaptureRequest& request) = 0;
  // A one-line description for logs ("Canon EOS 70D on usb:001,004").
  virtual std::string Describe() const = 0;
};

}  // namespace ento3d
