// PLACEHOLDER, being replaced in this session by the eval implementation.
#include "cli/commands.h"

namespace ento3d::cli {
void AddEvalCommand(CLI::App&) {}
}  // namespace ento3d::cli
