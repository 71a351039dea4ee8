// The overall progress line of `ento3d run`: step k/n, the step's own
// progress (read back from the last progress line in its log), the elapsed
// time and an estimate of what is left from the previous run's timings.
#pragma once

#include <filesystem>
#include <string>

namespace ento3d {

// The last line of `log_text` that looks like core/progress.h output
// ("label: 12/60 (20%) 3.1 s, ~12 s left"), trimmed; "" when none.
std::string LastProgressLine(const std::string& log_text);

// The fraction done in such a line (12/60 -> 0.2), or -1 when it has none.
double ProgressFraction(const std::string& line);

// The last `max_bytes` of a file ("" when unreadable).
std::string ReadFileTail(const std::filesystem::path& path,
                         size_t max_bytes = 4096);

}  // namespace ento3d
