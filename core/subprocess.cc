#include "core/subprocess.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "core/error.h"

extern char** environ;

namespace fs = std::filesystem;

namespace ento3d {
namespace {

bool IsExecutableFile(const fs::path& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && access(path.c_str(), X_OK) == 0;
}

// The inherited environment with the overrides applied (an override replaces
// every inherited entry of the same name).
std::vector<std::string> ChildEnvironment(
    const std::vector<std::string>& overrides) {
  std::vector<std::string> entries;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    entries.emplace_back(*e);
  }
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

// Closes a pipe end on scope exit.
struct FdCloser {
  int fd = -1;
  ~FdCloser() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

bool SubprocessOptions::Check(std::string* error) const {
  for (const std::string& entry : environment) {
    if (entry.find('=') == std::string::npos || entry[0] == '=') {
      *error = StrCat("SubprocessOptions::environment entry \"", entry,
                      "\" is not NAME=value");
      return false;
    }
  }
  return true;
}

std::string SubprocessResult::Describe() const {
  if (signal != 0) return StrCat("killed by signal ", signal);
  return StrCat("exit code ", exit_code);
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

SubprocessResult RunSubprocess(const std::vector<std::string>& argv,
                               const SubprocessOptions& options) {
  Require<OptionError>(!argv.empty(), "RunSubprocess: empty command line");
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const std::optional<fs::path> program = FindExecutable(argv[0]);
  Require<FileError>(program.has_value(), "cannot find the program \"", argv[0],
                     "\" (not an executable file, nor on PATH)");

  std::vector<std::string> argv_strings = argv;
  std::vector<std::string> env_strings = ChildEnvironment(options.environment);
  std::vector<char*> c_argv = CStrings(argv_strings);
  std::vector<char*> c_envp = CStrings(env_strings);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null",
                                   O_RDONLY, 0);
  FdCloser read_end;
  int pipe_fds[2] = {-1, -1};
  if (options.log_path) {
    std::error_code ec;
    if (options.log_path->has_parent_path())
      fs::create_directories(options.log_path->parent_path(), ec);
    const int probe =
        open(options.log_path->c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (probe < 0) {
      posix_spawn_file_actions_destroy(&actions);
      throw FileError(StrCat(options.log_path->string(),
                             ": cannot open the log for writing (",
                             std::strerror(errno), ")"));
    }
    close(probe);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO,
                                     options.log_path->c_str(),
                                     O_WRONLY | O_CREAT | O_APPEND, 0644);
  } else {
    if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
      posix_spawn_file_actions_destroy(&actions);
      throw FileError(StrCat("cannot create a pipe for ", argv[0], " (",
                             std::strerror(errno), ")"));
    }
    read_end.fd = pipe_fds[0];
    posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  }
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  if (!options.working_directory.empty()) {
    posix_spawn_file_actions_addchdir_np(&actions,
                                         options.working_directory.c_str());
  }

  SubprocessResult result;
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program->c_str(), &actions, nullptr,
                             c_argv.data(), c_envp.data());
  posix_spawn_file_actions_destroy(&actions);
  if (pipe_fds[1] >= 0) close(pipe_fds[1]);
  Require<FileError>(rc == 0, "cannot start ", program->string(), " (",
                     std::strerror(rc), ")");

  if (read_end.fd >= 0) {
    char buffer[4096];
    for (;;) {
      const ssize_t n = read(read_end.fd, buffer, sizeof(buffer));
      if (n > 0) {
        result.output.append(buffer, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        break;
      }
    }
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    Require<Error>(errno == EINTR, "waiting for ", argv[0], " failed (",
                   std::strerror(errno), ")");
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.signal = WTERMSIG(status);
  }
  return result;
}

fs::path CurrentExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  Require<FileError>(!ec, "/proc/self/exe: cannot find the running ento3d (",
                     ec.message(), ")");
  // Rebuilt while running: the new file at the same path is the one to run.
  const std::string deleted = " (deleted)";
  const std::string path = self.string();
  if (path.size() > deleted.size() &&
      path.compare(path.size() - deleted.size(), deleted.size(), deleted) == 0)
    return path.substr(0, path.size() - deleted.size());
  return self;
}

}  // namespace ento3d
