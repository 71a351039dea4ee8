// What `ento3d run` last recorded in a specimen folder (logs/run.json), and
// the state a collection's status table shows for it.
#pragma once

#include <filesystem>
#include <string>

namespace ento3d {

// The run record's state, as written by `ento3d run`.
enum class RunState {
  kNever,    // no logs/run.json: the pipeline never ran here
  kRunning,  // a run started and has not recorded an end
  kDone,     // the last run finished every step
  kFailed,   // the last run stopped at a step with an error
};

struct RunStatus {
  RunState state = RunState::kNever;
  std::string step;   // the step running or failed, when known
  std::string error;  // the first line of the error, for kFailed
};

const char* RunStateName(RunState state);

// Reads SPECIMEN/logs/run.json. A missing file is kNever; an unreadable or
// malformed one is kFailed with an error naming the file (never a throw: a
// collection's status must list every specimen).
RunStatus ReadRunStatus(const std::filesystem::path& specimen_folder);

}  // namespace ento3d
