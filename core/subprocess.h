// Runs another program as a child process: posix_spawn with an argv vector
// (no shell, so no quoting or injection problems), the inherited environment
// plus overrides, stdin from /dev/null, and stdout/stderr either appended to
// a log file or captured into a string. Used for external tools (sbatch,
// squeue) and for re-running ento3d itself.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ento3d {

struct SubprocessOptions {
  // "NAME=value" entries that replace or add to the inherited environment.
  std::vector<std::string> environment;
  // Where stdout and stderr go: appended to this file (created with its
  // folder) when set, otherwise captured into SubprocessResult::output.
  std::optional<std::filesystem::path> log_path;
  // The child's working directory; empty keeps ours.
  std::filesystem::path working_directory;

  bool Check(std::string* error) const;
};

struct SubprocessResult {
  int exit_code = -1;  // -1 when ended by a signal
  int signal = 0;      // the signal that ended it, or 0
  double seconds = 0.0;
  std::string output;  // stdout + stderr, when not sent to a log file
  bool ok() const { return exit_code == 0; }
  // "exit code 3" or "killed by signal 9", for messages.
  std::string Describe() const;
};

// The absolute path of `executable` when it is an executable file or is
// found on PATH; nullopt otherwise.
std::optional<std::filesystem::path> FindExecutable(
    const std::string& executable);

// Runs argv[0] (a path, or a name looked up on PATH) with the arguments.
// Returns whatever the exit code; throws FileError when the program cannot
// be found or started, or the log cannot be opened.
SubprocessResult RunSubprocess(const std::vector<std::string>& argv,
                               const SubprocessOptions& options = {});

// The path of the running executable (/proc/self/exe), so that a command can
// run ento3d's own subcommands as children.
std::filesystem::path CurrentExecutable();

}  // namespace ento3d
