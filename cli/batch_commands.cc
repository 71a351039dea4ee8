// ento3d batch submit / ento3d batch status: a collection of specimen
// folders through Slurm job arrays. The logic is in batch/; this file
// parses options, asks `ento3d run --check` which specimens need work and
// prints the results.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "batch/batch.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/subprocess.h"

namespace ento3d::cli {
namespace {

// `ento3d run FOLDER --check` (with the tasks' own run arguments) exits 0
// when every step is up to date, 3 when work remains and 2 on an error (a
// broken folder): the last two are submitted so that the task's log says
// what is wrong.
NeedsWorkFunction SpecimenNeedsWork(const std::vector<std::string>& run_args) {
  return [run_args](const SpecimenFolder& specimen) {
    std::vector<std::string> argv = {CurrentExecutable().string(), "run",
                                     specimen.path.string(), "--check"};
    argv.insert(argv.end(), run_args.begin(), run_args.end());
    return !RunSubprocess(argv).ok();
  };
}

struct SubmitCommandOptions {
  std::string collection;
  std::string ento3d;
  BatchSubmitOptions submit;
};

void RunSubmit(const SubmitCommandOptions& c) {
  BatchSubmitOptions options = c.submit;
  options.ento3d_executable = c.ento3d;
  const BatchSubmitSummary summary = SubmitCollection(
      c.collection, options, SpecimenNeedsWork(options.job.run_arguments));
  const BatchPlan& plan = summary.plan;
  std::printf("%zu to submit, %zu up to date, %zu already queued\n",
              plan.to_submit.size(), plan.up_to_date.size(),
              plan.queued.size());
  for (const SpecimenFolder& s : plan.to_submit)
    std::printf("  submit  %s\n", s.name.c_str());
  if (plan.to_submit.empty()) {
    std::printf("nothing to submit\n");
  } else if (options.dry_run) {
    for (size_t i = 0; i < summary.stage_scripts.size(); ++i) {
      std::printf("dry run: would write %s and submit%s:\n%s",
                  summary.stage_script_paths[i].c_str(),
                  i == 0 ? "" : " after the job before",
                  summary.stage_scripts[i].c_str());
    }
    std::printf("dry run: would write %s and submit%s:\n%s",
                summary.script_path.c_str(),
                summary.stage_scripts.empty() ? "" : " after the job before",
                summary.script.c_str());
  } else {
    for (size_t i = 0; i < summary.stage_job_ids.size(); ++i) {
      std::printf("submitted job array %s (stage %zu); script %s\n",
                  summary.stage_job_ids[i].c_str(), i + 1,
                  summary.stage_script_paths[i].c_str());
    }
    std::printf("submitted job array %s (%zu tasks%s); script %s\n",
                summary.job_id.c_str(), plan.to_submit.size(),
                summary.stage_job_ids.empty() ? "" : ", after the stages above",
                summary.script_path.c_str());
  }
}

void AddSubmit(CLI::App& batch) {
  auto o = std::make_shared<SubmitCommandOptions>();
  SlurmJobOptions& job = o->submit.job;
  CLI::App* cmd = batch.add_subcommand(
      "submit",
      "Submit one Slurm job array: a task per specimen whose pipeline has "
      "work left (`ento3d run --check`), each running `ento3d run` with its "
      "log in SPECIMEN/logs/. Specimens up to date or still queued are not "
      "submitted, so submitting again after failures runs only those");
  cmd->add_option("collection", o->collection,
                  "A folder of specimen folders, or a file listing them one "
                  "per line")
      ->required();
  cmd->add_option("--cpus", job.cpus_per_task, "CPUs per task")
      ->capture_default_str();
  cmd->add_option("--mem-gb", job.memory_gb, "Memory per task, GB")
      ->capture_default_str();
  cmd->add_option("--time", job.time_limit,
                  "Wall-time limit per task ([D-]HH:MM:SS)")
      ->capture_default_str();
  cmd->add_option("--max-running", job.max_running,
                  "At most this many tasks at once (the array's %N; 0 = no "
                  "limit)")
      ->capture_default_str();
  cmd->add_option("--partition", job.partition, "Slurm partition");
  cmd->add_option("--job-name", job.job_name, "Job name shown by squeue")
      ->capture_default_str();
  cmd->add_option("--sbatch-option", job.extra_sbatch_options,
                  "Extra sbatch option, repeatable (--sbatch-option "
                  "--account=insects)");
  cmd->add_option("--run-arg", job.run_arguments,
                  "Extra argument for `ento3d run`, repeatable");
  cmd->add_option("--ento3d", o->ento3d,
                  "The ento3d the tasks run (default: this one)");
  cmd->add_option("--dense-parts", job.dense_parts,
                  "Split each specimen's densify step over this many array "
                  "tasks (view ranges, possibly on several nodes), between "
                  "a job for the steps before it and one that fuses and "
                  "finishes (0 or 1: no split)")
      ->capture_default_str();
  cmd->add_flag("--dry-run", o->submit.dry_run,
                "Print the sbatch script instead of submitting; writes "
                "nothing");
  cmd->callback([o] { RunSubmit(*o); });
}

void AddStatus(CLI::App& batch) {
  auto collection = std::make_shared<std::string>();
  CLI::App* cmd = batch.add_subcommand(
      "status",
      "A table of the collection's specimens by state (done, running, "
      "pending, failed with the first error line, new), from the specimen "
      "folders and squeue/sacct. Exits non-zero while anything failed");
  cmd->add_option("collection", *collection,
                  "A folder of specimen folders, or a list file")
      ->required();
  cmd->callback([collection] {
    const CollectionStatus status = GetCollectionStatus(*collection);
    std::fputs(FormatStatusTable(status).c_str(), stdout);
    Require(status.num_failed == 0, status.num_failed,
            " specimen(s) failed; fix them and run `ento3d batch submit ",
            *collection, "` to re-run only those");
  });
}

}  // namespace

void AddBatchCommands(CLI::App& app) {
  CLI::App* batch = app.add_subcommand(
      "batch", "Process a collection of specimens on a Slurm cluster");
  batch->require_subcommand(1);
  AddSubmit(*batch);
  AddStatus(*batch);
}

}  // namespace ento3d::cli
