// Progress of a long step on stderr: a redrawn bar on a terminal, plain lines
// (at most one every few seconds) otherwise. Nothing is printed for a step
// that finishes within the first second. Thread-safe: workers call Advance().
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace ento3d {

class Progress {
 public:
  // `label` names the step ("render views"); `total` is the number of units.
  Progress(std::string label, long total);
  ~Progress();  // Calls Finish() if the caller did not.

  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Marks `units` more units done.
  void Advance(long units = 1);
  // Prints the final line (if anything was shown) and stops reporting.
  void Finish();

  long done() const { return done_; }
  double ElapsedSeconds() const;

 private:
  void MaybePrint(bool final_line);

  const std::string label_;
  const long total_;
  const bool is_terminal_;
  const std::chrono::steady_clock::time_point start_;
  std::atomic<long> done_{0};
  std::mutex print_mutex_;
  double last_print_seconds_ = -1.0;
  bool shown_ = false;
  bool finished_ = false;
};

// Formats seconds as "12.3 s", "4 min 05 s" or "1 h 02 min".
std::string FormatDuration(double seconds);

}  // namespace ento3d
