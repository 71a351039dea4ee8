// The rig that photographs a synthetic specimen: the nominal rig (what
// rig.yaml says) and a perturbed "true" rig (what the images were rendered
// with), so that true poses differ from the analytic priors as on a real rig.
#pragma once

#include <cstdint>
#include <string>

#include "core/rig_model.h"

namespace ento3d {

struct SynthRigOptions {
  // Views: tilt_count tilts evenly from -45 to 45 degrees (0 alone for one)
  // times pan_count pans a full turn apart: the reference protocol is 3 x 20.
  int tilt_count = 3;
  int pan_count = 20;
  // Image size. The pixel size is scaled from the rig camera's (0.00822 mm
  // at 2736 px) so the horizontal field of view is the same at any width.
  int width = 640;
  int height = 480;
  // Rotation centre to camera. 100 mm (not rig.yaml's 150) with the 65 mm
  // lens gives a 34.6 mm wide field, so a 15 mm body fills about 43 % of the
  // width and legs and antennae about 55-60 %.
  double distance_mm = 100.0;
  // Focus slices per view; 0 = as many as the specimen's depth range needs
  // (PlanFocusSweep in synth/focus_sweep.h), which MakeSynthRig leaves at 1
  // for the caller to set.
  int slices = 0;
  // Camera step along the rail between slices (the rig's 1 mm default).
  double rail_step_mm = RigGeometry{}.rail_step_mm;

  bool Check(std::string* error) const;
};

// The nominal rig: rig.yaml's defaults with the options above applied.
// Throws OptionError when options.Check() fails.
RigConfig MakeSynthRig(const SynthRigOptions& options);

// Magnitudes of the true rig's deviations from the nominal one at
// perturbation scale 1. Each deviation is scale * magnitude * U(0.5, 1) with
// a random sign.
struct RigPerturbation {
  // Zero offsets of the tilt and pan stages, degrees.
  double angle_offset_deg = 0.75;
  // Tilt of the pan axis about the stage's x and y, degrees.
  double pan_axis_tilt_deg = 0.3;
  // Offset of the pan axis from the tilt axis, per axis, mm.
  double axis_offset_mm = 0.3;
  // Camera mounting rotation about its x, y, z, degrees.
  double camera_rotation_deg = 0.3;
  // Lateral camera offset, per axis, mm.
  double camera_offset_mm = 0.2;
  // Relative errors of the distance and of the focal length.
  double distance_fraction = 0.01;
  double focal_fraction = 0.01;
};

// The true rig for a nominal one; scale 0 returns it unchanged. Seeded.
RigConfig PerturbRig(const RigConfig& nominal, double scale, uint32_t seed,
                     const RigPerturbation& perturbation = {});

}  // namespace ento3d
