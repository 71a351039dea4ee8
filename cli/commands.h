// Each subcommand of `ento3d` lives in its own file and adds itself to the
// application here. The cli holds no algorithm: it parses options, calls the
// modules and prints their summaries.
#pragma once

#include <CLI/CLI.hpp>

namespace ento3d::cli {

void AddRigCommand(CLI::App& app);
void AddInfoCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddEvalCommand(CLI::App& app);
void AddColmapCommands(CLI::App& app);
void AddDensifyCommand(CLI::App& app);
void AddMeshCommands(CLI::App& app);
void AddStackingCommands(CLI::App& app);
void AddRefineCommand(CLI::App& app);
void AddBatchCommands(CLI::App& app);
void AddAcquireCommand(CLI::App& app);
void AddRunCommands(CLI::App& app);     // run, config
void AddReportCommands(CLI::App& app);  // report, view
void AddSfmCommand(CLI::App& app);

// Thrown by a command to end with this exit status and no message (e.g.
// `ento3d run --check`: 3 when work remains).
struct ExitStatus {
  int code = 0;
};

}  // namespace ento3d::cli
