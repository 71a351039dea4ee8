// The sbatch script of one job array: one task per specimen, each running
// `ento3d run` on its folder with its log in that folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ento3d {

struct SlurmJobOptions {
  // The job's name in squeue (and how `batch status` finds its jobs).
  std::string job_name = "ento3d";
  // CPUs per task (sbatch --cpus-per-task; also OMP_NUM_THREADS).
  int cpus_per_task = 2;
  // Memory per task in GB (sbatch --mem).
  int memory_gb = 8;
  // Wall-time limit per task (sbatch --time), Slurm's [D-]HH:MM:SS form.
  std::string time_limit = "04:00:00";
  // At most this many tasks at once (the array's %N); 0 = no limit.
  int max_running = 0;
  // Partition (sbatch --partition); empty = the cluster's default.
  std::string partition;
  // Extra sbatch options, one per entry ("--account=insects").
  std::vector<std::string> extra_sbatch_options;
  // Extra arguments for `ento3d run` ("--until", "mesh").
  std::vector<std::string> run_arguments;
  // > 1: split each specimen's densify step over this many array tasks
  // (each matches a range of the views), between a job that runs the steps
  // before densify and one that fuses and finishes; 0 or 1: one task runs
  // the whole pipeline.
  int dense_parts = 0;

  bool Check(std::string* error) const;
};

// What the tasks of one job array run. Default: `ento3d run SPECIMEN` with
// the job's run arguments, one task per specimen.
struct ArrayStage {
  std::string description = "one array task per specimen";
  // Arguments for `ento3d run` after SPECIMEN (replacing the job's).
  std::vector<std::string> run_arguments;
  bool use_job_run_arguments = true;
  // > 0: `parts` tasks per specimen; task t runs `ento3d run SPECIMEN
  // --dense-part K/parts` for specimen t / parts, K = t % parts + 1.
  int dense_parts = 0;
};

// `text` quoted for POSIX sh ('it'\''s').
std::string ShellQuote(const std::string& text);

// The sbatch script for `num_specimens` specimens listed one folder per line
// in `task_list`. Task i runs `ento3d run` on line i+1 (see ArrayStage),
// appending its output to SPECIMEN/logs/slurm-JOB_TASK.log; Slurm's own output
// file (which only says where the task's log is) goes to `slurm_output_folder`.
std::string ArrayJobScript(const SlurmJobOptions& options,
                           const std::filesystem::path& ento3d_executable,
                           const std::filesystem::path& task_list,
                           size_t num_specimens,
                           const std::filesystem::path& slurm_output_folder,
                           const ArrayStage& stage = {});

}  // namespace ento3d
