#include "core/image_io.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {

cv::Mat ReadImage(const fs::path& path, ImageReadMode mode) {
  std::error_code ec;
  Require<FileError>(fs::exists(path, ec), path.string(), ": no such file");
  Require<FileError>(fs::is_regular_file(path, ec), path.string(),
                     ": not a file");
  int flags = cv::IMREAD_COLOR;
  if (mode == ImageReadMode::kGray) flags = cv::IMREAD_GRAYSCALE;
  if (mode == ImageReadMode::kUnchanged) flags = cv::IMREAD_UNCHANGED;
  cv::Mat image;
  try {
    image = cv::imread(path.string(), flags);
  } catch (const cv::Exception& e) {
    throw FormatError(
        StrCat(path.string(), ": cannot decode image (", e.what(), ")"));
  }
  Require<FormatError>(
      !image.empty(), path.string(),
      ": cannot decode image (corrupt, truncated or not an image)");
  return image;
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  Require(!image.empty(), path.string(), ": refusing to write an empty image");
  WriteAtomically(path, [&](const fs::path& temporary) {
    bool ok = false;
    try {
      ok = cv::imwrite(temporary.string(), image);
    } catch (const cv::Exception& e) {
      throw FileError(
          StrCat(path.string(), ": cannot encode image (", e.what(), ")"));
    }
    Require<FileError>(ok, path.string(), ": cannot write image");
  });
}

cv::Mat ReadFloatMap(const fs::path& path) {
  const std::string bytes = ReadFileToString(path);
  std::istringstream in(bytes);
  std::string magic;
  int width = 0, height = 0;
  double scale = 0;
  in >> magic >> width >> height >> scale;
  Require<FormatError>(in && (magic == "Pf" || magic == "PF"), path.string(),
                       ": not a PFM float map (bad header)");
  Require<FormatError>(
      width > 0 && height > 0 && width < (1 << 16) && height < (1 << 16),
      path.string(), ": bad PFM size ", width, "x", height);
  in.get();  // The single whitespace byte after the header.
  const int channels = magic == "PF" ? 3 : 1;
  const size_t offset = static_cast<size_t>(in.tellg());
  const size_t row_bytes =
      static_cast<size_t>(width) * channels * sizeof(float);
  Require<FormatError>(bytes.size() >= offset + row_bytes * height,
                       path.string(), ": PFM body is short (truncated file)");
  const bool little_endian = scale < 0;
  cv::Mat map(height, width, channels == 3 ? CV_32FC3 : CV_32FC1);
  for (int r = 0; r < height; ++r) {
    // PFM stores rows bottom to top.
    const char* src = bytes.data() + offset + row_bytes * (height - 1 - r);
    std::memcpy(map.ptr(r), src, row_bytes);
    if (!little_endian) {
      unsigned char* p = map.ptr(r);
      for (size_t i = 0; i < row_bytes; i += 4) std::reverse(p + i, p + i + 4);
    }
  }
  return map;
}

void WriteFloatMap(const fs::path& path, const cv::Mat& map) {
  Require(map.depth() == CV_32F && (map.channels() == 1 || map.channels() == 3),
          path.string(), ": float maps must be CV_32FC1 or CV_32FC3");
  std::string out = StrCat(map.channels() == 3 ? "PF" : "Pf", "\n", map.cols,
                           " ", map.rows, "\n-1\n");
  const size_t row_bytes =
      static_cast<size_t>(map.cols) * map.channels() * sizeof(float);
  const size_t header = out.size();
  out.resize(header + row_bytes * map.rows);
  for (int r = 0; r < map.rows; ++r) {
    std::memcpy(&out[header + row_bytes * (map.rows - 1 - r)], map.ptr(r),
                row_bytes);
  }
  WriteFileAtomically(path, out);
}

}  // namespace ento3d
