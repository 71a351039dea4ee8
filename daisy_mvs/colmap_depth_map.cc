#include "daisy_mvs/colmap_depth_map.h"

#include <cstring>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {

void WriteColmapMap(const std::filesystem::path& path, const cv::Mat& map) {
  Require(map.depth() == CV_32F && (map.channels() == 1 || map.channels() == 3),
          "WriteColmapMap: ", path.string(), " needs a CV_32FC1 or C3 map");
  static_assert(sizeof(float) == 4, "float32 expected");
  const int channels = map.channels();
  std::string contents = StrCat(map.cols, "&", map.rows, "&", channels, "&");
  const size_t header = contents.size();
  contents.resize(header + map.total() * channels * sizeof(float));
  std::vector<cv::Mat> planes;
  cv::split(map, planes);
  char* out = contents.data() + header;
  for (const cv::Mat& plane : planes) {
    for (int r = 0; r < plane.rows; ++r) {
      // x86 and ARM are little-endian, as COLMAP writes.
      std::memcpy(out, plane.ptr<float>(r), plane.cols * sizeof(float));
      out += plane.cols * sizeof(float);
    }
  }
  WriteFileAtomically(path, contents);
}

cv::Mat ReadColmapMap(const std::filesystem::path& path) {
  const std::string contents = ReadFileToString(path);
  std::istringstream in(contents);
  long width = 0, height = 0, channels = 0;
  char a = 0, b = 0, c = 0;
  in >> width >> a >> height >> b >> channels >> c;
  Require<FormatError>(
      in && a == '&' && b == '&' && c == '&' && width > 0 && height > 0 &&
          (channels == 1 || channels == 3),
      path.string(),
      ": not a COLMAP dense map (expected a \"width&height&channels&\" "
      "header with 1 or 3 channels)");
  const size_t header = static_cast<size_t>(in.tellg());
  const size_t bytes = width * height * channels * sizeof(float);
  Require<FormatError>(contents.size() == header + bytes, path.string(), ": ",
                       contents.size() - header, " data bytes, expected ",
                       bytes, " for ", width, "x", height, "x", channels);
  std::vector<cv::Mat> planes;
  const char* data = contents.data() + header;
  for (long k = 0; k < channels; ++k) {
    cv::Mat plane(height, width, CV_32F);
    std::memcpy(plane.data, data + k * width * height * sizeof(float),
                width * height * sizeof(float));
    planes.push_back(plane);
  }
  cv::Mat map;
  cv::merge(planes, map);
  return map;
}

}  // namespace ento3d
