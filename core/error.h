// Typed errors. Every message names the file (or option), the offending value
// and, where there is one, the fix. The CLI prints e.what() on one line and
// exits with code 2 for any ento3d::Error.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ento3d {

// Base of every error caused by input or a broken precondition.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// A file is missing, unreadable or cannot be written.
class FileError : public Error {
 public:
  using Error::Error;
};

// A file exists but its content is malformed (bad syntax, short body, ...).
class FormatError : public Error {
 public:
  using Error::Error;
};

// An option or configuration value is out of range or inconsistent.
class OptionError : public Error {
 public:
  using Error::Error;
};

namespace internal {
inline void StreamAll(std::ostringstream&) {}
template <typename T, typename... Rest>
void StreamAll(std::ostringstream& out, const T& first, const Rest&... rest) {
  out << first;
  StreamAll(out, rest...);
}
}  // namespace internal

// Concatenates the arguments with operator<<: StrCat("x = ", 3, " mm").
template <typename... Args>
std::string StrCat(const Args&... args) {
  std::ostringstream out;
  internal::StreamAll(out, args...);
  return out.str();
}

// Throws ErrorType(StrCat(args...)) unless condition holds. Unlike assert it
// is active in every build type.
// Up to `max_names` names joined with ", " and the total when there are more
// ("a, b, ... (12 in all)"), for messages that name views or files.
inline std::string ListNames(const std::vector<std::string>& names,
                             size_t max_names = 8) {
  std::string list;
  for (size_t i = 0; i < names.size() && i < max_names; ++i)
    list += (i > 0 ? ", " : "") + names[i];
  if (names.size() > max_names)
    list += StrCat(", ... (", names.size(), " in all)");
  return list;
}

template <typename ErrorType = Error, typename... Args>
void Require(bool condition, const Args&... args) {
  if (!condition) throw ErrorType(StrCat(args...));
}

}  // namespace ento3d
