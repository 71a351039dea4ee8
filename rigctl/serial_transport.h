// A byte stream to a motion controller: a USB serial port (libserialport)
// or a pseudo-terminal (termios; libserialport cannot open one). Lines end
// in "\n"; "\r" is dropped.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace ento3d {

class SerialTransport {
 public:
  virtual ~SerialTransport() = default;

  // Writes all of `bytes`. Throws DeviceError (hard) when the port is gone.
  virtual void Write(const std::string& bytes) = 0;
  // The next line without its terminator; false when none arrived within
  // timeout_ms. Throws DeviceError (hard) when the port closed.
  bool ReadLine(std::string* line, int timeout_ms);
  // Drops buffered input (stale replies from before a reset).
  void DiscardInput();
  // The port's name for messages.
  virtual std::string Name() const = 0;

 protected:
  // Up to `size` bytes into `buffer` within timeout_ms; 0 on timeout.
  // Throws DeviceError when the port closed.
  virtual size_t ReadSome(char* buffer, size_t size, int timeout_ms) = 0;

 private:
  std::string pending_;
};

// Serial settings shared by both transports.
struct SerialOptions {
  // Device path: /dev/ttyUSB0, /dev/ttyACM0 (an Arduino), /dev/pts/N.
  std::string port;
  // GRBL 1.1 talks at 115200 baud.
  int baud = 115200;
  // auto (termios for /dev/pts/*, libserialport otherwise), termios or
  // libserialport.
  std::string transport = "auto";

  bool Check(std::string* error) const;
};

// Opens the port with the transport the options name. Throws DeviceError
// (hard) naming the port and the fix.
std::unique_ptr<SerialTransport> OpenSerialTransport(
    const SerialOptions& options);

// POSIX termios (raw 8N1, no flow control), for pseudo-terminals.
std::unique_ptr<SerialTransport> OpenTermiosTransport(const std::string& path,
                                                      int baud);

// libserialport, for real ports.
std::unique_ptr<SerialTransport> OpenLibSerialPortTransport(
    const std::string& port, int baud);

// One serial port the system offers.
struct SerialPortInfo {
  std::string name;         // /dev/ttyACM0
  std::string description;  // "Arduino Uno" or the driver's text
  std::string usb_id;       // "2341:0043" for USB ports, else empty
};

// The ports libserialport sees (real ports only; ptys are not listed).
std::vector<SerialPortInfo> ListSerialPorts();

}  // namespace ento3d
