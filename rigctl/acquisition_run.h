// One acquisition: the rig.yaml plan shot by shot (move, settle, read back
// the motors' position, capture, checksum, append to acquisition.json), so
// that an interruption anywhere (Ctrl-C, a pulled cable, a camera error, a
// killed process) resumes with the first missing shot: none lost, none taken
// twice, no file half-written.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "core/rig_model.h"
#include "rigctl/hardware_config.h"
#include "rigctl/motion_controller.h"
#include "rigctl/still_camera.h"

namespace ento3d {

struct AcquisitionOptions {
  // Continue a run whose acquisition.json holds shots; without it such a
  // folder is refused.
  bool resume = false;
  // Retries and pauses (rig.yaml hardware.run).
  RunPolicy policy;
  // Recorded in acquisition.json's header.
  bool simulated = false;
  // Set (by a SIGINT handler) to stop after the shot in progress.
  const std::atomic<bool>* cancel = nullptr;
  // Tests only: called at "moved", "captured" (file on disk, no record yet)
  // and "recorded" with the shot index, e.g. to kill the process there.
  std::function<void(const char* point, int shot)> checkpoint;

  bool Check(std::string* error) const { return policy.Check(error); }
};

struct AcquisitionSummary {
  int planned = 0;       // shots in the plan
  int already_done = 0;  // found in acquisition.json at the start
  int adopted = 0;       // complete files a killed run left unrecorded
  int taken = 0;         // shots taken now
  int retries = 0;       // transient errors retried
  int removed_temporaries = 0;
  bool log_repaired = false;  // a torn last record was dropped
  double seconds = 0;
  std::string controller, camera;  // descriptions

  bool complete() const { return already_done + adopted + taken == planned; }
  std::string Report() const;
};

// Runs (or resumes) the acquisition into `folder` (raw/, acquisition.json);
// the controller must be connected. Throws DeviceError or FileError for a
// hard error (or when interrupted) with a message that names the shot it
// stopped at and how to resume.
AcquisitionSummary RunAcquisition(const std::filesystem::path& folder,
                                  const RigModel& rig,
                                  MotionController& controller,
                                  StillCamera& camera,
                                  const AcquisitionOptions& options);

}  // namespace ento3d
