#include "rigctl/grbl_emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "core/error.h"

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

// The words of a G-code line: letter -> value; false on a malformed word.
bool ParseWords(const std::string& line,
                std::vector<std::pair<char, double>>* words) {
  size_t i = 0;
  while (i < line.size()) {
    const char c = static_cast<char>(std::toupper(line[i]));
    if (c == ' ') {
      ++i;
      continue;
    }
    if (c < 'A' || c > 'Z') return false;
    const char* start = line.c_str() + i + 1;
    char* end = nullptr;
    const double value = std::strtod(start, &end);
    if (end == start) return false;
    words->push_back({c, value});
    i = end - line.c_str();
  }
  return true;
}

}  // namespace

GrblEmulator::GrblEmulator(GrblEmulatorOptions options)
    : options_(std::move(options)) {
  master_fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  Require<Error>(master_fd_ >= 0 && ::grantpt(master_fd_) == 0 &&
                     ::unlockpt(master_fd_) == 0,
                 "grbl emulator: no pseudo-terminal available (",
                 std::strerror(errno), ")");
  slave_path_ = ::ptsname(master_fd_);
  // Hold the slave open in raw mode: no echo of what we send, and reads on
  // the master do not fail while no client is connected.
  slave_keepalive_fd_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY);
  Require<Error>(slave_keepalive_fd_ >= 0, "grbl emulator: cannot open ",
                 slave_path_);
  termios tty{};
  ::tcgetattr(slave_keepalive_fd_, &tty);
  ::cfmakeraw(&tty);
  ::tcsetattr(slave_keepalive_fd_, TCSANOW, &tty);
  alarm_ = options_.start_in_alarm;
  thread_ = std::thread([this] { Serve(); });
}

GrblEmulator::~GrblEmulator() { Stop(); }

void GrblEmulator::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (master_fd_ >= 0) ::close(master_fd_);
  if (slave_keepalive_fd_ >= 0) ::close(slave_keepalive_fd_);
  master_fd_ = slave_keepalive_fd_ = -1;
}

std::array<double, 3> GrblEmulator::MachinePosition() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return position_;
}

void GrblEmulator::Send(const std::string& text) {
  if (disconnected_) return;
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n =
        ::write(master_fd_, text.data() + done, text.size() - done);
    if (n <= 0) return;
    done += static_cast<size_t>(n);
  }
}

void GrblEmulator::Serve() {
  Clock::time_point last = Clock::now();
  char buffer[256];
  while (!stop_ && !disconnected_) {
    pollfd p{master_fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, 2);
    const Clock::time_point now = Clock::now();
    Advance(std::chrono::duration<double>(now - last).count());
    last = now;
    if (ready <= 0 || !(p.revents & POLLIN)) continue;
    const ssize_t n = ::read(master_fd_, buffer, sizeof(buffer));
    for (ssize_t i = 0; i < n && !disconnected_; ++i) HandleByte(buffer[i]);
  }
}

void GrblEmulator::Advance(double seconds) {
  std::string out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    while (!motions_.empty() && !held_ && seconds > 0) {
      Motion& m = motions_.front();
      if (m.seconds < 0) {  // starts now, from wherever the motors are
        m.from = position_;
        double travel = 0;
        for (int k = 0; k < 3; ++k)
          travel = std::max(travel, std::abs(m.to[k] - m.from[k]));
        m.seconds = options_.move_seconds + options_.seconds_per_unit * travel;
      }
      const double step = std::min(seconds, m.seconds - m.elapsed);
      m.elapsed += step;
      seconds -= step;
      const double f = m.seconds > 0 ? m.elapsed / m.seconds : 1.0;
      for (int k = 0; k < 3; ++k)
        position_[k] = m.from[k] + f * (m.to[k] - m.from[k]);
      if (m.alarm_halfway && f >= 0.5) {
        alarm_ = true;
        motions_.clear();
        out += "ALARM:" + std::to_string(options_.faults.alarm_code) + "\r\n";
        break;
      }
      if (m.elapsed >= m.seconds) {
        position_ = m.to;
        motions_.pop_front();
      }
    }
    if (homing_ && motions_.empty()) {
      homing_ = false;
      if (ok_when_done_) out += "ok\r\n";
      ok_when_done_ = false;
    }
  }
  if (!out.empty()) Send(out);
}

std::string GrblEmulator::StatusReport() const {
  std::lock_guard<std::mutex> lock(mutex_);
  const char* state = alarm_              ? "Alarm"
                      : homing_           ? "Home"
                      : held_             ? "Hold:0"
                      : !motions_.empty() ? "Run"
                                          : "Idle";
  char text[160];
  std::snprintf(text, sizeof(text), "<%s|MPos:%.3f,%.3f,%.3f|FS:0,0%s>\r\n",
                state, position_[0], position_[1], position_[2],
                queries_ % 10 == 1 ? "|WCO:0.000,0.000,0.000" : "");
  return text;
}

void GrblEmulator::SoftReset() {
  ++resets_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // GRBL keeps the position when reset in a completed feed hold.
    const bool moving = (!motions_.empty() && !held_) || homing_;
    motions_.clear();
    held_ = homing_ = ok_when_done_ = false;
    absolute_ = true;
    line_buffer_.clear();
    if (moving)
      alarm_ = true;  // ALARM:3, position lost
    else if (options_.start_in_alarm)
      alarm_ = true;
  }
  std::string text = "\r\nGrbl " + options_.version + " ['$' for help]\r\n";
  if (alarm_) text += "[MSG:'$H'|'$X' to unlock]\r\n";
  Send(text);
}

void GrblEmulator::HandleByte(char c) {
  switch (c) {
    case '?':
      if (++queries_ == options_.faults.drop_status_at_query) return;
      Send(StatusReport());
      return;
    case '!': {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!motions_.empty()) held_ = true;
      ++holds_;
      return;
    }
    case '~': {
      std::lock_guard<std::mutex> lock(mutex_);
      held_ = false;
      return;
    }
    case 0x18:
      SoftReset();
      return;
    case '\r':
      return;
    case '\n': {
      const std::string line = line_buffer_;
      line_buffer_.clear();
      HandleLine(line);
      return;
    }
    default:
      line_buffer_.push_back(c);
  }
}

void GrblEmulator::HandleLine(const std::string& line) {
  const int number = ++lines_;
  const GrblFaults& f = options_.faults;
  if (number == f.disconnect_at_line) {
    disconnected_ = true;
    ::close(slave_keepalive_fd_);
    ::close(master_fd_);  // the client now reads EOF / EIO
    slave_keepalive_fd_ = master_fd_ = -1;
    return;
  }
  if (number == f.lose_line) return;
  std::string reply = "ok";
  if (number == f.error_at_line) {
    reply = "error:" + std::to_string(f.error_code);
  } else if (line == "$X") {
    std::lock_guard<std::mutex> lock(mutex_);
    if (alarm_) Send("[MSG:Caution: Unlocked]\r\n");
    alarm_ = false;
  } else if (line == "$H") {
    std::lock_guard<std::mutex> lock(mutex_);
    alarm_ = false;
    homing_ = true;
    Motion home;
    home.to = {0, 0, 0};
    motions_.push_back(home);
    ok_when_done_ = number != f.drop_ok_at_line;
    return;  // `ok` when the cycle ends
  } else if (line == "$$") {
    // The settings; only the steps per unit are emulated.
    const std::array<double, 3>& s = options_.steps_per_unit;
    char text[128];
    std::snprintf(text, sizeof(text), "$100=%.3f\r\n$101=%.3f\r\n$102=%.3f\r\n",
                  s[0], s[1], s[2]);
    Send(text);
  } else if (!line.empty() && line[0] == '$') {
    reply = "ok";  // other settings: nothing to emulate
  } else if (!line.empty()) {
    HandleMove(line, number, &reply);
  }
  if (number == f.drop_ok_at_line && reply == "ok") return;
  Send(reply + "\r\n");
}

void GrblEmulator::HandleMove(const std::string& line, int number,
                              std::string* reply) {
  std::vector<std::pair<char, double>> words;
  if (!ParseWords(line, &words)) {
    *reply = "error:1";
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (alarm_) {
    *reply = "error:9";  // G-code locked out during alarm
    return;
  }
  // The target starts from the last queued one, as GRBL's planner does.
  std::array<double, 3> target =
      motions_.empty() ? position_ : motions_.back().to;
  bool moves = false;
  for (const auto& [letter, value] : words) {
    if (letter == 'G') {
      if (value == 90)
        absolute_ = true;
      else if (value == 91)
        absolute_ = false;
      else if (value != 0 && value != 1 && value != 21) {
        *reply = "error:20";
        return;
      }
    } else if (letter >= 'X' && letter <= 'Z') {
      const int k = letter - 'X';
      target[k] = absolute_ ? value : target[k] + value;
      const double steps = options_.steps_per_unit[k];
      if (steps > 0) target[k] = std::round(target[k] * steps) / steps;
      moves = true;
    } else if (letter != 'F') {
      *reply = "error:20";
      return;
    }
  }
  if (moves) {
    Motion m;
    m.to = target;
    m.alarm_halfway = number == options_.faults.alarm_at_line;
    motions_.push_back(m);
  }
}

}  // namespace ento3d
