// What the acquisition needs from the rig's motors: the specimen's tilt and
// pan in degrees and the camera rail in millimetres, moved absolutely.
#pragma once

#include <atomic>
#include <string>

namespace ento3d {

struct RigPosition {
  double tilt_deg = 0.0;
  double pan_deg = 0.0;
  double rail_mm = 0.0;
};

class MotionController {
 public:
  virtual ~MotionController() = default;

  // Opens the link, waits for the firmware and makes it ready to move
  // (unlock or home, as configured). Throws DeviceError.
  virtual void Connect() = 0;
  // Moves to `target` and returns once the motors stand still there (not
  // when the command was merely queued). Throws DeviceError; transient ones
  // (a dropped reply) may be retried by calling MoveTo again.
  virtual void MoveTo(const RigPosition& target) = 0;
  // Where the motors are, as the controller reports it.
  virtual RigPosition Position() = 0;
  // Stops any motion at once (feed hold, then reset); never throws.
  virtual void Abort() = 0;
  // A one-line description for logs ("GRBL 1.1h on /dev/ttyACM0").
  virtual std::string Describe() const = 0;

  // Set by a signal handler to interrupt waits; MoveTo then aborts and
  // throws DeviceError (hard) "interrupted".
  void SetCancelFlag(const std::atomic<bool>* cancel) { cancel_ = cancel; }

 protected:
  bool Cancelled() const { return cancel_ && cancel_->load(); }

 private:
  const std::atomic<bool>* cancel_ = nullptr;
};

}  // namespace ento3d
