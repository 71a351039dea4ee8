// COLMAP 3.8's binary model: little-endian; each file starts with a uint64
// record count.
//   cameras.bin   uint32 camera_id, int32 model_id, uint64 width, height,
//                 float64 params[model's count]
//   images.bin    uint32 image_id, float64 qw qx qy qz tx ty tz,
//                 uint32 camera_id, name as a NUL-terminated string,
//                 uint64 num_points2D, then (float64 x, y, uint64 point3D_id)
//   points3D.bin  uint64 point3D_id, float64 x y z, uint8 r g b,
//                 float64 error, uint64 track_length, then
//                 (uint32 image_id, uint32 point2D_idx)
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "colmap_bridge/model_io.h"
#include "colmap_bridge/model_io_internal.h"
#include "core/atomic_file.h"
#include "core/error.h"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "COLMAP's binary files are little-endian; add byte swapping");

namespace fs = std::filesystem;

namespace ento3d::internal {
namespace {

// Reads values from a whole file held in memory, with errors that name the
// file, the record being read and the offset.
class BinaryReader {
 public:
  BinaryReader(const fs::path& path)
      : path_(path), data_(ReadFileToString(path)) {}

  void SetRecord(const std::string& record) { record_ = record; }
  const std::string& record() const { return record_; }

  template <typename T>
  T Read(const char* what) {
    T value;
    Need(sizeof(T), what);
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }

  std::string ReadString(const char* what) {
    const size_t end = data_.find('\0', pos_);
    if (end == std::string::npos) {
      throw FormatError(StrCat(path_.string(), ": truncated: ", record_, ": ",
                               what,
                               " has no terminating NUL before the end "
                               "of the file (",
                               data_.size(), " bytes)"));
    }
    std::string value = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return value;
  }

  // A count of records of at least `min_record_bytes` each; rejects counts
  // that cannot fit in the rest of the file before anything is allocated.
  uint64_t ReadCount(const char* what, size_t min_record_bytes) {
    const uint64_t count = Read<uint64_t>(what);
    const uint64_t remaining = data_.size() - pos_;
    if (min_record_bytes > 0 && count > remaining / min_record_bytes) {
      throw FormatError(StrCat(
          path_.string(), ": bad count: ", record_, ": ", what, " is ", count,
          " but only ", remaining, " bytes remain (at least ", min_record_bytes,
          " per entry); the file is truncated or corrupt"));
    }
    return count;
  }

  void ExpectEnd() const {
    if (pos_ != data_.size()) {
      throw FormatError(StrCat(path_.string(), ": ", data_.size() - pos_,
                               " unexpected bytes after the last record (at "
                               "offset ",
                               pos_,
                               "); the count at the start is wrong or "
                               "the file is corrupt"));
    }
  }

  std::string Source() const { return StrCat(path_.string(), ": ", record_); }

 private:
  void Need(size_t bytes, const char* what) const {
    if (data_.size() - pos_ < bytes) {
      throw FormatError(StrCat(path_.string(), ": truncated: ", record_, ": ",
                               what, " needs ", bytes, " bytes at offset ",
                               pos_, " but the file has ", data_.size()));
    }
  }

  fs::path path_;
  std::string data_;
  size_t pos_ = 0;
  std::string record_ = "header";
};

class BinaryWriter {
 public:
  template <typename T>
  void Write(const T& value) {
    data_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void WriteString(const std::string& value) {
    data_.append(value);
    data_.push_back('\0');
  }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

void ReadCameras(const fs::path& path, Reconstruction* reconstruction) {
  BinaryReader in(path);
  // id, model, width, height and at least 3 params.
  const uint64_t count = in.ReadCount("camera count", 4 + 4 + 16 + 24);
  for (uint64_t i = 0; i < count; ++i) {
    in.SetRecord(StrCat("camera ", i + 1, " of ", count));
    Camera camera;
    camera.camera_id = in.Read<uint32_t>("camera_id");
    in.SetRecord(StrCat("camera ", i + 1, " of ", count, " (id ",
                        camera.camera_id, ")"));
    const int32_t model = in.Read<int32_t>("model_id");
    camera.model_id = static_cast<CameraModelId>(model);
    const int num_params = CameraModelNumParams(camera.model_id);
    Require<FormatError>(num_params > 0, in.Source(),
                         ": unknown camera model id ", model,
                         " (ento3d reads ids 0-6: SIMPLE_PINHOLE .. "
                         "FULL_OPENCV)");
    const uint64_t width = in.Read<uint64_t>("width");
    const uint64_t height = in.Read<uint64_t>("height");
    constexpr uint64_t kMaxSide = std::numeric_limits<int>::max();
    Require<FormatError>(width <= kMaxSide && height <= kMaxSide, in.Source(),
                         ": image size ", width, " x ", height,
                         " is out of range");
    camera.width = static_cast<int>(width);
    camera.height = static_cast<int>(height);
    camera.params.resize(num_params);
    for (double& p : camera.params) p = in.Read<double>("params");
    AddCameraChecked(reconstruction, camera, in.Source());
  }
  in.ExpectEnd();
}

void ReadImages(const fs::path& path, Reconstruction* reconstruction) {
  BinaryReader in(path);
  // id, pose, camera id, an empty name's NUL and the point count.
  const uint64_t count = in.ReadCount("image count", 4 + 56 + 4 + 1 + 8);
  for (uint64_t i = 0; i < count; ++i) {
    in.SetRecord(StrCat("image ", i + 1, " of ", count));
    Image image;
    image.image_id = in.Read<uint32_t>("image_id");
    double q[4];
    for (double& v : q) v = in.Read<double>("qvec");
    for (int k = 0; k < 3; ++k) {
      image.cam_from_world.translation[k] = in.Read<double>("tvec");
    }
    const double norm =
        std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    Require<FormatError>(std::isfinite(norm) && norm > 1e-6 &&
                             image.cam_from_world.translation.allFinite(),
                         in.Source(),
                         ": qvec or tvec is not finite, or qvec is the zero "
                         "quaternion");
    // Assigned directly: the Rigid3 constructor would renormalise.
    image.cam_from_world.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    image.camera_id = in.Read<uint32_t>("camera_id");
    image.name = in.ReadString("name");
    in.SetRecord(StrCat("image ", i + 1, " of ", count, " (id ", image.image_id,
                        ", \"", image.name, "\")"));
    const uint64_t num_points2D = in.ReadCount("num_points2D", 24);
    image.points2D.resize(num_points2D);
    for (Point2D& point : image.points2D) {
      point.xy.x() = in.Read<double>("point2D x");
      point.xy.y() = in.Read<double>("point2D y");
      point.point3D_id = in.Read<uint64_t>("point2D point3D_id");
    }
    AddImageChecked(reconstruction, image, in.Source());
  }
  in.ExpectEnd();
}

void ReadPoints3D(const fs::path& path, Reconstruction* reconstruction) {
  BinaryReader in(path);
  const uint64_t count = in.ReadCount("point count", 8 + 24 + 3 + 8 + 8);
  for (uint64_t i = 0; i < count; ++i) {
    in.SetRecord(StrCat("3D point ", i + 1, " of ", count));
    const point3D_t id = in.Read<uint64_t>("point3D_id");
    in.SetRecord(StrCat("3D point ", i + 1, " of ", count, " (id ", id, ")"));
    Point3D point;
    for (int k = 0; k < 3; ++k) point.xyz[k] = in.Read<double>("xyz");
    for (int k = 0; k < 3; ++k) point.color[k] = in.Read<uint8_t>("rgb");
    point.error = in.Read<double>("error");
    const uint64_t track_length = in.ReadCount("track_length", 8);
    point.track.resize(track_length);
    for (TrackElement& element : point.track) {
      element.image_id = in.Read<uint32_t>("track image_id");
      element.point2D_idx = in.Read<uint32_t>("track point2D_idx");
    }
    AddPoint3DChecked(reconstruction, id, point, in.Source());
  }
  in.ExpectEnd();
}

}  // namespace

Reconstruction ReadModelBinary(const fs::path& folder) {
  Reconstruction reconstruction;
  ReadCameras(folder / "cameras.bin", &reconstruction);
  ReadImages(folder / "images.bin", &reconstruction);
  ReadPoints3D(folder / "points3D.bin", &reconstruction);
  CheckAssembled(reconstruction, folder);
  return reconstruction;
}

void WriteModelBinary(const fs::path& folder,
                      const Reconstruction& reconstruction) {
  BinaryWriter cameras;
  cameras.Write<uint64_t>(reconstruction.cameras().size());
  for (const auto& [id, camera] : reconstruction.cameras()) {
    cameras.Write<uint32_t>(id);
    cameras.Write<int32_t>(static_cast<int32_t>(camera.model_id));
    cameras.Write<uint64_t>(static_cast<uint64_t>(camera.width));
    cameras.Write<uint64_t>(static_cast<uint64_t>(camera.height));
    for (double p : camera.params) cameras.Write<double>(p);
  }

  BinaryWriter images;
  images.Write<uint64_t>(reconstruction.images().size());
  for (const auto& [id, image] : reconstruction.images()) {
    images.Write<uint32_t>(id);
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    for (double v : {q.w(), q.x(), q.y(), q.z()}) images.Write<double>(v);
    for (int k = 0; k < 3; ++k) {
      images.Write<double>(image.cam_from_world.translation[k]);
    }
    images.Write<uint32_t>(image.camera_id);
    images.WriteString(image.name);
    images.Write<uint64_t>(image.points2D.size());
    for (const Point2D& point : image.points2D) {
      images.Write<double>(point.xy.x());
      images.Write<double>(point.xy.y());
      images.Write<uint64_t>(point.point3D_id);
    }
  }

  BinaryWriter points;
  points.Write<uint64_t>(reconstruction.points3D().size());
  for (const auto& [id, point] : reconstruction.points3D()) {
    points.Write<uint64_t>(id);
    for (int k = 0; k < 3; ++k) points.Write<double>(point.xyz[k]);
    for (int k = 0; k < 3; ++k) points.Write<uint8_t>(point.color[k]);
    points.Write<double>(point.error);
    points.Write<uint64_t>(point.track.size());
    for (const TrackElement& element : point.track) {
      points.Write<uint32_t>(element.image_id);
      points.Write<uint32_t>(element.point2D_idx);
    }
  }

  WriteFileAtomically(folder / "cameras.bin", cameras.data());
  WriteFileAtomically(folder / "images.bin", images.data());
  WriteFileAtomically(folder / "points3D.bin", points.data());
}

}  // namespace ento3d::internal
