#include "batch/slurm_client.h"

#include <sstream>

#include "core/error.h"
#include "core/subprocess.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

std::string FirstLine(const std::string& text) {
  const size_t begin = text.find_first_not_of("\n");
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find('\n', begin) - begin);
}

std::string JoinIds(const std::vector<std::string>& ids) {
  std::string joined;
  for (const std::string& id : ids) joined += (joined.empty() ? "" : ",") + id;
  return joined;
}

void RequireTool(const std::string& tool) {
  Require<FileError>(FindExecutable(tool).has_value(), tool,
                     " not found: this machine is not a Slurm submit host "
                     "(install slurm-client and point SLURM_CONF at the "
                     "cluster's slurm.conf)");
}

// Parses "ID STATE" lines.
std::map<std::string, std::string> ParseStateLines(const std::string& text) {
  std::map<std::string, std::string> states;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string id, state;
    if (fields >> id >> state) states[id] = state;
  }
  return states;
}

}  // namespace

std::string SubmitBatchScript(const fs::path& script,
                              const SlurmCommands& commands,
                              const std::string& dependency) {
  RequireTool(commands.sbatch);
  std::vector<std::string> argv = {commands.sbatch, "--parsable"};
  if (!dependency.empty()) argv.push_back("--dependency=" + dependency);
  argv.push_back(script.string());
  const SubprocessResult result = RunSubprocess(argv);
  Require<Error>(result.ok(), "sbatch refused ", script.string(), " (",
                 result.Describe(), "): ", FirstLine(result.output));
  // --parsable prints "ID" or "ID;CLUSTER", possibly after warnings.
  std::istringstream lines(result.output);
  std::string line, id;
  while (std::getline(lines, line)) {
    const std::string candidate = line.substr(0, line.find(';'));
    if (!candidate.empty() &&
        candidate.find_first_not_of("0123456789") == std::string::npos)
      id = candidate;
  }
  Require<Error>(!id.empty(), "sbatch printed no job id for ", script.string(),
                 ": ", FirstLine(result.output));
  return id;
}

std::map<std::string, std::string> QueuedTaskStates(
    const std::vector<std::string>& job_ids, const SlurmCommands& commands) {
  if (job_ids.empty()) return {};
  RequireTool(commands.squeue);
  // --array lists every array task on its own line, pending ones too;
  // --states=all would also list recently ended ones, which sacct and the
  // specimen folders describe better.
  const SubprocessResult result =
      RunSubprocess({commands.squeue, "--noheader", "--array",
                     "--jobs=" + JoinIds(job_ids), "--format=%i %T"});
  if (!result.ok()) {
    // squeue refuses a list in which every job has left the queue.
    if (result.output.find("Invalid job id") != std::string::npos) return {};
    throw Error(StrCat("squeue failed (", result.Describe(),
                       "): ", FirstLine(result.output)));
  }
  return ParseStateLines(result.output);
}

std::map<std::string, std::string> EndedTaskStates(
    const std::vector<std::string>& job_ids, const SlurmCommands& commands) {
  if (job_ids.empty() || !FindExecutable(commands.sacct)) return {};
  const SubprocessResult result = RunSubprocess(
      {commands.sacct, "--noheader", "--allocations", "--parsable2",
       "--jobs=" + JoinIds(job_ids), "--format=JobID,State"});
  if (!result.ok()) return {};  // accounting disabled: nothing to add
  std::string text = result.output;
  for (char& c : text) {
    if (c == '|') c = ' ';
  }
  return ParseStateLines(text);
}

}  // namespace ento3d
