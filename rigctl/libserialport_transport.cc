// The libserialport transport: USB serial adapters and Arduinos on every OS
// libserialport supports.
#include <libserialport.h>

#include <cstdio>

#include "core/error.h"
#include "rigctl/device_error.h"
#include "rigctl/serial_transport.h"

namespace ento3d {
namespace {

std::string LastError() {
  char* message = sp_last_error_message();
  std::string text = message ? message : "unknown error";
  sp_free_error_message(message);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r'))
    text.pop_back();
  return text;
}

class LibSerialPortTransport : public SerialTransport {
 public:
  explicit LibSerialPortTransport(sp_port* port) : port_(port) {}
  ~LibSerialPortTransport() override {
    sp_close(port_);
    sp_free_port(port_);
  }

  void Write(const std::string& bytes) override {
    const sp_return n =
        sp_blocking_write(port_, bytes.data(), bytes.size(), 1000);
    if (n < 0 || static_cast<size_t>(n) != bytes.size()) {
      throw DeviceError(StrCat(Name(), ": serial write failed (", LastError(),
                               "); check the USB cable"),
                        false);
    }
  }

  std::string Name() const override { return sp_get_port_name(port_); }

 protected:
  size_t ReadSome(char* buffer, size_t size, int timeout_ms) override {
    const sp_return n =
        timeout_ms > 0 ? sp_blocking_read_next(port_, buffer, size, timeout_ms)
                       : sp_nonblocking_read(port_, buffer, size);
    if (n < 0) {
      throw DeviceError(
          StrCat(Name(), ": serial connection lost (", LastError(),
                 "); check the USB cable and the "
                 "controller's power"),
          false);
    }
    return static_cast<size_t>(n);
  }

 private:
  sp_port* port_;
};

}  // namespace

std::unique_ptr<SerialTransport> OpenLibSerialPortTransport(
    const std::string& name, int baud) {
  sp_port* port = nullptr;
  if (sp_get_port_by_name(name.c_str(), &port) != SP_OK) {
    throw DeviceError(StrCat(name, ": no such serial port (", LastError(),
                             "); ento3d acquire --list-ports lists them"),
                      false);
  }
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string why = LastError();
    sp_free_port(port);
    throw DeviceError(StrCat(name, ": cannot open (", why,
                             "); is another program using it, and are you "
                             "in group dialout?"),
                      false);
  }
  const bool ok = sp_set_baudrate(port, baud) == SP_OK &&
                  sp_set_bits(port, 8) == SP_OK &&
                  sp_set_parity(port, SP_PARITY_NONE) == SP_OK &&
                  sp_set_stopbits(port, 1) == SP_OK &&
                  sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) == SP_OK;
  if (!ok) {
    const std::string why = LastError();
    sp_close(port);
    sp_free_port(port);
    throw DeviceError(
        StrCat(name, ": cannot set ", baud, " baud 8N1 (", why, ")"), false);
  }
  return std::make_unique<LibSerialPortTransport>(port);
}

std::vector<SerialPortInfo> ListSerialPorts() {
  std::vector<SerialPortInfo> ports;
  sp_port** list = nullptr;
  if (sp_list_ports(&list) != SP_OK) return ports;
  for (int i = 0; list[i]; ++i) {
    SerialPortInfo info;
    info.name = sp_get_port_name(list[i]);
    const char* description = sp_get_port_description(list[i]);
    info.description = description ? description : "";
    int vid = 0, pid = 0;
    if (sp_get_port_transport(list[i]) == SP_TRANSPORT_USB &&
        sp_get_port_usb_vid_pid(list[i], &vid, &pid) == SP_OK) {
      char id[16];
      std::snprintf(id, sizeof(id), "%04x:%04x", vid, pid);
      info.usb_id = id;
    }
    ports.push_back(info);
  }
  sp_free_port_list(list);
  return ports;
}

}  // namespace ento3d
