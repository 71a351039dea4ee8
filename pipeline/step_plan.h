// Which steps `ento3d run` has for a specimen folder, the subcommands each
// runs, and the files each reads and writes (for the stamps). A rig folder
// (rig.yaml) gets every step; a folder without a rig (images/ plus a COLMAP
// model in sparse/ or a Middlebury *_par.txt) skips the rig steps.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/pipeline_config.h"

namespace ento3d {

struct PlannedStep {
  std::string name;    // "stack", ...
  bool needed = true;  // false: nothing to do for this folder
  std::string reason;  // why not needed
  // Each command's arguments after `ento3d` (a step may run several).
  std::vector<std::vector<std::string>> commands;
  // Paths relative to the folder: read, written, and written-and-required.
  std::vector<std::string> inputs;
  std::vector<std::string> outputs;
  std::vector<std::string> required_outputs;
  bool reads_rig = false;  // depends on the rig sections of rig.yaml
  // A subcommand this step needs that is not in this build, with the fix;
  // "" when all are there. The runner fails the step with this message.
  std::string missing;
};

// Stands for the specimen folder in PlannedStep::commands; the runner puts
// the folder's path in its place when it runs a command.
inline constexpr const char* kFolderPlaceholder = "{FOLDER}";

// The step names in pipeline order.
const std::vector<std::string>& PipelineStepNames();

// Plans every step (needed or not) for `folder`. Throws FileError when the
// folder has neither a rig nor images with poses, naming what is missing.
std::vector<PlannedStep> PlanSteps(const std::filesystem::path& folder,
                                   const PipelineConfig& config,
                                   const std::vector<CommandSchema>& schemas);

// The Middlebury *_par.txt file in the folder, or "" when there is none.
std::string FindParFile(const std::filesystem::path& folder);

}  // namespace ento3d
