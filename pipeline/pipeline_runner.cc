#include "pipeline/pipeline_runner.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/rig_config_io.h"
#include "core/subprocess.h"
#include "core/version.h"
#include "pipeline/child_process.h"
#include "pipeline/step_progress.h"
#include "pipeline/step_stamp.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool IsStep(const std::string& name) {
  const auto& names = PipelineStepNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string StepList() {
  std::string list;
  for (const std::string& name : PipelineStepNames())
    list += (list.empty() ? "" : ", ") + name;
  return list;
}

std::string JoinCommand(const std::vector<std::string>& argv) {
  std::string text;
  for (const std::string& arg : argv) text += (text.empty() ? "" : " ") + arg;
  return text;
}

// `arg` with kFolderPlaceholder replaced by the folder's path.
std::string WithFolder(std::string arg, const fs::path& folder) {
  const std::string placeholder = kFolderPlaceholder;
  for (size_t at; (at = arg.find(placeholder)) != std::string::npos;)
    arg.replace(at, placeholder.size(), folder.string());
  return arg;
}

// The stamp that running the step now would be compared against.
StepStamp CurrentStamp(const fs::path& folder, const PlannedStep& step,
                       const std::string& rig_digest) {
  StepStamp stamp;
  stamp.step = step.name;
  stamp.version = ENTO3D_VERSION;
  stamp.commands = step.commands;
  stamp.inputs = FingerprintPaths(folder, step.inputs);
  stamp.outputs = FingerprintPaths(folder, step.outputs);
  if (step.reads_rig) stamp.digests["rig"] = rig_digest;
  return stamp;
}

// Why the step must run, or "" when its stamp is fresh.
std::string WhyRun(const fs::path& folder, const PlannedStep& step,
                   const StepStamp& current, bool forced) {
  if (forced) return "forced";
  StepStamp stamp;
  if (!ReadStamp(folder, step.name, &stamp)) return "no finished run before";
  std::error_code ec;
  for (const std::string& output : step.required_outputs)
    if (!fs::exists(folder / output, ec)) return output + " is missing";
  return StampMismatch(stamp, current);
}

// The overall progress line on stderr: a redrawn line on a terminal, a
// plain line every few seconds otherwise.
class OverallProgress {
 public:
  OverallProgress() : terminal_(isatty(STDERR_FILENO) == 1) {}

  void Show(int index, int count, const std::string& step, const fs::path& log,
            double step_seconds, double run_seconds, double estimate_left) {
    const double period = terminal_ ? 0.5 : 10.0;
    if (run_seconds - last_ < period && last_ >= 0) return;
    last_ = run_seconds;
    const std::string own = LastProgressLine(ReadFileTail(log));
    std::string line = StrCat("run ", index, "/", count, " ", step, " ",
                              FormatDuration(step_seconds));
    if (!own.empty()) line += " [" + own.substr(0, 70) + "]";
    line += ", elapsed " + FormatDuration(run_seconds);
    if (estimate_left >= 0)
      line += ", ~" + FormatDuration(estimate_left) + " left";
    if (terminal_)
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
    else
      std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }

  void Line(const std::string& text) {
    if (terminal_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", text.c_str());
    std::fflush(stderr);
  }

 private:
  const bool terminal_;
  double last_ = -1.0;
};

// The previous successful duration of a step (0 when unknown).
double PreviousSeconds(const fs::path& folder, const std::string& step) {
  StepStamp stamp;
  return ReadStamp(folder, step, &stamp) ? stamp.seconds : 0.0;
}

void WriteLogHeader(const fs::path& log, const std::vector<std::string>& argv) {
  std::ofstream out(log, std::ios::app);
  out << "$ " << JoinCommand(argv) << "\n";
}

// One part of a split densify (RunOptions::dense_part).
RunSummary RunDensePart(const fs::path& folder,
                        const std::vector<PlannedStep>& plan,
                        const fs::path& executable, const std::string& part) {
  const auto start = Clock::now();
  auto densify = std::find_if(plan.begin(), plan.end(), [](const auto& step) {
    return step.name == "densify";
  });
  Require(densify != plan.end() && densify->needed,
          "run --dense-part: this folder's pipeline has no densify step",
          densify != plan.end() ? " (" + densify->reason + ")" : "");
  Require(densify->missing.empty(), "run --dense-part: ", densify->missing);
  std::string slug = part;
  std::replace(slug.begin(), slug.end(), '/', '_');
  const fs::path log = folder / "logs" / ("densify_part_" + slug + ".log");
  std::error_code ec;
  fs::create_directories(log.parent_path(), ec);
  WriteFileAtomically(log, "");
  for (const std::vector<std::string>& command : densify->commands) {
    std::vector<std::string> argv = {executable.string()};
    for (const std::string& arg : command)
      argv.push_back(WithFolder(arg, folder));
    argv.insert(argv.end(), {"--part", part});
    WriteLogHeader(log, argv);
    const ChildResult result = RunChild(
        argv, log, [](int) {}, 0.5);
    Require(result.exit_code == 0, "run: densify part ", part,
            " failed: ", FirstErrorLine(ReadFileToString(log)),
            " (log: ", log.string(), ")");
  }
  RunSummary summary;
  summary.state.state = "done";
  summary.ran = 1;
  summary.seconds = SecondsSince(start);
  return summary;
}

}  // namespace

bool RunOptions::Check(std::string* error) const {
  for (const std::string* name : {&from, &until, &kill_at}) {
    if (!name->empty() && !IsStep(*name)) {
      *error = StrCat("unknown step '", *name, "' (steps: ", StepList(), ")");
      return false;
    }
  }
  for (const std::string& name : force) {
    if (name != "all" && !IsStep(name)) {
      *error = StrCat("--force ", name, ": unknown step (steps: ", StepList(),
                      ", or all)");
      return false;
    }
  }
  int k = 0, n = 0;
  char tail = 0;
  if (!dense_part.empty() &&
      (std::sscanf(dense_part.c_str(), "%d/%d%c", &k, &n, &tail) != 2 ||
       n < 1 || k < 1 || k > n)) {
    *error = StrCat("--dense-part ", dense_part,
                    ": give K/N with 1 <= K <= N, e.g. 2/4");
    return false;
  }
  const auto& names = PipelineStepNames();
  if (!from.empty() && !until.empty() &&
      std::find(names.begin(), names.end(), from) >
          std::find(names.begin(), names.end(), until)) {
    *error = StrCat("--from ", from, " comes after --until ", until);
    return false;
  }
  return true;
}

std::string FirstErrorLine(const std::string& log_text) {
  std::istringstream in(log_text);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find("error:") != std::string::npos) return line;
    if (!line.empty() && line[0] != '$') last = line;
  }
  return last;
}

std::string RunSummary::Report() const {
  std::ostringstream out;
  for (const StepState& step : state.steps) {
    char row[160];
    std::snprintf(row, sizeof(row), "  %-8s %-10s %10s", step.name.c_str(),
                  step.state.c_str(),
                  step.state == "done" || step.state == "failed"
                      ? FormatDuration(step.seconds).c_str()
                      : "");
    out << row;
    if (!step.reason.empty()) out << "  " << step.reason;
    out << "\n";
  }
  out << "run: " << ran << " step(s) run, " << skipped << " up to date, "
      << FormatDuration(seconds) << "\n";
  return out.str();
}

RunSummary RunPipeline(const fs::path& folder, const PipelineConfig& config,
                       const std::vector<CommandSchema>& schemas,
                       const RunOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("run: " + error);
  if (!config.Check(&error)) throw OptionError("pipeline: " + error);
  const auto start = Clock::now();
  const std::vector<PlannedStep> plan = PlanSteps(folder, config, schemas);
  std::error_code ec;
  std::string rig_digest;
  if (fs::exists(folder / "rig.yaml", ec))
    rig_digest =
        TextDigest(RigConfigToYaml(LoadRigConfig(folder / "rig.yaml")));
  const fs::path executable = options.executable.empty()
                                  ? CurrentExecutable()
                                  : fs::path(options.executable);
  if (!options.dense_part.empty())
    return RunDensePart(folder, plan, executable, options.dense_part);
  const bool force_all = std::count(options.force.begin(), options.force.end(),
                                    std::string("all")) > 0;

  RunSummary summary;
  RunState& state = summary.state;
  bool in_range = options.from.empty();
  std::vector<const PlannedStep*> selected;
  for (const PlannedStep& step : plan) {
    if (step.name == options.from) in_range = true;
    StepState entry;
    entry.name = step.name;
    if (!in_range) {
      entry.state = "not selected";
    } else if (!step.needed) {
      entry.state = "not needed";
      entry.reason = step.reason;
    } else {
      selected.push_back(&step);
    }
    state.steps.push_back(entry);
    if (step.name == options.until) in_range = false;
  }
  for (StepState& entry : state.steps)
    if (entry.state == "pending" &&
        std::none_of(
            selected.begin(), selected.end(),
            [&](const PlannedStep* s) { return s->name == entry.name; }))
      entry.state = "not selected";

  if (options.check_only) {
    state.state = "checked";
    for (const PlannedStep* step : selected) {
      const bool forced =
          force_all || std::count(options.force.begin(), options.force.end(),
                                  step->name) > 0;
      const std::string why = WhyRun(
          folder, *step, CurrentStamp(folder, *step, rig_digest), forced);
      StepState* entry = state.Find(step->name);
      entry->state = why.empty() ? "up to date" : "stale";
      entry->reason = why;
      if (!why.empty()) summary.stale.push_back(step->name + ": " + why);
    }
    return summary;
  }

  OverallProgress progress;
  auto write_state = [&] {
    state.seconds = SecondsSince(start);
    WriteRunState(folder, state);
  };
  write_state();
  for (size_t k = 0; k < selected.size(); ++k) {
    const PlannedStep& step = *selected[k];
    StepState* entry = state.Find(step.name);
    const bool forced =
        force_all ||
        std::count(options.force.begin(), options.force.end(), step.name) > 0;
    StepStamp current = CurrentStamp(folder, step, rig_digest);
    const std::string why = WhyRun(folder, step, current, forced);
    if (why.empty()) {
      entry->state = "skipped";
      entry->reason = "up to date";
      ++summary.skipped;
      write_state();
      continue;
    }
    state.step = step.name;
    if (!step.missing.empty()) {
      entry->state = "failed";
      state.state = "failed";
      state.error = step.missing;
      write_state();
      throw Error(StrCat("run: step ", step.name, ": ", step.missing));
    }
    entry->state = "running";
    entry->reason = why;
    write_state();
    const fs::path log = folder / "logs" / (step.name + ".log");
    fs::create_directories(log.parent_path(), ec);
    WriteFileAtomically(log, "");
    // Estimate of what is left: this and the later steps' previous times.
    double previous_left = 0.0;
    bool all_known = true;
    for (size_t j = k; j < selected.size(); ++j) {
      const double s = PreviousSeconds(folder, selected[j]->name);
      previous_left += s;
      all_known = all_known && s > 0;
    }
    const double step_previous = PreviousSeconds(folder, step.name);
    const Fingerprints outputs_before = current.outputs;
    const bool kill_here = options.kill_at == step.name;
    const auto step_start = Clock::now();
    for (const std::vector<std::string>& command : step.commands) {
      std::vector<std::string> argv = {executable.string()};
      for (const std::string& arg : command)
        argv.push_back(WithFolder(arg, folder));
      WriteLogHeader(log, argv);
      auto poll = [&](int pid) {
        if (kill_here &&
            !(FingerprintPaths(folder, step.outputs) == outputs_before)) {
          ::kill(pid, SIGKILL);
          ::raise(SIGKILL);
        }
        const double step_seconds = SecondsSince(step_start);
        const double fraction =
            ProgressFraction(LastProgressLine(ReadFileTail(log)));
        double left = -1.0;
        if (all_known)
          left = std::max(0.0, previous_left - step_previous) +
                 std::max(0.0, step_previous - step_seconds);
        else if (fraction > 0.05 && step.commands.size() == 1)
          left = step_seconds * (1 - fraction) / fraction;
        progress.Show(static_cast<int>(k + 1),
                      static_cast<int>(selected.size()), step.name, log,
                      step_seconds, SecondsSince(start), left);
      };
      const ChildResult result =
          RunChild(argv, log, poll, kill_here ? 0.02 : 0.2);
      if (result.exit_code != 0) {
        entry->state = "failed";
        entry->seconds = SecondsSince(step_start);
        state.state = "failed";
        state.error = FirstErrorLine(ReadFileToString(log));
        if (result.signal != 0 && state.error.empty())
          state.error = StrCat("killed by signal ", result.signal);
        write_state();
        throw Error(StrCat("run: step ", step.name, " failed: ", state.error,
                           " (log: ", log.string(), ")"));
      }
    }
    if (kill_here) ::raise(SIGKILL);  // finished before a poll saw it write
    for (const std::string& output : step.required_outputs) {
      if (fs::exists(folder / output, ec)) continue;
      entry->state = "failed";
      state.state = "failed";
      state.error =
          StrCat("step ", step.name, " finished without writing ", output);
      write_state();
      throw Error(StrCat("run: ", state.error, " (log: ", log.string(), ")"));
    }
    // The inputs as they were when the step started: a change made while it
    // ran leaves the step stale.
    current.outputs = FingerprintPaths(folder, step.outputs);
    current.seconds = SecondsSince(step_start);
    WriteStamp(folder, current);
    entry->state = "done";
    entry->seconds = current.seconds;
    ++summary.ran;
    progress.Line(StrCat("run ", k + 1, "/", selected.size(), " ", step.name,
                         ": done in ", FormatDuration(current.seconds),
                         " (ran because: ", why, ")"));
    write_state();
  }
  state.state = "done";
  state.step = "";
  summary.seconds = SecondsSince(start);
  write_state();
  return summary;
}

}  // namespace ento3d
