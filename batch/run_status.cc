#include "batch/run_status.h"

#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

std::string FirstLine(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

}  // namespace

const char* RunStateName(RunState state) {
  switch (state) {
    case RunState::kNever:
      return "new";
    case RunState::kRunning:
      return "running";
    case RunState::kDone:
      return "done";
    case RunState::kFailed:
      return "failed";
  }
  return "unknown";
}

RunStatus ReadRunStatus(const fs::path& specimen_folder) {
  const fs::path path = specimen_folder / "logs" / "run.json";
  RunStatus status;
  std::error_code ec;
  if (!fs::exists(path, ec)) return status;
  std::ifstream in(path);
  nlohmann::json json;
  try {
    in >> json;
    const std::string state = json.at("state").get<std::string>();
    if (state == "done") {
      status.state = RunState::kDone;
    } else if (state == "running") {
      status.state = RunState::kRunning;
    } else if (state == "failed") {
      status.state = RunState::kFailed;
    } else {
      throw std::runtime_error(StrCat("unknown state \"", state, "\""));
    }
    if (json.contains("step") && json["step"].is_string())
      status.step = json["step"].get<std::string>();
    if (json.contains("error") && json["error"].is_string())
      status.error = FirstLine(json["error"].get<std::string>());
  } catch (const std::exception& e) {
    status.state = RunState::kFailed;
    status.error = StrCat(path.string(), ": unreadable run record (",
                          FirstLine(e.what()), ")");
  }
  return status;
}

}  // namespace ento3d
