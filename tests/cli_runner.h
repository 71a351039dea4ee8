// Runs the ento3d executable for end-to-end tests and captures its output.
#pragma once

#include <string>
#include <vector>

namespace ento3d::testing {

struct CliResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs ENTO3D_BINARY with `args` (no shell: arguments are passed as they are).
CliResult RunEnto3d(const std::vector<std::string>& args);

}  // namespace ento3d::testing
