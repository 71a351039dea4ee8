// COLMAP's dense map format (mvs/mat.h): a text header "width&height&
// channels&" followed by little-endian float32 values, channel planes one
// after another, each row by row (what COLMAP's read_write_dense.py reads
// as a column-major width x height x channels array). Writing per-view depth
// and normal maps this way lets `colmap stereo_fusion` fuse them as a
// second opinion.
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace ento3d {

// Writes a CV_32FC1 or CV_32FC3 map atomically.
void WriteColmapMap(const std::filesystem::path& path, const cv::Mat& map);

// Reads a map written by COLMAP or WriteColmapMap (1 or 3 channels). Throws
// FormatError naming the file when the header or the size is wrong.
cv::Mat ReadColmapMap(const std::filesystem::path& path);

}  // namespace ento3d
