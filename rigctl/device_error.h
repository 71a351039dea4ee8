// Errors of the rig's devices (motion controller, camera). A transient error
// (a dropped reply, a busy camera) may succeed when tried again; a hard one
// (an alarm, a rejected command, a missing device) needs a person.
#pragma once

#include <string>

#include "core/error.h"

namespace ento3d {

class DeviceError : public Error {
 public:
  DeviceError(const std::string& message, bool transient)
      : Error(message), transient_(transient) {}
  // True when retrying the same step may succeed.
  bool transient() const { return transient_; }

 private:
  bool transient_;
};

}  // namespace ento3d
