#include "batch/slurm_script.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/error.h"

namespace ento3d {
namespace {

// Slurm's [D-]H[H][:MM[:SS]] time form. Hand-written: std::regex costs more
// to compile than the rest of the file.
bool IsSlurmTime(const std::string& text) {
  const auto digits = [&](size_t at) {
    size_t end = at;
    while (end < text.size() &&
           std::isdigit(static_cast<unsigned char>(text[end])))
      ++end;
    return end - at;
  };
  size_t at = 0;
  const size_t dash = text.find('-');
  if (dash != std::string::npos) {
    if (dash == 0 || digits(0) != dash) return false;
    at = dash + 1;
  }
  const size_t hours = digits(at);
  if (hours < 1 || hours > 2) return false;
  at += hours;
  for (int group = 0; group < 2 && at < text.size(); ++group) {
    if (text[at] != ':' || digits(at + 1) != 2) return false;
    at += 3;
  }
  return at == text.size();
}

}  // namespace

bool SlurmJobOptions::Check(std::string* error) const {
  if (job_name.empty() ||
      job_name.find_first_of(" \t\n'\"\\$`") != std::string::npos) {
    *error = StrCat("batch job name \"", job_name,
                    "\" must be non-empty, without spaces or quotes");
    return false;
  }
  if (cpus_per_task < 1) {
    *error = StrCat("batch cpus per task = ", cpus_per_task, "; must be >= 1");
    return false;
  }
  if (memory_gb < 1) {
    *error = StrCat("batch memory = ", memory_gb, " GB; must be >= 1");
    return false;
  }
  if (!IsSlurmTime(time_limit)) {
    *error = StrCat("batch time limit \"", time_limit,
                    "\" is not Slurm's [D-]HH:MM:SS form (e.g. 04:00:00)");
    return false;
  }
  if (dense_parts < 0 || dense_parts > 1000) {
    *error = StrCat("batch dense parts = ", dense_parts,
                    "; must be 0 or 1 (no split) up to 1000");
    return false;
  }
  if (max_running < 0) {
    *error = StrCat("batch max running = ", max_running,
                    "; must be >= 0 (0 = no limit)");
    return false;
  }
  for (const std::string& option : extra_sbatch_options) {
    if (option.rfind("-", 0) != 0 || option.find('\n') != std::string::npos) {
      *error = StrCat("extra sbatch option \"", option,
                      "\" must start with '-' and be one line");
      return false;
    }
  }
  return true;
}

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

std::string ArrayJobScript(const SlurmJobOptions& options,
                           const std::filesystem::path& ento3d_executable,
                           const std::filesystem::path& task_list,
                           size_t num_specimens,
                           const std::filesystem::path& slurm_output_folder,
                           const ArrayStage& stage) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require<OptionError>(num_specimens > 0,
                       "a job array needs at least one task");
  const size_t parts = std::max(1, stage.dense_parts);
  const size_t num_tasks = num_specimens * parts;
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `ento3d batch submit`: " << stage.description << ".\n"
    << "#SBATCH --job-name=" << options.job_name << "\n"
    << "#SBATCH --array=0-" << num_tasks - 1;
  if (options.max_running > 0) s << "%" << options.max_running;
  s << "\n"
    << "#SBATCH --cpus-per-task=" << options.cpus_per_task << "\n"
    << "#SBATCH --mem=" << options.memory_gb << "G\n"
    << "#SBATCH --time=" << options.time_limit << "\n";
  if (!options.partition.empty())
    s << "#SBATCH --partition=" << options.partition << "\n";
  for (const std::string& option : options.extra_sbatch_options)
    s << "#SBATCH " << option << "\n";
  s << "#SBATCH --output=" << (slurm_output_folder / "slurm-%A_%a.out").string()
    << "\n"
    << "set -euo pipefail\n"
    << "specimen=$(sed -n \"$((SLURM_ARRAY_TASK_ID / " << parts << " + 1))p\" "
    << ShellQuote(task_list.string()) << ")\n"
    << "if [ -z \"$specimen\" ] || [ ! -d \"$specimen\" ]; then\n"
    << "  echo \"ento3d batch: task $SLURM_ARRAY_TASK_ID has no specimen "
       "folder ('$specimen')\" >&2\n"
    << "  exit 2\n"
    << "fi\n"
    << "log=\"$specimen/logs/slurm-${SLURM_ARRAY_JOB_ID}_"
       "${SLURM_ARRAY_TASK_ID}.log\"\n"
    << "mkdir -p \"$specimen/logs\"\n"
    << "echo \"ento3d batch: $specimen -> $log\"\n"
    << "exec >>\"$log\" 2>&1\n"
    << "echo \"ento3d batch: job ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID} "
       "on $(hostname) at $(date -u +%Y-%m-%dT%H:%M:%SZ)\"\n"
    << "export OMP_NUM_THREADS=\"${SLURM_CPUS_PER_TASK:-"
    << options.cpus_per_task << "}\"\n"
    << "exec " << ShellQuote(ento3d_executable.string())
    << " run \"$specimen\"";
  if (stage.dense_parts > 0)
    s << " --dense-part \"$((SLURM_ARRAY_TASK_ID % " << parts << " + 1))/"
      << parts << "\"";
  if (stage.use_job_run_arguments) {
    for (const std::string& argument : options.run_arguments)
      s << " " << ShellQuote(argument);
  }
  for (const std::string& argument : stage.run_arguments)
    s << " " << ShellQuote(argument);
  s << "\n";
  return s.str();
}

}  // namespace ento3d
