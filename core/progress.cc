#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace ento3d {
namespace {

constexpr double kQuietSeconds = 1.0;           // Show nothing before this.
constexpr double kTerminalRedrawSeconds = 0.1;  // Bar refresh period.
constexpr double kPlainLineSeconds = 5.0;       // Plain-line period.

}  // namespace

std::string FormatDuration(double seconds) {
  char buffer[64];
  if (seconds < 60.0) {
    std::snprintf(buffer, sizeof(buffer), "%.1f s", seconds);
  } else if (seconds < 3600.0) {
    const int total = static_cast<int>(seconds + 0.5);
    std::snprintf(buffer, sizeof(buffer), "%d min %02d s", total / 60,
                  total % 60);
  } else {
    const int minutes = static_cast<int>(seconds / 60.0 + 0.5);
    std::snprintf(buffer, sizeof(buffer), "%d h %02d min", minutes / 60,
                  minutes % 60);
  }
  return buffer;
}

Progress::Progress(std::string label, long total)
    : label_(std::move(label)),
      total_(std::max(total, 0L)),
      is_terminal_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { Finish(); }

double Progress::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                       start_)
      .count();
}

void Progress::Advance(long units) {
  done_ += units;
  MaybePrint(false);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(print_mutex_);
  if (finished_) return;
  finished_ = true;
  if (!shown_) return;
  const double elapsed = ElapsedSeconds();
  std::fprintf(stderr, "%s%s: %ld/%ld done in %s\n",
               is_terminal_ ? "\r\033[K" : "", label_.c_str(), done_.load(),
               total_, FormatDuration(elapsed).c_str());
  std::fflush(stderr);
}

void Progress::MaybePrint(bool final_line) {
  const double elapsed = ElapsedSeconds();
  if (elapsed < kQuietSeconds && !final_line) return;
  std::unique_lock<std::mutex> lock(print_mutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  const double period =
      is_terminal_ ? kTerminalRedrawSeconds : kPlainLineSeconds;
  if (shown_ && elapsed - last_print_seconds_ < period) return;
  last_print_seconds_ = elapsed;
  shown_ = true;

  const long done = std::min(done_.load(), total_);
  const double fraction = total_ > 0 ? static_cast<double>(done) / total_ : 0.0;
  std::string eta = "?";
  if (fraction > 0.0)
    eta = FormatDuration(elapsed * (1.0 - fraction) / fraction);
  if (is_terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::string bar(filled, '#');
    bar.append(kWidth - filled, '.');
    std::fprintf(stderr, "\r\033[K%s [%s] %ld/%ld %3.0f%% %s, ~%s left",
                 label_.c_str(), bar.c_str(), done, total_, 100.0 * fraction,
                 FormatDuration(elapsed).c_str(), eta.c_str());
  } else {
    std::fprintf(stderr, "%s: %ld/%ld (%.0f%%) %s, ~%s left\n", label_.c_str(),
                 done, total_, 100.0 * fraction,
                 FormatDuration(elapsed).c_str(), eta.c_str());
  }
  std::fflush(stderr);
}

}  // namespace ento3d
