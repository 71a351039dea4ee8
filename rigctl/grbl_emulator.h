// A GRBL 1.1 emulator on a pseudo-terminal, for tests and `ento3d acquire
// --simulate`: banner, `?` status reports, `ok`/error:N, $X/$H, absolute and
// relative G0/G1 moves that take time and end on whole steps, `$$`, feed
// hold `!`, resume `~`, soft reset 0x18 (an alarm when it interrupts a move
// that is not held), and injected faults.
#pragma once

#include <array>
#include <atomic>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

namespace ento3d {

// Faults, each at the Nth line command (counting from 1; 0 = never). A line
// command is every line sent, not the real-time `?`, `!`, `~`, 0x18.
struct GrblFaults {
  // The line is executed but its `ok` never sent.
  int drop_ok_at_line = 0;
  // The line is lost in transit: neither executed nor answered.
  int lose_line = 0;
  // The Nth `?` is not answered.
  int drop_status_at_query = 0;
  // The line is answered error:<error_code> and not executed.
  int error_at_line = 0;
  int error_code = 20;
  // The move on this line stops halfway with ALARM:<alarm_code>.
  int alarm_at_line = 0;
  int alarm_code = 1;
  // The emulator closes the pty when this line arrives (a pulled cable).
  int disconnect_at_line = 0;
};

struct GrblEmulatorOptions {
  // Banner version.
  std::string version = "1.1h";
  // Every move takes move_seconds plus seconds_per_unit times its longest
  // axis travel (tiny in tests, realistic for demos).
  double move_seconds = 0.005;
  double seconds_per_unit = 0.0;
  // GRBL's $100-$102, steps per unit of X, Y, Z (GRBL's default is 250):
  // targets are rounded to whole steps, as GRBL's planner does, so the
  // motors stop up to half a step from them; `$$` reports these.
  std::array<double, 3> steps_per_unit = {250.0, 250.0, 250.0};
  // Start (and come back from a reset) in alarm, as a board with homing
  // enabled ($22=1) does: $H or $X unlocks.
  bool start_in_alarm = true;
  GrblFaults faults;
};

class GrblEmulator {
 public:
  // Opens the pty and starts serving. Throws Error when no pty is available.
  explicit GrblEmulator(GrblEmulatorOptions options = {});
  ~GrblEmulator();  // Stop()
  GrblEmulator(const GrblEmulator&) = delete;
  GrblEmulator& operator=(const GrblEmulator&) = delete;

  // The pty's slave side to open (/dev/pts/N).
  const std::string& port() const { return slave_path_; }
  // Where the (virtual) motors are now, GRBL units X Y Z.
  std::array<double, 3> MachinePosition() const;
  // Counters for tests.
  int lines_received() const { return lines_; }
  int soft_resets() const { return resets_; }
  int feed_holds() const { return holds_; }
  bool disconnected() const { return disconnected_; }
  // Stops the thread and closes the pty.
  void Stop();

 private:
  struct Motion {
    std::array<double, 3> from{}, to{};  // `from` is set when it starts
    double seconds = -1;                 // < 0: not started
    double elapsed = 0;                  // time spent moving (not held)
    bool alarm_halfway = false;
  };

  void Serve();
  void HandleByte(char c);
  void HandleLine(const std::string& line);
  // Queues a G0/G1 move; sets *reply to an error for a line it rejects.
  void HandleMove(const std::string& line, int line_number, std::string* reply);
  void Advance(double seconds);
  std::string StatusReport() const;
  void Send(const std::string& text);
  void SoftReset();

  GrblEmulatorOptions options_;
  int master_fd_ = -1;
  int slave_keepalive_fd_ = -1;
  std::string slave_path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> disconnected_{false};
  std::atomic<int> lines_{0}, resets_{0}, holds_{0};
  int queries_ = 0;

  mutable std::mutex mutex_;  // guards the machine state below
  std::array<double, 3> position_{};
  bool absolute_ = true;
  bool alarm_ = false;
  bool held_ = false;
  bool homing_ = false;
  std::deque<Motion> motions_;  // front() runs; the rest are queued
  bool ok_when_done_ = false;   // $H answers after the cycle
  std::string line_buffer_;
};

}  // namespace ento3d
