// Running `ento3d run` over a collection of specimen folders as Slurm job
// arrays: what to submit, the submission itself with its bookkeeping, and
// the collection's status table. Every write is atomic and all state lives
// in the collection (COLLECTION/.ento3d-batch and each specimen's logs/), so
// a lost node or a killed submit leaves everything resumable.
#pragma once

#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "batch/collection.h"
#include "batch/run_status.h"
#include "batch/slurm_client.h"
#include "batch/slurm_script.h"

namespace ento3d {

// One submitted job array, as recorded in .ento3d-batch/submissions.json.
struct SubmissionRecord {
  std::string job_id;
  std::string submitted_at;  // UTC, ISO 8601
  std::filesystem::path script;
  std::filesystem::path task_list;
  std::vector<std::string> specimens;  // task i runs specimens[i]
};

// All submissions of a collection, oldest first; empty when none. Throws
// FormatError naming the file when it is malformed.
std::vector<SubmissionRecord> ReadSubmissions(
    const std::filesystem::path& state_folder);

// What a submission would do.
struct BatchPlan {
  std::vector<SpecimenFolder> to_submit;  // need work, not queued
  std::vector<std::string> up_to_date;    // outputs current: skipped
  std::vector<std::string> queued;        // already pending or running
};

// True when the specimen's pipeline has work left (`ento3d run --check`).
using NeedsWorkFunction = std::function<bool(const SpecimenFolder&)>;

// Splits the specimens: those queued (names in `queued`) are left alone,
// the others are submitted when `needs_work` says so.
BatchPlan PlanSubmission(const std::vector<SpecimenFolder>& specimens,
                         const NeedsWorkFunction& needs_work,
                         const std::set<std::string>& queued);

struct BatchSubmitOptions {
  SlurmJobOptions job;
  // Print the script instead of submitting it; writes nothing.
  bool dry_run = false;
  // The ento3d the tasks run (this executable by default).
  std::filesystem::path ento3d_executable;
  SlurmCommands commands;
};

struct BatchSubmitSummary {
  BatchPlan plan;
  std::string job_id;  // empty for a dry run or when nothing needed work
  std::filesystem::path script_path;
  std::string script;  // the sbatch script (also for a dry run)
  // With a split densify (SlurmJobOptions::dense_parts > 1) job_id and
  // script are the last job's, which finishes every specimen; these run
  // first: the steps before densify, then the densify parts, each job
  // waiting for the one before (--dependency=afterany).
  std::vector<std::string> stage_job_ids;
  std::vector<std::filesystem::path> stage_script_paths;
  std::vector<std::string> stage_scripts;
};

// The job arrays that run before the last one when the densify step is
// split (job.dense_parts > 1): the steps up to refine, then the densify
// parts. Throws OptionError when the run arguments stop before densify.
std::vector<ArrayStage> SplitDenseStages(const SlurmJobOptions& job);

// Plans and submits one job array for the specimens that need work (three,
// one after the other, with a split densify).
BatchSubmitSummary SubmitCollection(const std::filesystem::path& collection,
                                    const BatchSubmitOptions& options,
                                    const NeedsWorkFunction& needs_work);

// One row of `ento3d batch status`.
struct SpecimenStatus {
  std::string name;
  // done, running, pending, failed, new (never run, not submitted).
  std::string state;
  std::string step;    // the step running or failed
  std::string detail;  // the first error line, or where to look
  std::string task;    // the Slurm task "JOB_TASK" that last ran it
};

struct CollectionStatus {
  std::vector<SpecimenStatus> specimens;
  int num_failed = 0;
  int num_done = 0;
  int num_active = 0;  // pending or running
};

// One specimen's row from its run record and, when a submission ran it,
// its task id with the task's queue state (empty when it left the queue)
// and its final state from accounting (empty when unknown).
SpecimenStatus DescribeSpecimen(const std::string& name, const RunStatus& run,
                                const std::string& task,
                                const std::string& queue_state,
                                const std::string& ended_state);

// The status of every specimen, from the folders' run records, the
// submissions and the Slurm queue (squeue; sacct where accounting exists).
CollectionStatus GetCollectionStatus(const std::filesystem::path& collection,
                                     const SlurmCommands& commands = {});

// The status as an aligned text table with a totals line.
std::string FormatStatusTable(const CollectionStatus& status);

}  // namespace ento3d
