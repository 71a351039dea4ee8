#include "colmap_bridge/model_io.h"
#include "colmap_bridge/model_io_internal.h"

#include <vector>

#include "colmap_bridge/image_name.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

const char* const kModelFiles[] = {"cameras", "images", "points3D"};

bool HasAll(const fs::path& folder, const std::string& extension) {
  for (const char* name : kModelFiles) {
    std::error_code ec;
    if (!fs::is_regular_file(folder / (name + extension), ec)) return false;
  }
  return true;
}

// Everything a writer checks before it touches a file.
void CheckWritable(const Reconstruction& reconstruction, ModelFormat format,
                   const fs::path& folder) {
  std::string error;
  Require(reconstruction.Check(&error), folder.string(),
          ": not writing an inconsistent model (", error, ")");
  for (const auto& [id, camera] : reconstruction.cameras()) {
    camera.CheckOrThrow(StrCat(folder.string(), ": camera ", id));
  }
  for (const auto& [id, image] : reconstruction.images()) {
    CheckImageName(image.name, StrCat(folder.string(), ": image ", id));
    if (format == ModelFormat::kText) {
      Require<FormatError>(
          image.name.find_first_of(" \t") == std::string::npos, folder.string(),
          ": image ", id, " name \"", image.name,
          "\" contains whitespace, which COLMAP's text format cannot hold; "
          "write the binary format or rename the image");
    }
  }
}

}  // namespace

std::string ModelFormatName(ModelFormat format) {
  return format == ModelFormat::kText ? "TXT" : "BIN";
}

bool IsModelFolder(const fs::path& folder) {
  return HasAll(folder, ".bin") || HasAll(folder, ".txt");
}

ModelFormat DetectModelFormat(const fs::path& folder) {
  std::error_code ec;
  Require<FileError>(fs::is_directory(folder, ec), folder.string(),
                     ": no such model folder");
  if (HasAll(folder, ".bin")) return ModelFormat::kBinary;
  if (HasAll(folder, ".txt")) return ModelFormat::kText;
  std::string present;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    for (const char* file : kModelFiles) {
      if (name == std::string(file) + ".bin" ||
          name == std::string(file) + ".txt") {
        present += (present.empty() ? "" : ", ") + name;
      }
    }
  }
  throw FileError(StrCat(
      folder.string(),
      ": not a COLMAP model folder: needs cameras, images and points3D as "
      ".bin or as .txt (found: ",
      present.empty() ? "none of them" : present, ")"));
}

Reconstruction ReadModel(const fs::path& folder) {
  return ReadModel(folder, DetectModelFormat(folder));
}

Reconstruction ReadModel(const fs::path& folder, ModelFormat format) {
  return format == ModelFormat::kBinary ? internal::ReadModelBinary(folder)
                                        : internal::ReadModelText(folder);
}

void WriteModel(const fs::path& folder, const Reconstruction& reconstruction,
                ModelFormat format) {
  CheckWritable(reconstruction, format, folder);
  std::error_code ec;
  fs::create_directories(folder, ec);
  Require<FileError>(fs::is_directory(folder, ec), folder.string(),
                     ": cannot create the model folder");
  if (format == ModelFormat::kBinary) {
    internal::WriteModelBinary(folder, reconstruction);
  } else {
    internal::WriteModelText(folder, reconstruction);
  }
}

namespace internal {

void AddCameraChecked(Reconstruction* reconstruction, const Camera& camera,
                      const std::string& source) {
  Require<FormatError>(camera.camera_id != kInvalidCameraId, source,
                       ": invalid camera id");
  Require<FormatError>(!reconstruction->HasCamera(camera.camera_id), source,
                       ": camera id ", camera.camera_id, " appears twice");
  std::string error;
  Require<FormatError>(camera.Check(&error), source, ": ", error);
  reconstruction->AddCamera(camera);
}

void AddImageChecked(Reconstruction* reconstruction, const Image& image,
                     const std::string& source) {
  Require<FormatError>(image.image_id != kInvalidImageId, source,
                       ": invalid image id");
  Require<FormatError>(!reconstruction->HasImage(image.image_id), source,
                       ": image id ", image.image_id, " appears twice");
  CheckImageName(image.name, source);
  Require<FormatError>(reconstruction->HasCamera(image.camera_id), source,
                       ": refers to camera ", image.camera_id,
                       ", which is not in cameras");
  Require<FormatError>(
      reconstruction->FindImageByName(image.name) == kInvalidImageId, source,
      ": image name \"", image.name, "\" appears twice");
  reconstruction->AddImage(image);
}

void AddPoint3DChecked(Reconstruction* reconstruction, point3D_t point3D_id,
                       const Point3D& point, const std::string& source) {
  Require<FormatError>(point3D_id != kInvalidPoint3DId, source,
                       ": invalid 3D point id");
  Require<FormatError>(!reconstruction->HasPoint3D(point3D_id), source,
                       ": 3D point id ", point3D_id, " appears twice");
  for (const TrackElement& element : point.track) {
    Require<FormatError>(reconstruction->HasImage(element.image_id), source,
                         ": track refers to image ", element.image_id,
                         ", which is not in images");
    const Image& image = reconstruction->image(element.image_id);
    Require<FormatError>(element.point2D_idx < image.points2D.size(), source,
                         ": track refers to 2D point ", element.point2D_idx,
                         " of image ", element.image_id, ", which has only ",
                         image.points2D.size());
    Require<FormatError>(
        image.points2D[element.point2D_idx].point3D_id == point3D_id, source,
        ": track says 2D point ", element.point2D_idx, " of image ",
        element.image_id,
        " observes it, but the image links that 2D point "
        "to 3D point ",
        static_cast<int64_t>(image.points2D[element.point2D_idx].point3D_id));
  }
  reconstruction->AddPoint3D(point3D_id, point);
}

void CheckAssembled(const Reconstruction& reconstruction,
                    const fs::path& folder) {
  std::string error;
  Require<FormatError>(reconstruction.Check(&error), folder.string(),
                       ": inconsistent model: ", error);
}

}  // namespace internal
}  // namespace ento3d
