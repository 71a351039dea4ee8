// The Middlebury multi-view stereo calibration format (templeRing, dino*):
// one line per image, "name k11..k33 r11..r33 t1 t2 t3" after a first line
// with the image count, with P = K [R | t] and the world in metres. K is
// kept as given (the files' pixel convention, not shifted by COLMAP's half
// pixel), so that the model reproduces the given P exactly.
#pragma once

#include <filesystem>
#include <string>

#include "core/reconstruction.h"

namespace ento3d {

struct MiddleburyOptions {
  // Multiplies world coordinates (1000 turns the files' metres into
  // millimetres, ento3d's unit).
  double scale = 1.0;
  // Image size in pixels; 0 reads it from the first image beside the file.
  int width = 0;
  int height = 0;
  // One camera for all images whose intrinsics are identical (else one per
  // image).
  bool share_identical_cameras = true;

  bool Check(std::string* error) const;
};

// One PINHOLE camera per distinct K and one image per line (ids from 1 in
// file order), no points. Throws FileError / FormatError naming the file
// and the line.
Reconstruction ReadMiddleburyPar(const std::filesystem::path& path,
                                 const MiddleburyOptions& options = {});

}  // namespace ento3d
