// ento3d-grbl-emulator: a GRBL 1.1 board on a pseudo-terminal, to try
// `ento3d acquire` (hardware.serial.port: the printed /dev/pts/N) or any
// G-code sender without hardware. Runs until Ctrl-C.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "rigctl/grbl_emulator.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

void Usage() {
  std::fputs(
      "usage: ento3d-grbl-emulator [--move-ms MS] [--ms-per-unit MS]\n"
      "         [--unlocked] [--drop-ok N] [--lose-line N] [--drop-status N]\n"
      "         [--error-at N [--error-code C]] [--alarm-at N [--alarm-code "
      "C]]\n"
      "         [--disconnect-at N]\n"
      "Prints the pty to connect to; faults hit the Nth line sent (or the\n"
      "Nth `?` for --drop-status).\n",
      stderr);
}

}  // namespace

int main(int argc, char** argv) {
  ento3d::GrblEmulatorOptions options;
  options.move_seconds = 0.2;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      Usage();
      return 0;
    }
    if (arg == "--unlocked") {
      options.start_in_alarm = false;
      continue;
    }
    if (i + 1 >= argc) {
      Usage();
      return 2;
    }
    char* end = nullptr;
    const double value = std::strtod(argv[++i], &end);
    if (*end != '\0') {
      Usage();
      return 2;
    }
    ento3d::GrblFaults& f = options.faults;
    const int n = static_cast<int>(value);
    if (arg == "--move-ms")
      options.move_seconds = value / 1000;
    else if (arg == "--ms-per-unit")
      options.seconds_per_unit = value / 1000;
    else if (arg == "--drop-ok")
      f.drop_ok_at_line = n;
    else if (arg == "--lose-line")
      f.lose_line = n;
    else if (arg == "--drop-status")
      f.drop_status_at_query = n;
    else if (arg == "--error-at")
      f.error_at_line = n;
    else if (arg == "--error-code")
      f.error_code = n;
    else if (arg == "--alarm-at")
      f.alarm_at_line = n;
    else if (arg == "--alarm-code")
      f.alarm_code = n;
    else if (arg == "--disconnect-at")
      f.disconnect_at_line = n;
    else {
      Usage();
      return 2;
    }
  }
  try {
    ento3d::GrblEmulator emulator(options);
    std::printf("%s\n", emulator.port().c_str());
    std::fflush(stdout);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    while (!g_stop && !emulator.disconnected())
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ento3d-grbl-emulator: %s\n", e.what());
    return 1;
  }
  return 0;
}
