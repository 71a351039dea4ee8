#include "daisy_mvs/view_depth_store.h"

#include <cstdint>
#include <cstdio>
#include <sstream>
#include <system_error>
#include <utility>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/logging.h"

namespace ento3d {
namespace {

// 64-bit FNV-1a: a fast digest to notice changed inputs (not a defence
// against a deliberate collision).
class Digest {
 public:
  void Add(const void* data, size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) {
      hash_ ^= p[i];
      hash_ *= 1099511628211ull;
    }
  }
  void Add(const std::string& text) { Add(text.data(), text.size()); }
  void Add(double value) { Add(&value, sizeof value); }
  void Add(const cv::Mat& image) {
    const int size[3] = {image.rows, image.cols, image.type()};
    Add(size, sizeof size);
    for (int y = 0; y < image.rows; ++y)
      Add(image.ptr(y), image.cols * image.elemSize());
  }
  std::string Hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx",
                  static_cast<unsigned long long>(hash_));
    return text;
  }

 private:
  uint64_t hash_ = 14695981039346656037ull;
};

}  // namespace

ViewDepthStore::ViewDepthStore(std::filesystem::path folder)
    : folder_(std::move(folder)) {}

std::optional<ViewDepth> ViewDepthStore::Load(const std::string& name,
                                              const std::string& key) const {
  const std::filesystem::path key_path = folder_ / (name + ".key");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(key_path, ec)) return std::nullopt;
  try {
    std::istringstream in(ReadFileToString(key_path));
    std::string stored_key;
    int stride = 0;
    if (!(in >> stored_key >> stride) || stored_key != key || stride < 1)
      return std::nullopt;
    ViewDepth depth;
    depth.stride = stride;
    depth.depth = ReadFloatMap(folder_ / (name + ".depth.pfm"));
    depth.confidence = ReadFloatMap(folder_ / (name + ".confidence.pfm"));
    Require<FormatError>(depth.depth.size() == depth.confidence.size(),
                         (folder_ / name).string(),
                         ": depth and confidence maps differ in size");
    return depth;
  } catch (const Error& e) {
    LogWarning(e.what(), "; matching view ", name, " again");
    return std::nullopt;
  }
}

void ViewDepthStore::Save(const std::string& name, const std::string& key,
                          const ViewDepth& depth) const {
  WriteFloatMap(folder_ / (name + ".depth.pfm"), depth.depth);
  WriteFloatMap(folder_ / (name + ".confidence.pfm"), depth.confidence);
  WriteFileAtomically(folder_ / (name + ".key"),
                      StrCat(key, " ", depth.stride, "\n"));
}

std::string ViewDepthKey(const std::vector<MvsView>& views, int view,
                         const std::vector<int>& neighbours,
                         const DaisyMvsOptions& options,
                         const BoundingSphere& sphere) {
  Digest digest;
  digest.Add(options.MatchingFingerprint());
  for (int k = 0; k < 3; ++k) digest.Add(sphere.centre[k]);
  digest.Add(sphere.radius);
  std::vector<int> involved = {view};
  involved.insert(involved.end(), neighbours.begin(), neighbours.end());
  for (int i : involved) {
    const MvsView& v = views[i];
    digest.Add(v.name);
    digest.Add(v.gray);
    digest.Add(v.mask);
    const int model = static_cast<int>(v.camera.model_id);
    digest.Add(&model, sizeof model);
    for (double p : v.camera.params) digest.Add(p);
    const Rigid3& pose = v.cam_from_world;
    for (double c : {pose.rotation.w(), pose.rotation.x(), pose.rotation.y(),
                     pose.rotation.z()})
      digest.Add(c);
    for (int k = 0; k < 3; ++k) digest.Add(pose.translation[k]);
  }
  return digest.Hex();
}

}  // namespace ento3d
