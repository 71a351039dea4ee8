#include "rigctl/grbl_protocol.h"

#include <cstdlib>
#include <sstream>
#include <vector>

namespace ento3d {
namespace {

int CodeAfter(const std::string& line, const std::string& prefix) {
  if (line.rfind(prefix, 0) != 0 || line.size() == prefix.size()) return -1;
  char* end = nullptr;
  const long code = std::strtol(line.c_str() + prefix.size(), &end, 10);
  return *end == '\0' && code >= 0 ? static_cast<int>(code) : -1;
}

bool ParseTriple(const std::string& text, std::array<double, 3>* out) {
  std::istringstream in(text);
  std::string item;
  int i = 0;
  while (std::getline(in, item, ',')) {
    if (i >= 3) return true;  // extra axes (A, B) are ignored
    char* end = nullptr;
    (*out)[i++] = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0') return false;
  }
  return i == 3;
}

}  // namespace

std::string GrblBannerVersion(const std::string& line) {
  const std::string prefix = "Grbl ";
  if (line.rfind(prefix, 0) != 0) return "";
  const size_t end = line.find(' ', prefix.size());
  return line.substr(prefix.size(), end == std::string::npos
                                        ? std::string::npos
                                        : end - prefix.size());
}

std::string GrblStatus::BaseState() const {
  return state.substr(0, state.find(':'));
}

bool ParseGrblStatus(const std::string& line, GrblStatus* status) {
  if (line.size() < 3 || line.front() != '<' || line.back() != '>')
    return false;
  std::vector<std::string> fields;
  std::istringstream in(line.substr(1, line.size() - 2));
  std::string field;
  while (std::getline(in, field, '|')) fields.push_back(field);
  if (fields.empty() || fields[0].empty()) return false;
  GrblStatus parsed;
  parsed.state = fields[0];
  bool has_position = false;
  for (size_t i = 1; i < fields.size(); ++i) {
    const std::string& f = fields[i];
    if (f.rfind("MPos:", 0) == 0 || f.rfind("WPos:", 0) == 0) {
      if (!ParseTriple(f.substr(5), &parsed.position)) return false;
      parsed.has_machine_position = f[0] == 'M';
      has_position = true;
    } else if (f.rfind("WCO:", 0) == 0) {
      if (!ParseTriple(f.substr(4), &parsed.work_offset)) return false;
      parsed.has_work_offset = true;
    }
  }
  if (!has_position) return false;
  *status = parsed;
  return true;
}

int GrblErrorCode(const std::string& line) { return CodeAfter(line, "error:"); }
int GrblAlarmCode(const std::string& line) { return CodeAfter(line, "ALARM:"); }

std::string GrblErrorText(int code) {
  switch (code) {
    case 1:
      return "G-code words consist of a letter and a value; letter was not "
             "found";
    case 2:
      return "numeric value format is not valid or missing an expected value";
    case 3:
      return "Grbl '$' system command was not recognized or supported";
    case 4:
      return "negative value received for an expected positive value";
    case 5:
      return "homing cycle is not enabled via settings ($22)";
    case 6:
      return "minimum step pulse time must be greater than 3 usec";
    case 7:
      return "EEPROM read failed; reset and restored to default values";
    case 8:
      return "Grbl '$' command cannot be used unless Grbl is IDLE";
    case 9:
      return "G-code locked out during alarm or jog state";
    case 10:
      return "soft limits cannot be enabled without homing also enabled";
    case 11:
      return "max characters per line exceeded";
    case 12:
      return "Grbl '$' setting value exceeds the maximum step rate supported";
    case 13:
      return "safety door detected as opened and door state initiated";
    case 14:
      return "build info or startup line exceeded EEPROM line length limit";
    case 15:
      return "jog target exceeds machine travel";
    case 16:
      return "jog command with no '=' or contains prohibited g-code";
    case 17:
      return "laser mode requires PWM output";
    case 20:
      return "unsupported or invalid g-code command found in block";
    case 21:
      return "more than one g-code command from same modal group found in "
             "block";
    case 22:
      return "feed rate has not yet been set or is undefined";
    case 23:
      return "g-code command in block requires an integer value";
    case 24:
      return "two g-code commands that both require the use of the XYZ axis "
             "words were detected";
    case 25:
      return "a g-code word was repeated in the block";
    case 26:
      return "a g-code command implicitly or explicitly requires XYZ axis "
             "words, none were found";
    case 27:
      return "N line number value is not within the valid range";
    case 28:
      return "a g-code command was sent, but is missing some required P or L "
             "value words";
    case 29:
      return "Grbl supports six work coordinate systems G54-G59";
    case 30:
      return "the G53 g-code command requires either a G0 seek or G1 feed "
             "motion mode";
    case 31:
      return "there are unused axis words in the block and G80 motion mode "
             "cancel is active";
    case 32:
      return "a G2 or G3 arc was commanded but there are no XYZ axis words";
    case 33:
      return "the motion command has an invalid target";
    case 34:
      return "arc radius value is invalid";
    case 35:
      return "a G2 or G3 arc, traced with the offset definition, is missing "
             "the IJK offset word";
    case 36:
      return "there are unused, leftover g-code words that aren't used by any "
             "command";
    case 37:
      return "the G43.1 dynamic tool length offset command cannot apply an "
             "offset to an axis other than its configured axis";
    case 38:
      return "tool number greater than max supported value";
    default:
      return "unknown error code";
  }
}

std::string GrblAlarmText(int code) {
  switch (code) {
    case 1:
      return "hard limit triggered; position lost, re-home with $H";
    case 2:
      return "soft limit: the move target exceeds machine travel; position "
             "kept, unlock with $X";
    case 3:
      return "reset while in motion; position lost, re-home with $H";
    case 4:
      return "probe fail: probe not in the expected initial state";
    case 5:
      return "probe fail: probe did not contact the workpiece";
    case 6:
      return "homing fail: reset during active homing cycle";
    case 7:
      return "homing fail: safety door was opened during homing";
    case 8:
      return "homing fail: cycle failed to clear limit switch when pulling off";
    case 9:
      return "homing fail: could not find limit switch within search distance";
    default:
      return "unknown alarm code";
  }
}

}  // namespace ento3d
