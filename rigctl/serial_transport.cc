#include "rigctl/serial_transport.h"

#include <chrono>

#include "core/error.h"
#include "rigctl/device_error.h"

namespace ento3d {

bool SerialOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (port.empty())
    return fail(
        "hardware.serial.port is empty: name the controller's port "
        "(ento3d acquire --list-ports lists them)");
  if (baud <= 0)
    return fail(StrCat("hardware.serial.baud = ", baud,
                       ": must be positive (GRBL: 115200)"));
  if (transport != "auto" && transport != "termios" &&
      transport != "libserialport")
    return fail(StrCat("hardware.serial.transport = ", transport,
                       ": use auto, termios or libserialport"));
  return true;
}

bool SerialTransport::ReadLine(std::string* line, int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(timeout_ms);
  char buffer[256];
  while (true) {
    const size_t newline = pending_.find('\n');
    if (newline != std::string::npos) {
      line->clear();
      for (size_t i = 0; i < newline; ++i)
        if (pending_[i] != '\r') line->push_back(pending_[i]);
      pending_.erase(0, newline + 1);
      return true;
    }
    const int left =
        static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                             deadline - Clock::now())
                             .count());
    if (left <= 0) return false;
    const size_t n = ReadSome(buffer, sizeof(buffer), left);
    pending_.append(buffer, n);
  }
}

void SerialTransport::DiscardInput() {
  pending_.clear();
  char buffer[256];
  while (ReadSome(buffer, sizeof(buffer), 0) > 0) {
  }
}

std::unique_ptr<SerialTransport> OpenSerialTransport(
    const SerialOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  const bool pty = options.port.rfind("/dev/pts/", 0) == 0;
  if (options.transport == "termios" || (options.transport == "auto" && pty)) {
    return OpenTermiosTransport(options.port, options.baud);
  }
  return OpenLibSerialPortTransport(options.port, options.baud);
}

}  // namespace ento3d
