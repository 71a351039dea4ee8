// Runs one step as a child process with its stdout and stderr in a log
// file. The child dies with the parent (PR_SET_PDEATHSIG), so that killing
// `ento3d run` at any moment never leaves a step writing behind its back.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ento3d {

struct ChildResult {
  int exit_code = -1;  // the child's exit status, or -1 when killed
  int signal = 0;      // the signal that killed it, or 0
  double seconds = 0.0;
};

// Runs argv[0] (an absolute path) with argv, stdout+stderr appended to
// `log_path` (created, parent folders too). Calls `poll` about every
// `poll_seconds` while the child runs, with the child's pid. Throws
// FileError when the log cannot be opened or the program not started.
ChildResult RunChild(const std::vector<std::string>& argv,
                     const std::filesystem::path& log_path,
                     const std::function<void(int pid)>& poll,
                     double poll_seconds = 0.25);

}  // namespace ento3d
