#include "batch/batch.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/subprocess.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

constexpr char kSubmissionsFile[] = "submissions.json";

std::string UtcNow(const char* format) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof(text), format, &tm);
  return text;
}

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(c));
  return text;
}

void WriteSubmissions(const fs::path& state_folder,
                      const std::vector<SubmissionRecord>& records) {
  nlohmann::json json = nlohmann::json::array();
  for (const SubmissionRecord& r : records) {
    json.push_back({{"job_id", r.job_id},
                    {"submitted_at", r.submitted_at},
                    {"script", r.script.string()},
                    {"task_list", r.task_list.string()},
                    {"specimens", r.specimens}});
  }
  WriteFileAtomically(state_folder / kSubmissionsFile, json.dump(2) + "\n");
}

}  // namespace

std::vector<ArrayStage> SplitDenseStages(const SlurmJobOptions& job) {
  static const std::set<std::string> kBeforeDensify = {
      "acquire", "stack", "mask", "pose", "refine"};
  ArrayStage prepare;
  prepare.description = "the steps before densify, one task per specimen";
  prepare.use_job_run_arguments = false;
  const std::vector<std::string>& args = job.run_arguments;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--until" && i + 1 < args.size()) {
      Require<OptionError>(kBeforeDensify.count(args[i + 1]) == 0,
                           "batch: --dense-parts with --until ", args[i + 1],
                           ": the run stops before densify, nothing to split");
      ++i;  // the prepare stage stops at refine instead
      continue;
    }
    prepare.run_arguments.push_back(args[i]);
  }
  prepare.run_arguments.insert(prepare.run_arguments.end(),
                               {"--until", "refine"});
  ArrayStage parts;
  parts.description =
      StrCat("the densify step in ", job.dense_parts, " parts, ",
             job.dense_parts, " tasks per specimen");
  parts.use_job_run_arguments = false;
  parts.dense_parts = job.dense_parts;
  return {prepare, parts};
}

std::vector<SubmissionRecord> ReadSubmissions(const fs::path& state_folder) {
  const fs::path path = state_folder / kSubmissionsFile;
  std::error_code ec;
  if (!fs::exists(path, ec)) return {};
  std::vector<SubmissionRecord> records;
  try {
    const nlohmann::json json = nlohmann::json::parse(ReadFileToString(path));
    for (const nlohmann::json& item : json) {
      SubmissionRecord r;
      r.job_id = item.at("job_id").get<std::string>();
      r.submitted_at = item.at("submitted_at").get<std::string>();
      r.script = item.at("script").get<std::string>();
      r.task_list = item.at("task_list").get<std::string>();
      r.specimens = item.at("specimens").get<std::vector<std::string>>();
      records.push_back(std::move(r));
    }
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(StrCat(path.string(), ": malformed submission record (",
                             e.what(), "); move it aside to start afresh"));
  }
  return records;
}

BatchPlan PlanSubmission(const std::vector<SpecimenFolder>& specimens,
                         const NeedsWorkFunction& needs_work,
                         const std::set<std::string>& queued) {
  BatchPlan plan;
  for (const SpecimenFolder& specimen : specimens) {
    if (queued.count(specimen.name) > 0) {
      plan.queued.push_back(specimen.name);
    } else if (needs_work(specimen)) {
      plan.to_submit.push_back(specimen);
    } else {
      plan.up_to_date.push_back(specimen.name);
    }
  }
  return plan;
}

namespace {

// For each specimen name, the task "JOB_i" of its latest submission.
std::map<std::string, std::string> LatestTasks(
    const std::vector<SubmissionRecord>& submissions) {
  std::map<std::string, std::string> latest;
  for (const SubmissionRecord& r : submissions) {
    for (size_t i = 0; i < r.specimens.size(); ++i)
      latest[r.specimens[i]] = StrCat(r.job_id, "_", i);
  }
  return latest;
}

std::vector<std::string> JobIds(
    const std::vector<SubmissionRecord>& submissions) {
  std::vector<std::string> ids;
  for (const SubmissionRecord& r : submissions) ids.push_back(r.job_id);
  return ids;
}

// The first line of a task's log that reports an error ("ento3d: error:
// ..."), for a task that failed before ento3d could record it; empty if none.
std::string FirstErrorLine(const fs::path& log_path) {
  std::ifstream in(log_path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("error:") != std::string::npos) return line;
  }
  return "";
}

}  // namespace

BatchSubmitSummary SubmitCollection(const fs::path& collection,
                                    const BatchSubmitOptions& options,
                                    const NeedsWorkFunction& needs_work) {
  std::string error;
  Require<OptionError>(options.job.Check(&error), error);
  const std::vector<SpecimenFolder> specimens = FindSpecimens(collection);
  const fs::path state_folder = BatchStateFolder(collection);
  std::vector<SubmissionRecord> submissions = ReadSubmissions(state_folder);

  // Specimens whose latest task is still pending or running are not
  // submitted twice.
  std::set<std::string> queued;
  if (!submissions.empty()) {
    const auto states = QueuedTaskStates(JobIds(submissions), options.commands);
    for (const auto& [name, task] : LatestTasks(submissions)) {
      if (states.count(task) > 0) queued.insert(name);
    }
  }

  BatchSubmitSummary summary;
  summary.plan = PlanSubmission(specimens, needs_work, queued);
  if (summary.plan.to_submit.empty()) return summary;

  const fs::path ento3d = options.ento3d_executable.empty()
                              ? CurrentExecutable()
                              : fs::absolute(options.ento3d_executable);
  // One folder per submission; a second one within the same second gets a
  // suffix.
  const std::string stamp = UtcNow("%Y%m%dT%H%M%SZ");
  fs::path submission_folder = state_folder / stamp;
  for (int n = 2; fs::exists(submission_folder); ++n)
    submission_folder = state_folder / StrCat(stamp, "-", n);
  const fs::path task_list = submission_folder / "tasks.txt";
  const size_t num_specimens = summary.plan.to_submit.size();
  summary.script_path = submission_folder / "job.sbatch";
  summary.script = ArrayJobScript(options.job, ento3d, task_list, num_specimens,
                                  state_folder / "slurm");
  if (options.job.dense_parts > 1) {
    for (const ArrayStage& stage : SplitDenseStages(options.job)) {
      summary.stage_script_paths.push_back(
          submission_folder /
          StrCat("stage", summary.stage_scripts.size() + 1, ".sbatch"));
      summary.stage_scripts.push_back(
          ArrayJobScript(options.job, ento3d, task_list, num_specimens,
                         state_folder / "slurm", stage));
    }
  }
  if (options.dry_run) return summary;

  std::string tasks;
  for (const SpecimenFolder& s : summary.plan.to_submit)
    tasks += s.path.string() + "\n";
  fs::create_directories(state_folder / "slurm");
  WriteFileAtomically(task_list, tasks);
  WriteFileAtomically(summary.script_path, summary.script);
  try {
    // Each stage waits for the whole previous one, failed tasks included
    // (afterany, not afterok): one specimen's failure must not hold back
    // the others, and each task checks its own specimen's inputs.
    std::string dependency;
    for (size_t i = 0; i < summary.stage_scripts.size(); ++i) {
      WriteFileAtomically(summary.stage_script_paths[i],
                          summary.stage_scripts[i]);
      summary.stage_job_ids.push_back(SubmitBatchScript(
          summary.stage_script_paths[i], options.commands, dependency));
      dependency = "afterany:" + summary.stage_job_ids.back();
    }
    summary.job_id =
        SubmitBatchScript(summary.script_path, options.commands, dependency);
  } catch (...) {
    // Not submitted: leave no task list that looks like a submission.
    std::error_code ec;
    fs::remove_all(submission_folder, ec);
    throw;
  }

  SubmissionRecord record;
  record.job_id = summary.job_id;
  record.submitted_at = UtcNow("%Y-%m-%dT%H:%M:%SZ");
  record.script = summary.script_path;
  record.task_list = task_list;
  for (const SpecimenFolder& s : summary.plan.to_submit)
    record.specimens.push_back(s.name);
  submissions.push_back(record);
  WriteSubmissions(state_folder, submissions);
  return summary;
}

SpecimenStatus DescribeSpecimen(const std::string& name, const RunStatus& run,
                                const std::string& task,
                                const std::string& queue_state,
                                const std::string& ended_state) {
  SpecimenStatus status;
  status.name = name;
  status.task = task;
  status.step = run.step;
  if (!queue_state.empty()) {
    // The queue knows best while the task exists; a task that started shows
    // the step its run record names.
    status.state = queue_state == "PENDING" ? "pending" : "running";
    if (queue_state == "PENDING") status.step.clear();
    if (queue_state != "PENDING" && queue_state != "RUNNING")
      status.detail = Lower(queue_state);
    return status;
  }
  switch (run.state) {
    case RunState::kDone:
      status.state = "done";
      break;
    case RunState::kFailed:
      status.state = "failed";
      status.detail = run.error;
      break;
    case RunState::kRunning:
      if (task.empty()) {
        // Run by hand outside Slurm: trust the record.
        status.state = "running";
      } else {
        status.state = "failed";
        status.detail =
            StrCat("task ", task, " ended while ",
                   run.step.empty() ? "a step" : run.step, " was running (",
                   ended_state.empty() ? "killed, timed out or node lost"
                                       : Lower(ended_state),
                   "); see logs/slurm-", task,
                   ".log; `ento3d batch submit` resumes it");
      }
      break;
    case RunState::kNever:
      if (task.empty()) {
        status.state = "new";
      } else {
        status.state = "failed";
        status.detail = StrCat("task ", task, " ended before ento3d ran (",
                               ended_state.empty() ? "see .ento3d-batch/slurm/"
                                                   : Lower(ended_state),
                               ")");
      }
      break;
  }
  return status;
}

CollectionStatus GetCollectionStatus(const fs::path& collection,
                                     const SlurmCommands& commands) {
  const std::vector<SpecimenFolder> specimens = FindSpecimens(collection);
  const std::vector<SubmissionRecord> submissions =
      ReadSubmissions(BatchStateFolder(collection));
  const std::map<std::string, std::string> latest = LatestTasks(submissions);
  std::map<std::string, std::string> queue, ended;
  if (!submissions.empty()) {
    queue = QueuedTaskStates(JobIds(submissions), commands);
    ended = EndedTaskStates(JobIds(submissions), commands);
  }
  CollectionStatus status;
  for (const SpecimenFolder& specimen : specimens) {
    const auto task_it = latest.find(specimen.name);
    const std::string task = task_it == latest.end() ? "" : task_it->second;
    const auto queue_it = queue.find(task);
    const auto ended_it = ended.find(task);
    const RunStatus run = ReadRunStatus(specimen.path);
    SpecimenStatus row =
        DescribeSpecimen(specimen.name, run, task,
                         queue_it == queue.end() ? "" : queue_it->second,
                         ended_it == ended.end() ? "" : ended_it->second);
    if (row.state == "failed" && run.state == RunState::kNever) {
      // Failed before `ento3d run` wrote its record: quote the task's log.
      const std::string line = FirstErrorLine(specimen.path / "logs" /
                                              StrCat("slurm-", task, ".log"));
      if (!line.empty()) row.detail = line;
    }
    if (row.state == "failed") ++status.num_failed;
    if (row.state == "done") ++status.num_done;
    if (row.state == "pending" || row.state == "running") ++status.num_active;
    status.specimens.push_back(std::move(row));
  }
  return status;
}

std::string FormatStatusTable(const CollectionStatus& status) {
  const std::vector<std::string> headers = {"specimen", "state", "step", "task",
                                            "detail"};
  std::vector<std::vector<std::string>> rows;
  for (const SpecimenStatus& s : status.specimens)
    rows.push_back({s.name, s.state, s.step.empty() ? "-" : s.step,
                    s.task.empty() ? "-" : s.task, s.detail});
  std::vector<size_t> widths;
  for (const std::string& h : headers) widths.push_back(h.size());
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c)
      widths[c] = std::max(widths[c], row[c].size());
  }
  std::ostringstream out;
  auto print = [&](const std::vector<std::string>& row) {
    for (size_t c = 0; c < row.size(); ++c) {
      out << row[c];
      if (c + 1 < row.size())
        out << std::string(widths[c] - row[c].size() + 2, ' ');
    }
    out << "\n";
  };
  print(headers);
  for (const auto& row : rows) print(row);
  const int others = static_cast<int>(status.specimens.size()) -
                     status.num_done - status.num_failed - status.num_active;
  out << status.specimens.size() << " specimens: " << status.num_done
      << " done, " << status.num_active << " pending or running, "
      << status.num_failed << " failed, " << others << " not started\n";
  return out.str();
}

}  // namespace ento3d
