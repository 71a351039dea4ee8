// PLACEHOLDER, being replaced in this session by the synth implementation.
#include "cli/commands.h"

namespace ento3d::cli {
void AddSynthCommand(CLI::App&) {}
}  // namespace ento3d::cli
