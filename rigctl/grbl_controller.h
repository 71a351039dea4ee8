// The GRBL 1.1 motion controller (an Arduino with a CNC shield): tilt, pan
// and rail on GRBL axes given in rig.yaml, moved with absolute G90 G0 moves;
// a move is finished when `?` reports Idle at the target (GRBL answers `ok`
// as soon as a line is queued, long before the motors stop).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "rigctl/grbl_protocol.h"
#include "rigctl/motion_controller.h"
#include "rigctl/serial_transport.h"

namespace ento3d {

// One rig axis on one GRBL axis.
struct GrblAxis {
  // GRBL axis letter: X, Y or Z.
  char letter = 'X';
  // GRBL units per rig unit (per degree or mm); negative reverses the axis.
  // Set GRBL's steps/unit ($100-$102) so that 1 GRBL unit = 1 degree (or
  // mm) and leave this at 1.
  double scale = 1.0;
};

struct GrblOptions {
  GrblAxis tilt{'X', 1.0};  // tilt stage, degrees
  GrblAxis pan{'Y', 1.0};   // pan stage, degrees
  GrblAxis rail{'Z', 1.0};  // camera rail, mm
  // After connecting: "home" ($H, needs limit switches and $22=1),
  // "unlock" ($X, when the rig is at its zero by hand) or "none".
  std::string on_connect = "unlock";
  // Time the board takes to boot after the port opens (an Arduino resets).
  int boot_wait_ms = 2000;
  // How long to wait for the banner, an `ok` or a status report.
  int reply_timeout_ms = 2000;
  // Longest single move (or homing cycle) before giving up.
  double move_timeout_s = 120.0;
  // Interval between `?` status polls while moving.
  int poll_interval_ms = 50;
  // A move is done when every axis is within this (GRBL units) of its
  // target (GRBL reports 3 decimals), or within half a step of it when that
  // is more: GRBL stops on the whole step nearest the target, and its steps
  // per unit ($100-$102) are read from `$$` on connecting.
  double position_tolerance = 0.002;

  bool Check(std::string* error) const;
};

class GrblController : public MotionController {
 public:
  // Takes the open transport. Throws OptionError for bad options.
  GrblController(std::unique_ptr<SerialTransport> transport,
                 GrblOptions options);

  void Connect() override;
  void MoveTo(const RigPosition& target) override;
  RigPosition Position() override;
  void Abort() override;
  std::string Describe() const override;

  // The last status report (for tests and logs).
  const GrblStatus& last_status() const { return status_; }

 private:
  void WaitForBanner();
  // Sends a line and waits for ok; throws for error:N / ALARM:N / timeout.
  // The lines before the ok go to `replies` when given.
  void Command(const std::string& line, int timeout_ms,
               std::vector<std::string>* replies = nullptr);
  // Reads $100-$102 (steps per unit) from `$$`; a failure only warns.
  void ReadStepsPerUnit();
  // How far (GRBL units) GRBL axis k may stop from a target.
  double Tolerance(int k) const;
  GrblStatus QueryStatus();
  // Throws for a line that arrived unasked and means trouble (ALARM:N, a
  // banner after an unexpected reset); other lines are skipped.
  void CheckUnsolicited(const std::string& line);
  void WaitUntilIdleAt(const RigPosition& target);
  RigPosition ToRig(const std::array<double, 3>& grbl) const;
  // Work coordinates of a status report's position (MPos less WCO).
  std::array<double, 3> WorkPosition(const std::array<double, 3>& p) const;
  std::array<double, 3> ToGrbl(const RigPosition& rig) const;
  std::string MoveLine(const RigPosition& target) const;

  std::unique_ptr<SerialTransport> transport_;
  GrblOptions options_;
  std::string version_;
  GrblStatus status_;
  std::array<double, 3> work_offset_{};
  std::array<double, 3> steps_per_unit_{};  // X Y Z; 0 = not known
};

}  // namespace ento3d
