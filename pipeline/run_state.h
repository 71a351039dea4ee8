// FOLDER/logs/run.json: where `ento3d run` stands, rewritten atomically at
// every step change so that another program (the Slurm batch runner, a
// person with `cat`) can follow it:
//   {"state": "running|done|failed", "step": "densify", "error": "...",
//    "steps": {"stack": {"state": "done|skipped|running|failed|pending|
//              not needed", "seconds": 1.2}, ...}}
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ento3d {

struct StepState {
  std::string name;
  std::string state =
      "pending";         // pending|running|done|skipped|failed|not needed
  std::string reason;    // why skipped / not needed
  double seconds = 0.0;  // this run's time in the step
};

struct RunState {
  std::string state = "running";  // running | done | failed
  std::string step;               // the current (or failing) step
  std::string error;              // the first error line of a failed step
  std::vector<StepState> steps;   // in pipeline order
  double seconds = 0.0;           // elapsed since the run started

  StepState* Find(const std::string& name);
};

std::string RunStateToJson(const RunState& state);
// Throws FormatError naming `source` when the text is not a run state.
RunState RunStateFromJson(const std::string& json, const std::string& source);

std::filesystem::path RunStatePath(const std::filesystem::path& folder);
void WriteRunState(const std::filesystem::path& folder, const RunState& state);

}  // namespace ento3d
