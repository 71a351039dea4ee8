#include "colmap_bridge/colmap_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/logging.h"

extern char** environ;

namespace fs = std::filesystem;

namespace ento3d {
namespace {

bool IsExecutableFile(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && access(path.c_str(), X_OK) == 0;
}

// The inherited environment with QT_QPA_PLATFORM forced to offscreen and
// the extra entries added (later entries replace earlier ones by name).
std::vector<std::string> ChildEnvironment(
    const std::vector<std::string>& extra) {
  std::vector<std::string> entries;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    entries.emplace_back(*e);
  }
  std::vector<std::string> overrides = {"QT_QPA_PLATFORM=offscreen"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  for (const std::string& entry : overrides) {
    const std::string name = entry.substr(0, entry.find('=') + 1);
    for (auto it = entries.begin(); it != entries.end();) {
      it = it->compare(0, name.size(), name) == 0 ? entries.erase(it) : it + 1;
    }
    entries.push_back(entry);
  }
  return entries;
}

std::vector<char*> CStrings(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (std::string& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

}  // namespace

bool ColmapRunnerOptions::Check(std::string* error) const {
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
  if (log_tail_lines < 0) {
    *error = StrCat("ColmapRunnerOptions::log_tail_lines = ", log_tail_lines,
                    "; must be >= 0");
    return false;
  }
  return true;
}

std::optional<fs::path> FindExecutable(const std::string& executable) {
  if (executable.empty()) return std::nullopt;
  if (executable.find('/') != std::string::npos) {
    if (IsExecutableFile(executable)) return fs::absolute(executable);
    return std::nullopt;
  }
  const char* path_env = std::getenv("PATH");
  std::stringstream dirs(path_env != nullptr ? path_env : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) dir = ".";
    const fs::path candidate = fs::path(dir) / executable;
    if (IsExecutableFile(candidate)) return fs::absolute(candidate);
  }
  return std::nullopt;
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

  std::vector<std::string> argv_strings = {executable_.string(), step};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<std::string> env_strings =
      ChildEnvironment(options_.extra_environment);
  std::vector<char*> argv = CStrings(argv_strings);
  std::vector<char*> envp = CStrings(env_strings);

  {
    // The command line heads the log so that a failure can be rerun by hand.
    std::ofstream log(log_path, std::ios::app);
    Require<FileError>(static_cast<bool>(log), log_path.string(),
                       ": cannot open the colmap log for writing (",
                       std::strerror(errno), ")");
    log << "$";
    for (const std::string& a : argv_strings) log << " " << a;
    log << "\n";
  }

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null",
                                   O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);

  LogDebug("running ", executable_.string(), " ", step, " (log ",
           log_path.string(), ")");
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, executable_.c_str(), &actions, nullptr,
                             argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  Require<FileError>(rc == 0, "cannot start ", executable_.string(), " ", step,
                     " (", std::strerror(rc), ")");

  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    Require<Error>(errno == EINTR, "waiting for colmap ", step, " failed (",
                   std::strerror(errno), ")");
  }
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (WIFEXITED(status)) {
    summary.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    summary.signal = WTERMSIG(status);
  }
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
