#include "synth/truth_io.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {

const char* SpecimenPartName(SpecimenPart part) {
  switch (part) {
    case SpecimenPart::kBackground:
      return "background";
    case SpecimenPart::kBody:
      return "body";
    case SpecimenPart::kLeg:
      return "legs";
    case SpecimenPart::kAntenna:
      return "antennae";
    case SpecimenPart::kWing:
      return "wings";
  }
  return "unknown";
}

void WritePosesJson(const std::filesystem::path& path,
                    const Reconstruction& truth) {
  nlohmann::json root;
  root["units"] = "mm";
  root["convention"] = "cam_from_world, Hamilton quaternion w x y z";
  root["cameras"] = nlohmann::json::array();
  for (const auto& [id, camera] : truth.cameras()) {
    root["cameras"].push_back({{"camera_id", id},
                               {"model", camera.ModelName()},
                               {"width", camera.width},
                               {"height", camera.height},
                               {"params", camera.params}});
  }
  root["images"] = nlohmann::json::array();
  for (const auto& [id, image] : truth.images()) {
    const Eigen::Quaterniond& q = image.cam_from_world.rotation;
    const Eigen::Vector3d& t = image.cam_from_world.translation;
    root["images"].push_back({{"image_id", id},
                              {"name", image.name},
                              {"camera_id", image.camera_id},
                              {"qvec", {q.w(), q.x(), q.y(), q.z()}},
                              {"tvec", {t.x(), t.y(), t.z()}}});
  }
  WriteFileAtomically(path, root.dump(1) + "\n");
}

Reconstruction ReadPosesJson(const std::filesystem::path& path) {
  const std::string file = path.string();
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(ReadFileToString(path));
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(StrCat(file, ": not valid JSON (", e.what(), ")"));
  }
  Reconstruction truth;
  try {
    for (const auto& c : root.at("cameras")) {
      Camera camera;
      camera.camera_id = c.at("camera_id").get<camera_t>();
      camera.model_id = CameraModelIdFromName(c.at("model").get<std::string>());
      camera.width = c.at("width").get<int>();
      camera.height = c.at("height").get<int>();
      camera.params = c.at("params").get<std::vector<double>>();
      camera.CheckOrThrow(StrCat(file, ": camera ", camera.camera_id));
      truth.AddCamera(camera);
    }
    for (const auto& i : root.at("images")) {
      Image image;
      image.image_id = i.at("image_id").get<image_t>();
      image.name = i.at("name").get<std::string>();
      image.camera_id = i.at("camera_id").get<camera_t>();
      const auto q = i.at("qvec").get<std::vector<double>>();
      const auto t = i.at("tvec").get<std::vector<double>>();
      Require<FormatError>(q.size() == 4 && t.size() == 3, file, ": image ",
                           image.name, ": qvec needs 4 numbers and tvec 3");
      image.cam_from_world = Rigid3(Eigen::Quaterniond(q[0], q[1], q[2], q[3]),
                                    Eigen::Vector3d(t[0], t[1], t[2]));
      truth.AddImage(image);
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(
        StrCat(file, ": missing or wrong field (", e.what(), ")"));
  } catch (const FormatError&) {
    throw;
  } catch (const Error& e) {
    throw FormatError(StrCat(file, ": ", e.what()));
  }
  return truth;
}

}  // namespace ento3d
