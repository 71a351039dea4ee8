#include "pipeline/run_state.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

namespace ento3d {

StepState* RunState::Find(const std::string& name) {
  for (StepState& step : steps)
    if (step.name == name) return &step;
  return nullptr;
}

std::string RunStateToJson(const RunState& state) {
  ordered_json steps = ordered_json::object();
  for (const StepState& step : state.steps) {
    ordered_json entry = {{"state", step.state}, {"seconds", step.seconds}};
    if (!step.reason.empty()) entry["reason"] = step.reason;
    steps[step.name] = entry;
  }
  const ordered_json out = {{"state", state.state},
                            {"step", state.step},
                            {"error", state.error},
                            {"seconds", state.seconds},
                            {"steps", steps}};
  return out.dump(1) + "\n";
}

RunState RunStateFromJson(const std::string& text, const std::string& source) {
  try {
    const ordered_json in = ordered_json::parse(text);
    RunState state;
    state.state = in.at("state").get<std::string>();
    state.step = in.at("step").get<std::string>();
    state.error = in.at("error").get<std::string>();
    state.seconds = in.value("seconds", 0.0);
    for (const auto& [name, value] : in.at("steps").items()) {
      StepState step;
      step.name = name;
      step.state = value.at("state").get<std::string>();
      step.seconds = value.at("seconds").get<double>();
      step.reason = value.value("reason", "");
      state.steps.push_back(step);
    }
    return state;
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(
        StrCat(source, ": not an ento3d run state (", e.what(), ")"));
  }
}

fs::path RunStatePath(const fs::path& folder) {
  return folder / "logs" / "run.json";
}

void WriteRunState(const fs::path& folder, const RunState& state) {
  WriteFileAtomically(RunStatePath(folder), RunStateToJson(state));
}

}  // namespace ento3d
