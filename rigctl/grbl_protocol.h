// GRBL 1.1 messages (github.com/gnea/grbl/wiki, "Interface"): the welcome
// banner, `?` status reports, and the meanings of error:N and ALARM:N.
#pragma once

#include <array>
#include <string>

namespace ento3d {

// "Grbl 1.1h ['$' for help]" -> "1.1h"; empty when the line is no banner.
std::string GrblBannerVersion(const std::string& line);

// A parsed status report "<Idle|MPos:1.000,2.000,0.000|FS:0,0|WCO:...>".
struct GrblStatus {
  std::string
      state;  // Idle, Run, Hold:0, Jog, Alarm, Door:0, Check, Home, Sleep
  bool has_machine_position = false;  // MPos given (else WPos)
  std::array<double, 3> position{};   // MPos or WPos, X Y Z
  bool has_work_offset = false;
  std::array<double, 3> work_offset{};  // WCO, when reported

  // The bare state without its sub-state ("Hold:0" -> "Hold").
  std::string BaseState() const;
};

// False when `line` is not a well-formed status report.
bool ParseGrblStatus(const std::string& line, GrblStatus* status);

// "error:20" -> 20 (else -1); "ALARM:1" -> 1 (else -1).
int GrblErrorCode(const std::string& line);
int GrblAlarmCode(const std::string& line);

// The firmware's meaning of a code, from the GRBL 1.1 documentation.
std::string GrblErrorText(int code);
std::string GrblAlarmText(int code);

}  // namespace ento3d
