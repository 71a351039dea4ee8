// `ento3d run`: runs the planned steps of a specimen folder in order, each as
// a child process `ento3d SUBCOMMAND ...` with its log in logs/STEP.log,
// skipping those whose stamp (logs/steps/STEP.json) still matches. A kill at
// any moment leaves the finished steps and their stamps intact; the next run
// redoes the interrupted step from its start and ends with the same outputs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/pipeline_config.h"
#include "pipeline/run_state.h"
#include "pipeline/step_plan.h"

namespace ento3d {

struct RunOptions {
  // First and last step to consider ("": from the first, to the last);
  // steps outside are neither run nor checked.
  std::string from;
  std::string until;
  // Steps run even when up to date ("all": every step).
  std::vector<std::string> force;
  // Only report whether work remains; run nothing, write nothing.
  bool check_only = false;
  // The ento3d executable that runs the steps ("": this one).
  std::string executable;
  // "K/N": run only the densify step's command with `--part K/N` (its
  // configured options, so the maps it stores are the ones the full run
  // reuses), logging to logs/densify_part_K_of_N.log and writing no stamp
  // or run state: one task of a densify split over a Slurm array.
  std::string dense_part;
  // Test hook (ENTO3D_TEST_KILL_AT): SIGKILL the runner and its child once
  // this step has started writing its outputs (or has just finished).
  std::string kill_at;

  bool Check(std::string* error) const;
};

struct RunSummary {
  RunState state;
  int ran = 0;      // steps run
  int skipped = 0;  // steps up to date
  // check_only: the steps that would run, with the reason.
  std::vector<std::string> stale;
  double seconds = 0.0;

  // One line per step: state, time, reason.
  std::string Report() const;
};

// Runs (or checks) the pipeline. Throws Error when a step fails, after
// writing logs/run.json with state "failed" and the step's first error line;
// the message names the step, the error and the log.
RunSummary RunPipeline(const std::filesystem::path& folder,
                       const PipelineConfig& config,
                       const std::vector<CommandSchema>& schemas,
                       const RunOptions& options);

// The first line of a step log that reports an error (or its last line).
std::string FirstErrorLine(const std::string& log_text);

}  // namespace ento3d
