#include "pipeline/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {

ChildResult RunChild(const std::vector<std::string>& argv,
                     const fs::path& log_path,
                     const std::function<void(int pid)>& poll,
                     double poll_seconds) {
  Require<Error>(!argv.empty(), "RunChild: no program given");
  std::error_code ec;
  fs::create_directories(log_path.parent_path(), ec);
  const int log_fd =
      ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  Require<FileError>(log_fd >= 0, log_path.string(),
                     ": cannot open the step log (", std::strerror(errno),
                     "); check that the folder is writable");
  std::vector<char*> args;
  for (const std::string& arg : argv)
    args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw Error(StrCat("cannot start ", argv[0], ": ", std::strerror(errno)));
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the parent died already
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv(args[0], args.data());
    const char message[] = "ento3d run: cannot execute the step program\n";
    (void)!::write(STDERR_FILENO, message, sizeof(message) - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  ChildResult result;
  int status = 0;
  // Short steps end within milliseconds: poll fast first, then slower.
  double period = std::min(0.005, poll_seconds);
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR)
      throw Error(StrCat("waiting for ", argv[0], ": ", std::strerror(errno)));
    if (poll) poll(pid);
    std::this_thread::sleep_for(std::chrono::duration<double>(period));
    period = std::min(2 * period, poll_seconds);
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

}  // namespace ento3d
