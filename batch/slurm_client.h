// The Slurm commands ento3d uses: sbatch to submit, squeue (and sacct where
// accounting is enabled) to see what is queued, running or ended.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ento3d {

struct SlurmCommands {
  std::string sbatch = "sbatch";
  std::string squeue = "squeue";
  std::string sacct = "sacct";
};

// Submits a batch script with `sbatch --parsable` (and `--dependency=` the
// given dependency, e.g. "afterany:123", when not empty); returns the job
// id. Throws Error with sbatch's own message when it fails, or FileError
// when sbatch is not installed (this machine is not a Slurm submit host).
std::string SubmitBatchScript(const std::filesystem::path& script,
                              const SlurmCommands& commands = {},
                              const std::string& dependency = "");

// The queue state ("PENDING", "RUNNING", ...) of every array task of the
// given jobs still in the queue, keyed "JOB_TASK". Jobs that left the queue
// are absent. Throws when squeue is missing or fails.
std::map<std::string, std::string> QueuedTaskStates(
    const std::vector<std::string>& job_ids,
    const SlurmCommands& commands = {});

// Final states ("COMPLETED", "FAILED", "OUT_OF_MEMORY", "TIMEOUT", ...) of
// ended array tasks from sacct, keyed "JOB_TASK"; empty when the cluster
// keeps no accounting (sacct then refuses), which is not an error.
std::map<std::string, std::string> EndedTaskStates(
    const std::vector<std::string>& job_ids,
    const SlurmCommands& commands = {});

}  // namespace ento3d
