#include "colmap_bridge/dtu.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "colmap_bridge/npz.h"
#include "colmap_bridge/projection_matrix.h"
#include "core/error.h"
#include "core/image_files.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

Eigen::Matrix4d Matrix4(const NpyArray& array, const std::string& source) {
  Require<FormatError>(array.shape == std::vector<size_t>({4, 4}), source,
                       ": expected a 4x4 matrix");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = array.values[4 * r + c];
  }
  Require<FormatError>(m.allFinite(), source, ": holds non-finite values");
  return m;
}

std::vector<std::string> SortedImageFiles(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    if (HasImageExtension(entry.path())) {
      names.push_back(entry.path().filename().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

fs::path DefaultImagesDir(const fs::path& npz_path) {
  for (const char* name : {"image", "images"}) {
    const fs::path dir = npz_path.parent_path() / name;
    std::error_code ec;
    if (fs::is_directory(dir, ec)) return dir;
  }
  return fs::path();
}

}  // namespace

bool DtuOptions::Check(std::string* error) const {
  if (width < 0 || height < 0 || (width == 0) != (height == 0)) {
    *error = StrCat("DtuOptions: width ", width, " and height ", height,
                    " must both be positive, or both 0 to read the size "
                    "from the images");
    return false;
  }
  if (!(max_skew_ratio >= 0)) {
    *error = StrCat("DtuOptions::max_skew_ratio = ", max_skew_ratio,
                    "; must be >= 0");
    return false;
  }
  return true;
}

Reconstruction ReadDtuCameras(const fs::path& npz_path,
                              const DtuOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const std::map<std::string, NpyArray> arrays = ReadNpz(npz_path);
  size_t num_views = 0;
  while (arrays.count(StrCat("world_mat_", num_views))) ++num_views;
  Require<FormatError>(num_views > 0, npz_path.string(),
                       ": no world_mat_0 entry; not a DTU/IDR camera file");

  const fs::path images_dir = options.images_dir.empty()
                                  ? DefaultImagesDir(npz_path)
                                  : options.images_dir;
  std::vector<std::string> names;
  if (!images_dir.empty()) {
    names = SortedImageFiles(images_dir);
    Require<FormatError>(names.size() == num_views, images_dir.string(),
                         ": holds ", names.size(), " images but ",
                         npz_path.string(), " has ", num_views,
                         " cameras; give the matching image folder");
  } else {
    Require<OptionError>(options.width > 0, npz_path.string(),
                         ": no image folder beside it; give the image size");
    for (size_t i = 0; i < num_views; ++i) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06zu.png", i);
      names.push_back(name);
    }
  }
  Eigen::Vector2i size(options.width, options.height);
  if (size.x() == 0) size = ImageSizeOfFile(images_dir / names[0]);

  Reconstruction reconstruction;
  for (size_t i = 0; i < num_views; ++i) {
    const std::string key = StrCat("world_mat_", i);
    const std::string source = StrCat(npz_path.string(), ": ", key);
    const Eigen::Matrix4d world_mat = Matrix4(arrays.at(key), source);
    Eigen::Matrix4d P4 = world_mat;
    if (options.unit_sphere) {
      const std::string scale_key = StrCat("scale_mat_", i);
      Require<FormatError>(arrays.count(scale_key) > 0, npz_path.string(),
                           ": has no ", scale_key, " for --unit-sphere");
      P4 = world_mat * Matrix4(arrays.at(scale_key),
                               StrCat(npz_path.string(), ": ", scale_key));
    }
    const DecomposedProjection d = DecomposeProjectionMatrix(P4.topRows<3>());
    // The float32 file leaves a rounding skew, which PINHOLE drops; a real
    // skew above max_skew_ratio is an error.
    Camera camera = PinholeCameraFromK(d.K, size.x(), size.y(),
                                       options.max_skew_ratio, source);
    camera.camera_id = static_cast<camera_t>(i + 1);
    reconstruction.AddCamera(camera);
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    image.name = names[i];
    image.camera_id = camera.camera_id;
    image.cam_from_world = d.cam_from_world;
    reconstruction.AddImage(image);
  }
  return reconstruction;
}

}  // namespace ento3d
