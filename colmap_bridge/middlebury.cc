#include "colmap_bridge/middlebury.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include "colmap_bridge/image_name.h"
#include "colmap_bridge/projection_matrix.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

double ParseDouble(const std::string& field, const std::string& source) {
  double value = 0;
  const auto r =
      std::from_chars(field.data(), field.data() + field.size(), value);
  Require<FormatError>(r.ec == std::errc() &&
                           r.ptr == field.data() + field.size() &&
                           std::isfinite(value),
                       source, ": \"", field, "\" is not a finite number");
  return value;
}

camera_t FindOrAddCamera(Reconstruction* reconstruction, const Camera& camera,
                         bool share) {
  if (share) {
    for (const auto& [id, existing] : reconstruction->cameras()) {
      if (existing.model_id == camera.model_id &&
          existing.width == camera.width && existing.height == camera.height &&
          existing.params == camera.params) {
        return id;
      }
    }
  }
  Camera added = camera;
  added.camera_id = static_cast<camera_t>(reconstruction->cameras().size() + 1);
  reconstruction->AddCamera(added);
  return added.camera_id;
}

}  // namespace

bool MiddleburyOptions::Check(std::string* error) const {
  if (!(scale > 0) || !std::isfinite(scale)) {
    *error = StrCat("MiddleburyOptions::scale = ", scale, "; must be > 0");
    return false;
  }
  if (width < 0 || height < 0 || (width == 0) != (height == 0)) {
    *error = StrCat("MiddleburyOptions: width ", width, " and height ", height,
                    " must both be positive, or both 0 to read the "
                    "size from the images");
    return false;
  }
  return true;
}

Reconstruction ReadMiddleburyPar(const fs::path& path,
                                 const MiddleburyOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  std::istringstream lines(ReadFileToString(path));
  std::string line;
  size_t line_number = 0;
  int declared = -1;
  Reconstruction reconstruction;
  Eigen::Vector2i size(options.width, options.height);
  while (std::getline(lines, line)) {
    ++line_number;
    const std::string source = StrCat(path.string(), ":", line_number);
    std::istringstream stream(line);
    std::vector<std::string> fields;
    std::string field;
    while (stream >> field) fields.push_back(field);
    if (fields.empty()) continue;
    if (declared < 0) {
      Require<FormatError>(fields.size() == 1, source,
                           ": the first line must be the image count, found ",
                           fields.size(), " fields");
      const double count = ParseDouble(fields[0], source);
      Require<FormatError>(count >= 0 && count == std::floor(count), source,
                           ": bad image count ", fields[0]);
      declared = static_cast<int>(count);
      continue;
    }
    Require<FormatError>(fields.size() == 22, source,
                         ": expected 22 fields "
                         "(name k11..k33 r11..r33 t1 t2 t3), found ",
                         fields.size());
    const std::string& name = fields[0];
    CheckImageName(name, source);
    double v[21];
    for (int i = 0; i < 21; ++i) v[i] = ParseDouble(fields[i + 1], source);
    const Eigen::Matrix3d K =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v);
    const Eigen::Matrix3d R =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v + 9);
    const Eigen::Vector3d t(v[18], v[19], v[20]);
    const double orthogonality =
        (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
    Require<FormatError>(orthogonality < 1e-6 && R.determinant() > 0, source,
                         ": R is not a rotation (|R R^T - I| = ", orthogonality,
                         ", det ", R.determinant(), ")");
    if (size.x() == 0) {
      size = ImageSizeOfFile(path.parent_path() / name);
    }
    const Camera camera =
        PinholeCameraFromK(K, size.x(), size.y(), 1e-12, source);
    Image image;
    image.image_id = static_cast<image_t>(reconstruction.images().size() + 1);
    image.name = name;
    image.camera_id = FindOrAddCamera(&reconstruction, camera,
                                      options.share_identical_cameras);
    image.cam_from_world.rotation = Eigen::Quaterniond(R).normalized();
    image.cam_from_world.translation = options.scale * t;
    Require<FormatError>(
        reconstruction.FindImageByName(name) == kInvalidImageId, source,
        ": image ", name, " is listed twice");
    reconstruction.AddImage(image);
  }
  Require<FormatError>(declared >= 0, path.string(),
                       ": empty file, expected an image count and one line "
                       "per image");
  Require<FormatError>(
      static_cast<int>(reconstruction.images().size()) == declared,
      path.string(), ": the first line declares ", declared, " images but ",
      reconstruction.images().size(), " are listed");
  return reconstruction;
}

}  // namespace ento3d
