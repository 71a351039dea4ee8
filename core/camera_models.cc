#include "core/camera_models.h"

namespace ento3d {

CameraModelId CameraModelIdFromName(const std::string& name) {
  CameraModelId found = CameraModelId::kInvalid;
  for (int id = 0; id <= static_cast<int>(CameraModelId::kFullOpenCV); ++id) {
    VisitCameraModel(static_cast<CameraModelId>(id), [&](auto model) {
      if (name == decltype(model)::kName) found = decltype(model)::kId;
    });
  }
  return found;
}

std::string CameraModelName(CameraModelId id) {
  std::string name = "UNKNOWN";
  VisitCameraModel(id, [&](auto model) { name = decltype(model)::kName; });
  return name;
}

int CameraModelNumParams(CameraModelId id) {
  int count = -1;
  VisitCameraModel(id,
                   [&](auto model) { count = decltype(model)::kNumParams; });
  return count;
}

std::vector<std::string> SupportedCameraModelNames() {
  std::vector<std::string> names;
  for (int id = 0; id <= static_cast<int>(CameraModelId::kFullOpenCV); ++id) {
    names.push_back(CameraModelName(static_cast<CameraModelId>(id)));
  }
  return names;
}

}  // namespace ento3d
