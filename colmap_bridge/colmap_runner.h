// Runs the colmap executable as a child process: found on PATH (or given),
// started with posix_spawn and an argv vector (no shell, so no quoting or
// injection issues), with QT_QPA_PLATFORM=offscreen because colmap 3.8
// starts Qt even for command-line work and aborts without a display. Its
// stdout and stderr go to a log file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/option_set.h"
#include "core/subprocess.h"  // FindExecutable

namespace ento3d {

struct ColmapRunnerOptions {
  // The executable: a path, or a name looked up on PATH.
  std::string executable = "colmap";
  // Extra environment entries ("NAME=value") on top of the inherited
  // environment and QT_QPA_PLATFORM=offscreen.
  std::vector<std::string> extra_environment;
  // Lines of the log's end quoted in error messages.
  int log_tail_lines = 8;

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of `ento3d
// refine` and its rig.yaml keys (log_tail_lines; the executable and the
// environment are not declared).
void DescribeOptions(OptionSet<ColmapRunnerOptions>* set);

// What one run did.
struct ColmapRunSummary {
  std::string step;      // the colmap command ("model_converter")
  int exit_code = -1;    // -1 when killed by a signal
  int signal = 0;        // the signal that ended it, or 0
  double seconds = 0.0;  // wall time
  std::filesystem::path log_path;
  bool ok() const { return exit_code == 0; }
};

class ColmapRunner {
 public:
  // Throws FileError when the executable cannot be found ("colmap is not
  // installed; apt install colmap"), OptionError for bad options.
  explicit ColmapRunner(ColmapRunnerOptions options = {});

  const std::filesystem::path& executable() const { return executable_; }

  // Runs `colmap step args...`, appending its output to `log_path` (created
  // with its folder). Returns the summary whatever the exit code; throws
  // FileError only when the process cannot be started or the log opened.
  ColmapRunSummary Run(const std::string& step,
                       const std::vector<std::string>& args,
                       const std::filesystem::path& log_path) const;

  // As Run, but throws Error naming the step, the exit code, the log path
  // and the log's last lines when colmap fails.
  ColmapRunSummary RunOrThrow(const std::string& step,
                              const std::vector<std::string>& args,
                              const std::filesystem::path& log_path) const;

 private:
  ColmapRunnerOptions options_;
  std::filesystem::path executable_;
};

// The last `num_lines` lines of a text file (for error messages).
std::string TailOfFile(const std::filesystem::path& path, int num_lines);

}  // namespace ento3d
