#include "rigctl/acquisition_run.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/progress.h"
#include "rigctl/acquisition_log.h"
#include "rigctl/acquisition_plan.h"
#include "rigctl/device_error.h"
#include "rigctl/durable_file.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const int ms =
      static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                           now.time_since_epoch())
                           .count() %
                       1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[40];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &tm);
  char with_ms[48];
  std::snprintf(with_ms, sizeof(with_ms), "%s.%03dZ", text, ms);
  return with_ms;
}

// Rounds to GRBL's 3 decimals, so records compare exactly across runs.
double Round3(double v) { return std::round(v * 1000.0) / 1000.0; }

json Record(const PlannedShot& shot, const RigPosition& at,
            const std::string& file, const std::string& checksum) {
  return {{"shot", shot.index},
          {"view", shot.view.name},
          {"slice", shot.slice},
          {"tilt_deg", shot.target.tilt_deg},
          {"pan_deg", shot.target.pan_deg},
          {"rail_mm", shot.target.rail_mm},
          {"measured",
           {{"tilt_deg", Round3(at.tilt_deg)},
            {"pan_deg", Round3(at.pan_deg)},
            {"rail_mm", Round3(at.rail_mm)}}},
          {"file", "raw/" + file},
          {"checksum", checksum},
          {"time", UtcNow()}};
}

// The complete files in raw/ by stem (files are renamed into place only
// once synced, so one that exists is whole; temporaries are skipped).
std::map<std::string, std::string> FilesByStem(const fs::path& raw) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(raw, ec)) {
    const fs::path& p = entry.path();
    if (entry.is_regular_file() &&
        p.filename().string().find(".tmp-") == std::string::npos)
      files[p.stem().string()] = p.filename().string();
  }
  return files;
}

std::string Where(const PlannedShot& shot, int planned) {
  return StrCat("shot ", shot.index + 1, "/", planned, " (", shot.stem,
                ": tilt ", shot.target.tilt_deg, ", pan ", shot.target.pan_deg,
                ", rail ", shot.target.rail_mm, " mm)");
}

// Checks the records against the plan; returns the shots they cover.
std::map<int, bool> DoneShots(const AcquisitionLog& log,
                              const std::vector<PlannedShot>& plan,
                              const fs::path& folder) {
  std::map<int, bool> done;
  for (const json& r : log.records()) {
    const int index = r.value("shot", -1);
    Require<FormatError>(
        index >= 0 && index < static_cast<int>(plan.size()) &&
            r.value("view", "") == plan[index].view.name &&
            r.value("slice", -1) == plan[index].slice,
        log.path().string(), ": record ", r.dump(),
        " does not match rig.yaml's plan (rig.yaml changed since the run "
        "began?); restore rig.yaml or acquire into a new folder");
    Require<FormatError>(!done.count(index), log.path().string(), ": shot ",
                         index, " is recorded twice");
    const fs::path file = folder / r.value("file", "");
    std::error_code ec;
    Require<FileError>(fs::is_regular_file(file, ec), file.string(),
                       ": recorded in acquisition.json but missing; restore "
                       "it from a backup or from the camera's card");
    done[index] = true;
  }
  return done;
}

}  // namespace

std::string AcquisitionSummary::Report() const {
  char text[512];
  std::snprintf(text, sizeof(text),
                "acquire: %d/%d shots done (%d taken now, %d already done, %d "
                "recovered from an interrupted run), %d retries, %s\n"
                "rig: %s; camera: %s\n",
                already_done + adopted + taken, planned, taken, already_done,
                adopted, retries, FormatDuration(seconds).c_str(),
                controller.c_str(), camera.c_str());
  std::string report = text;
  if (log_repaired)
    report += "acquisition.json: a torn last record was dropped (retaken)\n";
  return report;
}

AcquisitionSummary RunAcquisition(const fs::path& folder, const RigModel& rig,
                                  MotionController& controller,
                                  StillCamera& camera,
                                  const AcquisitionOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  const Clock::time_point start = Clock::now();
  const std::vector<PlannedShot> plan = MakeAcquisitionPlan(rig);
  AcquisitionSummary summary;
  summary.planned = static_cast<int>(plan.size());
  summary.controller = controller.Describe();
  summary.camera = camera.Describe();
  const fs::path raw = folder / "raw";
  std::error_code ec;
  fs::create_directories(raw, ec);
  Require<FileError>(!ec, raw.string(), ": cannot create (", ec.message(), ")");
  summary.removed_temporaries = RemoveStaleTemporaries(raw);

  const json header = {{"simulated", options.simulated},
                       {"shots", summary.planned},
                       {"views", rig.views().size()},
                       {"slices", rig.config().acquisition.focus_slices}};
  AcquisitionLog log(folder, header);
  summary.log_repaired = log.repaired();
  const bool was_simulated = log.header().value("simulated", false);
  Require<Error>(was_simulated == options.simulated, log.path().string(),
                 ": the run was ", was_simulated ? "simulated" : "real",
                 "; resume it ", was_simulated ? "with" : "without",
                 " --simulate, or acquire into a new folder");
  const std::map<int, bool> done = DoneShots(log, plan, folder);
  summary.already_done = static_cast<int>(done.size());
  if (!options.resume) {
    Require<Error>(done.empty(), log.path().string(), " already holds ",
                   done.size(), " of ", plan.size(),
                   " shots; pass --resume to continue that run, or acquire "
                   "into a new folder");
  }
  // Files a killed run left without a record: adopted with --resume.
  const std::map<std::string, std::string> left_files = FilesByStem(raw);
  for (const PlannedShot& shot : plan) {
    const auto left = left_files.find(shot.stem);
    Require<FileError>(options.resume || left == left_files.end(), raw.string(),
                       " already holds ",
                       left == left_files.end() ? "" : left->second,
                       " but acquisition.json has no shots; move raw/ away "
                       "or pass --resume to keep those files");
  }

  const int remaining = summary.planned - summary.already_done;
  Progress progress(StrCat("acquire (", summary.already_done, " of ",
                           summary.planned, " done before)"),
                    remaining);
  for (const PlannedShot& shot : plan) {
    if (done.count(shot.index)) continue;
    const std::string resume_hint = StrCat(
        "; ", log.records().size(),
        " shots are safe in acquisition.json; once the cause is fixed, "
        "continue with: ento3d acquire ",
        folder.string(), options.simulated ? " --simulate" : "", " --resume");
    if (options.cancel && options.cancel->load()) {
      throw DeviceError(StrCat("interrupted before ",
                               Where(shot, summary.planned), resume_hint),
                        false);
    }
    // Killed after the file, before its record: the file is kept, and
    // recorded with the position the motors take for it again (the same
    // whole steps), so the record equals an uninterrupted run's.
    const auto left = left_files.find(shot.stem);
    const bool adopt = left != left_files.end();
    for (int attempt = 0;; ++attempt) {
      try {
        controller.MoveTo(shot.target);
        if (options.checkpoint) options.checkpoint("moved", shot.index);
        if (options.policy.settle_ms > 0 && !adopt)
          std::this_thread::sleep_for(
              std::chrono::milliseconds(options.policy.settle_ms));
        const RigPosition at = controller.Position();
        const std::string file =
            adopt ? left->second : camera.Capture({raw, shot.stem, at});
        if (options.checkpoint && !adopt)
          options.checkpoint("captured", shot.index);
        log.Append(Record(shot, at, file, FileChecksum(raw / file)));
        if (options.checkpoint) options.checkpoint("recorded", shot.index);
        break;
      } catch (const DeviceError& e) {
        const bool cancelled = options.cancel && options.cancel->load();
        if (!e.transient() || cancelled ||
            attempt >= options.policy.max_retries) {
          throw DeviceError(
              StrCat(
                  "stopped at ", Where(shot, summary.planned), ": ", e.what(),
                  e.transient() && !cancelled
                      ? StrCat(" (still failing after ", attempt, " retries)")
                      : "",
                  resume_hint),
              false);
        }
        ++summary.retries;
        LogWarning(Where(shot, summary.planned), ": ", e.what(), "; retry ",
                   attempt + 1, "/", options.policy.max_retries);
        std::this_thread::sleep_for(
            std::chrono::milliseconds(options.policy.retry_wait_ms));
      } catch (const FileError& e) {
        throw FileError(StrCat("stopped at ", Where(shot, summary.planned),
                               ": ", e.what(), resume_hint));
      }
    }
    ++(adopt ? summary.adopted : summary.taken);
    progress.Advance();
  }
  progress.Finish();
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace ento3d
