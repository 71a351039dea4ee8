// What every benchmark program needs to print its table: wall time since a
// start, the median of repeated runs and the peak resident memory.
#pragma once

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace ento3d::bench {

using Clock = std::chrono::steady_clock;

// Seconds from `start` to now.
inline double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The median (upper middle of an even count); 0 for no values.
inline double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// Peak resident memory of this process in MiB (ru_maxrss is in KiB on
// Linux); with children, the larger of it and the largest child's (colmap's
// executables, run as subprocesses).
inline double PeakRssMiB(bool with_children = false) {
  rusage self{};
  getrusage(RUSAGE_SELF, &self);
  long kib = self.ru_maxrss;
  if (with_children) {
    rusage children{};
    getrusage(RUSAGE_CHILDREN, &children);
    kib = std::max(kib, children.ru_maxrss);
  }
  return kib / 1024.0;
}

// User + system CPU seconds so far of this process (RUSAGE_SELF) or of its
// waited-for children (RUSAGE_CHILDREN): on a machine shared with other
// jobs, CPU seconds / cores is what a quiet machine's wall time would be.
inline double CpuSeconds(int who = RUSAGE_SELF) {
  rusage usage{};
  getrusage(who, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

}  // namespace ento3d::bench
