// The simulated rig's camera: renders the synth specimen from where the
// (emulated) motors report they are, with the focus slice's defocus and
// sensor noise, as a PNG into raw/. Lives in cli because rigctl and synth
// never include each other.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "core/rig_model.h"
#include "rigctl/still_camera.h"

namespace ento3d::cli {

struct SimulatedCameraOptions {
  // Seeds the specimen's shape and texture and the sensor noise (as
  // `ento3d synth --seed`).
  uint32_t seed = 1;
};

// Throws OptionError for a rig the renderer cannot use.
std::unique_ptr<StillCamera> MakeSimulatedCamera(
    const RigConfig& rig, const SimulatedCameraOptions& options);

}  // namespace ento3d::cli
