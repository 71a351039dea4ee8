// Image and float-map files. Images go through OpenCV's codecs (PNG, JPEG,
// TIFF, ...); float maps (depth in millimetres, confidences) use PFM, which
// keeps 32-bit floats exactly and which most image tools open.
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace ento3d {

enum class ImageReadMode {
  kColor,      // 8-bit BGR (OpenCV's channel order)
  kGray,       // 8-bit single channel
  kUnchanged,  // as stored (16-bit, alpha, ...)
};

// Throws FileError when the file is missing, FormatError when it cannot be
// decoded; both name the file.
cv::Mat ReadImage(const std::filesystem::path& path,
                  ImageReadMode mode = ImageReadMode::kColor);
// Encodes by extension and writes atomically; throws FileError on failure.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image);

// Single-channel or three-channel CV_32F maps as PFM (rows stored bottom-up
// as the format requires; returned top-down).
cv::Mat ReadFloatMap(const std::filesystem::path& path);
void WriteFloatMap(const std::filesystem::path& path, const cv::Mat& map);

}  // namespace ento3d
