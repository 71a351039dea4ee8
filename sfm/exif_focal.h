// The focal length in pixels that an image's EXIF states, to start the
// intrinsics of uncalibrated structure from motion (as COLMAP's feature
// extractor does) instead of a guess from the image size.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace ento3d {

struct ExifFocal {
  double focal_px = 0.0;
  double focal_mm = 0.0;  // FocalLength, or the 35 mm equivalent's
  // Which tags gave it: "FocalLength x FocalPlaneXResolution" (the sensor's
  // pixel pitch) or "FocalLengthIn35mmFilm" (over the frame's diagonal).
  std::string source;
};

// Reads the EXIF of `path` (JPEG or TIFF) through libexif. `width` and
// `height` are the image's size as decoded: a focal plane resolution that
// refers to a larger original (PixelXDimension) is scaled down with it.
// nullopt when the file has no EXIF or no tags that fix the focal length.
std::optional<ExifFocal> ReadExifFocal(const std::filesystem::path& path,
                                       int width, int height);

}  // namespace ento3d
