// COLMAP 3.8's text model: cameras.txt, images.txt (two lines per image:
// the pose, then the 2D points as "x y point3D_id" triples with -1 for none)
// and points3D.txt; '#' starts a comment line. Doubles are written in their
// shortest form that reads back to the same bits.
#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "colmap_bridge/model_io.h"
#include "colmap_bridge/model_io_internal.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d::internal {
namespace {

void AppendDouble(std::string* out, double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

template <typename T>
void AppendInt(std::string* out, T value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

// One data line split on whitespace, with parse errors that name the file,
// the line and the field.
class LineFields {
 public:
  LineFields(const std::string& source, const std::string& line)
      : source_(source) {
    std::istringstream stream(line);
    std::string field;
    while (stream >> field) fields_.push_back(field);
  }

  size_t size() const { return fields_.size(); }
  bool AtEnd() const { return next_ >= fields_.size(); }
  size_t remaining() const { return fields_.size() - next_; }
  const std::string& source() const { return source_; }

  const std::string& Next(const char* what) {
    Require<FormatError>(!AtEnd(), source_, ": missing ", what);
    return fields_[next_++];
  }

  template <typename T>
  T Integer(const char* what) {
    const std::string& field = Next(what);
    T value{};
    const auto r =
        std::from_chars(field.data(), field.data() + field.size(), value);
    Require<FormatError>(
        r.ec == std::errc() && r.ptr == field.data() + field.size(), source_,
        ": ", what, " \"", field, "\" is not a valid integer in range");
    return value;
  }

  double Double(const char* what) {
    const std::string& field = Next(what);
    double value = 0;
    const char* begin = field.data();
    // from_chars does not accept a leading '+'.
    if (!field.empty() && field[0] == '+') ++begin;
    const auto r = std::from_chars(begin, field.data() + field.size(), value);
    Require<FormatError>(
        r.ec == std::errc() && r.ptr == field.data() + field.size(), source_,
        ": ", what, " \"", field, "\" is not a number");
    // from_chars reads "nan" and "inf"; no field of a model may hold them.
    Require<FormatError>(std::isfinite(value), source_, ": ", what, " \"",
                         field, "\" is not a finite number");
    return value;
  }

  void ExpectEnd() const {
    Require<FormatError>(AtEnd(), source_, ": ", remaining(),
                         " unexpected extra field(s) at the end of the line");
  }

 private:
  std::string source_;
  std::vector<std::string> fields_;
  size_t next_ = 0;
};

std::string Trim(const std::string& line) {
  const size_t begin = line.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return std::string();
  const size_t end = line.find_last_not_of(" \t\r\n");
  return line.substr(begin, end - begin + 1);
}

std::vector<std::string> ReadLines(const fs::path& path) {
  std::vector<std::string> lines;
  std::istringstream stream(ReadFileToString(path));
  std::string line;
  while (std::getline(stream, line)) lines.push_back(Trim(line));
  return lines;
}

bool IsData(const std::string& line) { return !line.empty() && line[0] != '#'; }

std::string LineSource(const fs::path& path, size_t index) {
  return StrCat(path.string(), ":", index + 1);
}

void ReadCameras(const fs::path& path, Reconstruction* reconstruction) {
  const std::vector<std::string> lines = ReadLines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!IsData(lines[i])) continue;
    LineFields fields(LineSource(path, i), lines[i]);
    Camera camera;
    camera.camera_id = fields.Integer<camera_t>("CAMERA_ID");
    const std::string model = fields.Next("MODEL");
    camera.model_id = CameraModelIdFromName(model);
    Require<FormatError>(camera.model_id != CameraModelId::kInvalid,
                         fields.source(), ": camera ", camera.camera_id,
                         ": unknown camera model \"", model, "\"");
    camera.width = fields.Integer<int>("WIDTH");
    camera.height = fields.Integer<int>("HEIGHT");
    const size_t num_params = CameraModelNumParams(camera.model_id);
    Require<FormatError>(fields.remaining() == num_params, fields.source(),
                         ": camera ", camera.camera_id, ": ", model, " takes ",
                         num_params, " parameters, the line has ",
                         fields.remaining());
    for (size_t k = 0; k < num_params; ++k) {
      camera.params.push_back(fields.Double("PARAMS"));
    }
    AddCameraChecked(reconstruction, camera,
                     StrCat(fields.source(), ": camera ", camera.camera_id));
  }
}

void ReadImages(const fs::path& path, Reconstruction* reconstruction) {
  const std::vector<std::string> lines = ReadLines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!IsData(lines[i])) continue;
    LineFields fields(LineSource(path, i), lines[i]);
    Image image;
    image.image_id = fields.Integer<image_t>("IMAGE_ID");
    double q[4];
    for (double& v : q) v = fields.Double("QW QX QY QZ");
    Require<FormatError>(
        std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) > 1e-6,
        fields.source(), ": QW QX QY QZ is the zero quaternion (no rotation)");
    image.cam_from_world.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    for (int k = 0; k < 3; ++k) {
      image.cam_from_world.translation[k] = fields.Double("TX TY TZ");
    }
    image.camera_id = fields.Integer<camera_t>("CAMERA_ID");
    image.name = fields.Next("NAME");
    fields.ExpectEnd();
    const std::string record =
        StrCat(fields.source(), ": image ", image.image_id);
    // The 2D points are on the next line, which is empty for none.
    Require<FormatError>(i + 1 < lines.size(), record,
                         ": the POINTS2D line is missing (truncated file)");
    ++i;
    LineFields points(LineSource(path, i), lines[i]);
    Require<FormatError>(points.size() % 3 == 0, points.source(),
                         ": POINTS2D of image ", image.image_id, " has ",
                         points.size(), " fields, not a multiple of 3");
    while (!points.AtEnd()) {
      Point2D point;
      point.xy.x() = points.Double("X");
      point.xy.y() = points.Double("Y");
      const int64_t id = points.Integer<int64_t>("POINT3D_ID");
      Require<FormatError>(id >= -1, points.source(), ": POINT3D_ID ", id,
                           " is negative (only -1 means none)");
      point.point3D_id =
          id == -1 ? kInvalidPoint3DId : static_cast<point3D_t>(id);
      image.points2D.push_back(point);
    }
    AddImageChecked(reconstruction, image, record);
  }
}

void ReadPoints3D(const fs::path& path, Reconstruction* reconstruction) {
  const std::vector<std::string> lines = ReadLines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (!IsData(lines[i])) continue;
    LineFields fields(LineSource(path, i), lines[i]);
    const point3D_t id = fields.Integer<point3D_t>("POINT3D_ID");
    Point3D point;
    for (int k = 0; k < 3; ++k) point.xyz[k] = fields.Double("X Y Z");
    for (int k = 0; k < 3; ++k) {
      const int value = fields.Integer<int>("R G B");
      Require<FormatError>(value >= 0 && value <= 255, fields.source(),
                           ": 3D point ", id, ": colour ", value,
                           " is outside 0-255");
      point.color[k] = static_cast<uint8_t>(value);
    }
    point.error = fields.Double("ERROR");
    Require<FormatError>(fields.remaining() % 2 == 0, fields.source(),
                         ": 3D point ", id,
                         ": the TRACK has an odd number "
                         "of fields");
    while (!fields.AtEnd()) {
      TrackElement element;
      element.image_id = fields.Integer<image_t>("TRACK IMAGE_ID");
      element.point2D_idx = fields.Integer<point2D_t>("TRACK POINT2D_IDX");
      point.track.push_back(element);
    }
    AddPoint3DChecked(reconstruction, id, point,
                      StrCat(fields.source(), ": 3D point ", id));
  }
}

}  // namespace

Reconstruction ReadModelText(const fs::path& folder) {
  Reconstruction reconstruction;
  ReadCameras(folder / "cameras.txt", &reconstruction);
  ReadImages(folder / "images.txt", &reconstruction);
  ReadPoints3D(folder / "points3D.txt", &reconstruction);
  CheckAssembled(reconstruction, folder);
  return reconstruction;
}

void WriteModelText(const fs::path& folder,
                    const Reconstruction& reconstruction) {
  std::string cameras =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  cameras +=
      StrCat("# Number of cameras: ", reconstruction.cameras().size(), "\n");
  for (const auto& [id, camera] : reconstruction.cameras()) {
    cameras += StrCat(id, " ", camera.ModelName(), " ", camera.width, " ",
                      camera.height);
    for (double p : camera.params) {
      cameras += ' ';
      AppendDouble(&cameras, p);
    }
    cameras += '\n';
  }

  const size_t num_images = reconstruction.images().size();
  size_t num_observations = 0;
  for (const auto& [id, image] : reconstruction.images()) {
    for (const Point2D& p : image.points2D) num_observations += p.HasPoint3D();
  }
  std::string images =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  images += StrCat(
      "# Number of images: ", num_images, ", mean observations per image: ",
      num_images == 0 ? 0.0
                      : static_cast<double>(num_observations) / num_images,
      "\n");
  for (const auto& [id, image] : reconstruction.images()) {
    AppendInt(&images, id);
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    for (double v :
         {q.w(), q.x(), q.y(), q.z(), image.cam_from_world.translation.x(),
          image.cam_from_world.translation.y(),
          image.cam_from_world.translation.z()}) {
      images += ' ';
      AppendDouble(&images, v);
    }
    images += StrCat(" ", image.camera_id, " ", image.name, "\n");
    for (size_t k = 0; k < image.points2D.size(); ++k) {
      const Point2D& point = image.points2D[k];
      if (k > 0) images += ' ';
      AppendDouble(&images, point.xy.x());
      images += ' ';
      AppendDouble(&images, point.xy.y());
      images += ' ';
      if (point.HasPoint3D()) {
        AppendInt(&images, point.point3D_id);
      } else {
        images += "-1";
      }
    }
    images += '\n';
  }

  const size_t num_points = reconstruction.points3D().size();
  std::string points =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, "
      "POINT2D_IDX)\n";
  points += StrCat(
      "# Number of points: ", num_points, ", mean track length: ",
      num_points == 0
          ? 0.0
          : static_cast<double>(reconstruction.NumObservations()) / num_points,
      "\n");
  for (const auto& [id, point] : reconstruction.points3D()) {
    AppendInt(&points, id);
    for (int k = 0; k < 3; ++k) {
      points += ' ';
      AppendDouble(&points, point.xyz[k]);
    }
    for (int k = 0; k < 3; ++k) {
      points += ' ';
      AppendInt(&points, static_cast<int>(point.color[k]));
    }
    points += ' ';
    AppendDouble(&points, point.error);
    for (const TrackElement& element : point.track) {
      points += ' ';
      AppendInt(&points, element.image_id);
      points += ' ';
      AppendInt(&points, element.point2D_idx);
    }
    points += '\n';
  }

  WriteFileAtomically(folder / "cameras.txt", cameras);
  WriteFileAtomically(folder / "images.txt", images);
  WriteFileAtomically(folder / "points3D.txt", points);
}

}  // namespace ento3d::internal
