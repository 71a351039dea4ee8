#include "rigctl/grbl_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "core/error.h"
#include "core/logging.h"
#include "rigctl/device_error.h"

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

void Sleep(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

int AxisIndex(char letter) { return letter - 'X'; }

[[noreturn]] void Hard(const std::string& message) {
  throw DeviceError(message, /*transient=*/false);
}

}  // namespace

bool GrblOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = "hardware.motion." + why;
    return false;
  };
  const GrblAxis* axes[] = {&tilt, &pan, &rail};
  const char* names[] = {"tilt", "pan", "rail"};
  for (int i = 0; i < 3; ++i) {
    if (axes[i]->letter < 'X' || axes[i]->letter > 'Z')
      return fail(
          StrCat(names[i], ".axis = ", axes[i]->letter, ": use X, Y or Z"));
    if (!(std::isfinite(axes[i]->scale) && axes[i]->scale != 0))
      return fail(StrCat(names[i], ".scale = ", axes[i]->scale,
                         ": must be a non-zero number"));
    for (int j = 0; j < i; ++j)
      if (axes[i]->letter == axes[j]->letter)
        return fail(StrCat(names[i], ".axis and ", names[j], ".axis are both ",
                           axes[i]->letter, ": give each its own axis"));
  }
  if (on_connect != "home" && on_connect != "unlock" && on_connect != "none")
    return fail(
        StrCat("on_connect = ", on_connect, ": use home, unlock or none"));
  if (boot_wait_ms < 0 || reply_timeout_ms <= 0 || poll_interval_ms <= 0 ||
      !(move_timeout_s > 0) || !(position_tolerance > 0))
    return fail(
        "boot_wait_ms, reply_timeout_ms, poll_interval_ms, move_timeout_s and "
        "position_tolerance must be positive");
  return true;
}

GrblController::GrblController(std::unique_ptr<SerialTransport> transport,
                               GrblOptions options)
    : transport_(std::move(transport)), options_(std::move(options)) {
  std::string error;
  if (!options_.Check(&error)) throw OptionError(error);
}

std::string GrblController::Describe() const {
  return StrCat("GRBL ", version_.empty() ? "(not connected)" : version_,
                " on ", transport_->Name());
}

void GrblController::WaitForBanner() {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(options_.reply_timeout_ms);
  std::string line;
  while (Clock::now() < deadline) {
    if (!transport_->ReadLine(&line, options_.reply_timeout_ms)) break;
    const std::string version = GrblBannerVersion(line);
    if (version.empty()) continue;  // noise from the boot, old replies
    if (version.rfind("1.1", 0) != 0) {
      Hard(StrCat(transport_->Name(), ": found Grbl ", version,
                  "; ento3d speaks GRBL 1.1: flash grbl 1.1 onto the board"));
    }
    version_ = version;
    return;
  }
  Hard(StrCat(transport_->Name(), ": no GRBL banner within ",
              options_.reply_timeout_ms,
              " ms after a reset; is it a GRBL 1.1 board at ",
              "hardware.serial.baud (115200), and is it powered?"));
}

void GrblController::Connect() {
  for (int waited = 0; waited < options_.boot_wait_ms; waited += 50) {
    if (Cancelled()) Hard("interrupted while connecting");
    Sleep(50);
  }
  transport_->DiscardInput();
  transport_->Write("\x18");  // soft reset: a known state and a fresh banner
  WaitForBanner();
  status_ = QueryStatus();
  const bool alarm = status_.BaseState() == "Alarm";
  if (options_.on_connect == "home") {
    LogInfo("grbl: homing ($H)");
    Command("$H", static_cast<int>(options_.move_timeout_s * 1000));
  } else if (alarm && options_.on_connect == "unlock") {
    Command("$X", options_.reply_timeout_ms);
  } else if (alarm) {
    Hard(StrCat(Describe(),
                " is in alarm (locked after reset); home it ($H) or set "
                "hardware.motion.on_connect to home or unlock"));
  }
  ReadStepsPerUnit();
  status_ = QueryStatus();
  LogDebug("grbl: connected, ", Describe(), ", state ", status_.state);
}

void GrblController::ReadStepsPerUnit() {
  std::vector<std::string> settings;
  try {
    Command("$$", options_.reply_timeout_ms, &settings);
  } catch (const DeviceError& e) {
    LogWarning("grbl: cannot read $100-$102 (", e.what(),
               "); moves must end within hardware.motion.position_tolerance");
    return;
  }
  for (const std::string& s : settings) {  // "$100=250.000": X steps/unit
    if (s.size() > 5 && s.compare(0, 3, "$10") == 0 && s[3] >= '0' &&
        s[3] <= '2' && s[4] == '=')
      steps_per_unit_[s[3] - '0'] = std::strtod(s.c_str() + 5, nullptr);
  }
  LogDebug("grbl: steps per unit ", steps_per_unit_[0], ", ",
           steps_per_unit_[1], ", ", steps_per_unit_[2]);
}

double GrblController::Tolerance(int k) const {
  const double steps = steps_per_unit_[k];
  // Half a step, plus the report's rounding to 3 decimals.
  const double half_step = steps > 0 ? 0.5 / steps + 0.0005 + 1e-9 : 0.0;
  return std::max(options_.position_tolerance, half_step);
}

void GrblController::CheckUnsolicited(const std::string& line) {
  const int alarm = GrblAlarmCode(line);
  if (alarm >= 0) {
    Hard(
        StrCat(Describe(), ": ALARM:", alarm, " (", GrblAlarmText(alarm), ")"));
  }
  if (!GrblBannerVersion(line).empty()) {
    Hard(StrCat(transport_->Name(),
                ": the controller reset itself (power or USB glitch); the "
                "motors' position is lost"));
  }
}

void GrblController::Command(const std::string& line, int timeout_ms,
                             std::vector<std::string>* replies) {
  transport_->Write(line + "\n");
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::string reply;
  while (true) {
    const int left =
        static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                             deadline - Clock::now())
                             .count());
    if (left <= 0 || !transport_->ReadLine(&reply, left)) {
      throw DeviceError(StrCat(Describe(), ": no reply to '", line, "' within ",
                               timeout_ms, " ms"),
                        /*transient=*/true);
    }
    if (reply == "ok") return;
    const int error = GrblErrorCode(reply);
    if (error >= 0) {
      Hard(StrCat(Describe(), " rejected '", line, "': error:", error, " (",
                  GrblErrorText(error), ")"));
    }
    CheckUnsolicited(reply);
    if (reply.rfind("[MSG:", 0) == 0) LogDebug("grbl: ", reply);
    if (replies) replies->push_back(reply);
  }
}

GrblStatus GrblController::QueryStatus() {
  transport_->Write("?");
  std::string reply;
  GrblStatus status;
  while (transport_->ReadLine(&reply, options_.reply_timeout_ms)) {
    if (ParseGrblStatus(reply, &status)) {
      if (status.has_work_offset) work_offset_ = status.work_offset;
      return status;
    }
    CheckUnsolicited(reply);  // a late `ok` or a message is skipped
  }
  throw DeviceError(StrCat(Describe(), ": no status report within ",
                           options_.reply_timeout_ms, " ms"),
                    /*transient=*/true);
}

std::array<double, 3> GrblController::WorkPosition(
    const std::array<double, 3>& p) const {
  std::array<double, 3> work = p;
  if (status_.has_machine_position)
    for (int i = 0; i < 3; ++i) work[i] -= work_offset_[i];
  return work;
}

RigPosition GrblController::ToRig(const std::array<double, 3>& p) const {
  const std::array<double, 3> work = WorkPosition(p);
  auto get = [&](const GrblAxis& axis) {
    return work[AxisIndex(axis.letter)] / axis.scale;
  };
  return {get(options_.tilt), get(options_.pan), get(options_.rail)};
}

RigPosition GrblController::Position() {
  status_ = QueryStatus();
  return ToRig(status_.position);
}

std::array<double, 3> GrblController::ToGrbl(const RigPosition& rig) const {
  std::array<double, 3> grbl{};
  grbl[AxisIndex(options_.tilt.letter)] = rig.tilt_deg * options_.tilt.scale;
  grbl[AxisIndex(options_.pan.letter)] = rig.pan_deg * options_.pan.scale;
  grbl[AxisIndex(options_.rail.letter)] = rig.rail_mm * options_.rail.scale;
  return grbl;
}

std::string GrblController::MoveLine(const RigPosition& target) const {
  const std::array<double, 3> grbl = ToGrbl(target);
  char line[128];
  std::snprintf(line, sizeof(line), "G90 G0 X%.3f Y%.3f Z%.3f", grbl[0],
                grbl[1], grbl[2]);
  return line;
}

void GrblController::WaitUntilIdleAt(const RigPosition& target) {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(
                         static_cast<long>(options_.move_timeout_s * 1000));
  std::array<double, 3> goal = ToGrbl(target);  // as sent: 3 decimals
  for (double& g : goal) g = std::round(g * 1000.0) / 1000.0;
  int missed_reports = 0, idle_elsewhere = 0;
  while (true) {
    if (Cancelled()) {
      Abort();
      Hard("interrupted during a move (feed hold and reset sent)");
    }
    try {
      status_ = QueryStatus();
      missed_reports = 0;
    } catch (const DeviceError& e) {
      if (!e.transient() || ++missed_reports >= 3) throw;
      continue;
    }
    const std::string state = status_.BaseState();
    if (state == "Alarm") {
      Hard(StrCat(Describe(), " went into alarm during the move; re-home ",
                  "it ($H) before resuming"));
    }
    if (state == "Idle") {
      const std::array<double, 3> work = WorkPosition(status_.position);
      bool arrived = true;
      for (int k = 0; k < 3; ++k)
        arrived = arrived && std::abs(work[k] - goal[k]) <= Tolerance(k);
      if (arrived) return;
      const RigPosition at = ToRig(status_.position);
      // Idle elsewhere: the line never arrived (MoveTo may be retried, the
      // move is absolute). A few polls first: GRBL can report Idle for an
      // instant before a just-queued block starts.
      if (++idle_elsewhere >= 3) {
        throw DeviceError(
            StrCat(Describe(), ": idle at tilt ", at.tilt_deg, ", pan ",
                   at.pan_deg, ", rail ", at.rail_mm,
                   " instead of the move's target (the line was lost)"),
            /*transient=*/true);
      }
    }
    if (Clock::now() > deadline) {
      Abort();  // a stalled or runaway move must not go on
      Hard(StrCat(Describe(), ": move not finished after ",
                  options_.move_timeout_s, " s (state ", status_.state,
                  "); stopped it (feed hold and reset); check the motors, "
                  "the driver's power and hardware.motion.move_timeout_s"));
    }
    Sleep(options_.poll_interval_ms);
  }
}

void GrblController::MoveTo(const RigPosition& target) {
  const std::string line = MoveLine(target);
  try {
    Command(line, options_.reply_timeout_ms);
  } catch (const DeviceError& e) {
    if (!e.transient()) throw;
    // A lost `ok`: the move may still run; the status polls tell.
    LogWarning(e.what(), "; checking where the motors go");
  }
  WaitUntilIdleAt(target);
}

void GrblController::Abort() {
  try {
    transport_->Write("!");  // feed hold: decelerate without losing steps
    for (int i = 0; i < 20; ++i) {
      const GrblStatus status = QueryStatus();
      if (status.state == "Hold:0" || status.BaseState() == "Idle" ||
          status.BaseState() == "Alarm")
        break;
      Sleep(options_.poll_interval_ms);
    }
    transport_->Write("\x18");  // soft reset: flush the queued moves
    std::string line;           // its banner confirms the reset
    while (transport_->ReadLine(&line, options_.reply_timeout_ms) &&
           GrblBannerVersion(line).empty()) {
    }
  } catch (const std::exception& e) {
    LogWarning("grbl: abort: ", e.what());
  }
}

}  // namespace ento3d
