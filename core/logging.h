// Minimal levelled logging to stderr. Progress of long steps goes through
// progress.h; this is for one-off messages (warnings, summaries).
#pragma once

#include <string>

#include "core/error.h"

namespace ento3d {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

// Messages below this level are dropped (default kInfo; ENTO3D_LOG=debug
// in the environment lowers it).
void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();

void LogMessage(LogLevel level, const std::string& message);

template <typename... Args>
void LogInfo(const Args&... args) {
  if (GetLogLevel() <= LogLevel::kInfo)
    LogMessage(LogLevel::kInfo, StrCat(args...));
}
template <typename... Args>
void LogWarning(const Args&... args) {
  LogMessage(LogLevel::kWarning, StrCat(args...));
}
template <typename... Args>
void LogDebug(const Args&... args) {
  if (GetLogLevel() <= LogLevel::kDebug)
    LogMessage(LogLevel::kDebug, StrCat(args...));
}

}  // namespace ento3d
