// The termios transport: a pseudo-terminal (the GRBL emulator) or any tty
// libserialport will not open.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"
#include "rigctl/device_error.h"
#include "rigctl/serial_transport.h"

namespace ento3d {
namespace {

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      return 0;
  }
}

class TermiosTransport : public SerialTransport {
 public:
  TermiosTransport(int fd, std::string path)
      : fd_(fd), path_(std::move(path)) {}
  ~TermiosTransport() override { ::close(fd_); }

  void Write(const std::string& bytes) override {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) Lost("write");
      done += static_cast<size_t>(n);
    }
  }

  std::string Name() const override { return path_; }

 protected:
  size_t ReadSome(char* buffer, size_t size, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms);
    if (ready < 0 && errno == EINTR) return 0;
    if (ready < 0) Lost("poll");
    if (ready == 0) return 0;
    const ssize_t n = ::read(fd_, buffer, size);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) return 0;
    if (n <= 0) Lost("read");
    return static_cast<size_t>(n);
  }

 private:
  [[noreturn]] void Lost(const char* what) const {
    throw DeviceError(StrCat(path_, ": serial connection lost (", what, ": ",
                             errno ? std::strerror(errno) : "end of stream",
                             "); check the USB cable and the controller's "
                             "power"),
                      /*transient=*/false);
  }

  int fd_;
  std::string path_;
};

}  // namespace

std::unique_ptr<SerialTransport> OpenTermiosTransport(const std::string& path,
                                                      int baud) {
  const speed_t speed = BaudConstant(baud);
  Require<OptionError>(speed != 0, "hardware.serial.baud = ", baud,
                       ": not a standard rate (use 115200)");
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    throw DeviceError(StrCat(path, ": cannot open (", std::strerror(errno),
                             "); check the path, and that you may use it "
                             "(group dialout)"),
                      false);
  }
  termios tty{};
  if (::tcgetattr(fd, &tty) != 0) {
    ::close(fd);
    throw DeviceError(
        StrCat(path, ": not a terminal device (", std::strerror(errno), ")"),
        false);
  }
  ::cfmakeraw(&tty);
  ::cfsetispeed(&tty, speed);
  ::cfsetospeed(&tty, speed);
  tty.c_cflag |= CLOCAL | CREAD;
  tty.c_cflag &= ~CRTSCTS;
  tty.c_cc[VMIN] = 0;
  tty.c_cc[VTIME] = 0;
  ::tcsetattr(fd, TCSANOW, &tty);
  return std::make_unique<TermiosTransport>(fd, path);
}

}  // namespace ento3d
