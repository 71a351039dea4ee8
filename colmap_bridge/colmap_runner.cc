#include "colmap_bridge/colmap_runner.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"
#include "core/subprocess.h"

namespace fs = std::filesystem;

namespace ento3d {

void DescribeOptions(OptionSet<ColmapRunnerOptions>* set) {
  set->Add("log-tail-lines", &ColmapRunnerOptions::log_tail_lines,
           "Lines of a failed colmap step's log quoted in the error")
      .AtLeast(0);
}

bool ColmapRunnerOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (executable.empty()) {
    *error = "ColmapRunnerOptions::executable is empty";
    return false;
  }
  for (const std::string& entry : extra_environment) {
    if (entry.find('=') == std::string::npos || entry[0] == '=') {
      *error = StrCat("ColmapRunnerOptions::extra_environment entry \"", entry,
                      "\" is not NAME=value");
      return false;
    }
  }
  return true;
}

ColmapRunner::ColmapRunner(ColmapRunnerOptions options)
    : options_(std::move(options)) {
  std::string error;
  Require<OptionError>(options_.Check(&error), error);
  const std::optional<fs::path> found = FindExecutable(options_.executable);
  Require<FileError>(found.has_value(), "cannot find the COLMAP executable \"",
                     options_.executable,
                     "\" (not an executable file, nor on PATH); install it "
                     "(apt install colmap) or give its path");
  executable_ = *found;
}

ColmapRunSummary ColmapRunner::Run(const std::string& step,
                                   const std::vector<std::string>& args,
                                   const fs::path& log_path) const {
  ColmapRunSummary summary;
  summary.step = step;
  summary.log_path = log_path;
  std::error_code ec;
  if (log_path.has_parent_path())
    fs::create_directories(log_path.parent_path(), ec);

  std::vector<std::string> argv = {executable_.string(), step};
  argv.insert(argv.end(), args.begin(), args.end());
  {
    // The command line heads the log so that a failure can be rerun by hand.
    std::ofstream log(log_path, std::ios::app);
    Require<FileError>(static_cast<bool>(log), log_path.string(),
                       ": cannot open the colmap log for writing (",
                       std::strerror(errno), ")");
    log << "$";
    for (const std::string& a : argv) log << " " << a;
    log << "\n";
  }
  SubprocessOptions options;
  options.log_path = log_path;
  options.environment = {"QT_QPA_PLATFORM=offscreen"};
  options.environment.insert(options.environment.end(),
                             options_.extra_environment.begin(),
                             options_.extra_environment.end());
  LogDebug("running ", executable_.string(), " ", step, " (log ",
           log_path.string(), ")");
  const SubprocessResult result = RunSubprocess(argv, options);
  summary.exit_code = result.exit_code;
  summary.signal = result.signal;
  summary.seconds = result.seconds;
  return summary;
}

ColmapRunSummary ColmapRunner::RunOrThrow(const std::string& step,
                                          const std::vector<std::string>& args,
                                          const fs::path& log_path) const {
  const ColmapRunSummary summary = Run(step, args, log_path);
  if (summary.ok()) return summary;
  const std::string how =
      summary.signal != 0 ? StrCat("was killed by signal ", summary.signal)
                          : StrCat("failed with exit code ", summary.exit_code);
  throw Error(StrCat("colmap ", step, " ", how, "; see ", log_path.string(),
                     ". Last lines:\n",
                     TailOfFile(log_path, options_.log_tail_lines)));
}

std::string TailOfFile(const fs::path& path, int num_lines) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (lines.size() > static_cast<size_t>(num_lines)) {
      lines.erase(lines.begin());
    }
  }
  std::string tail;
  for (const std::string& l : lines) tail += "  " + l + "\n";
  return tail;
}

}  // namespace ento3d
