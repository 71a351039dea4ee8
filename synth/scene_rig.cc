#include "synth/scene_rig.h"

#include <algorithm>

#include "core/error.h"
#include "synth/scene_noise.h"

namespace ento3d {
namespace {

// The rig camera's pixel size at its full width (rig_model.h defaults).
const double kReferencePixelSizeMm = RigCamera{}.pixel_size_mm;
const int kReferenceWidth = RigCamera{}.width;

}  // namespace

bool SynthRigOptions::Check(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (tilt_count < 1 || tilt_count > 19 || pan_count < 1 || pan_count > 360) {
    return fail(StrCat("views = ", tilt_count, "x", pan_count,
                       ": need 1-19 tilts and 1-360 pans (e.g. 3x20)"));
  }
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    return fail(StrCat("image size ", width, "x", height,
                       ": width and height must lie in [16, 8192]"));
  }
  if (!(distance_mm >= 10 && distance_mm <= 2000)) {
    return fail(
        StrCat("distance_mm = ", distance_mm, ": must lie in [10, 2000]"));
  }
  if (slices < 0 || slices > 100) {
    return fail(StrCat("slices = ", slices,
                       ": must lie in [0, 100] (0: from the depth range)"));
  }
  if (!(rail_step_mm > 0)) {
    return fail(StrCat("rail_step_mm = ", rail_step_mm, ": must be positive"));
  }
  if (rail_step_mm * (slices - 1) >= 0.5 * distance_mm) {
    return fail(StrCat(slices, " slices of ", rail_step_mm,
                       " mm would move the camera more than half way to the "
                       "specimen (distance ",
                       distance_mm, " mm)"));
  }
  return true;
}

RigConfig MakeSynthRig(const SynthRigOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("synth rig: " + error);
  RigConfig rig;
  rig.camera.width = options.width;
  rig.camera.height = options.height;
  rig.camera.pixel_size_mm =
      kReferencePixelSizeMm * kReferenceWidth / options.width;
  rig.geometry.distance_mm = options.distance_mm;
  rig.geometry.rail_step_mm = options.rail_step_mm;
  RigAcquisition& a = rig.acquisition;
  a.tilts_deg.clear();
  for (int t = 0; t < options.tilt_count; ++t) {
    a.tilts_deg.push_back(options.tilt_count == 1
                              ? 0.0
                              : -45.0 + 90.0 * t / (options.tilt_count - 1));
  }
  a.pan_count = options.pan_count;
  a.first_pan_deg = 0.0;
  a.pan_step_deg = 360.0 / options.pan_count;
  a.focus_slices = std::max(1, options.slices);
  a.reference_slice = 0;
  if (!rig.Check(&error)) throw OptionError("synth rig: " + error);
  return rig;
}

RigConfig PerturbRig(const RigConfig& nominal, double scale, uint32_t seed,
                     const RigPerturbation& p) {
  Require<OptionError>(scale >= 0 && scale <= 20, "perturb = ", scale,
                       ": must lie in [0, 20]");
  if (scale == 0) return nominal;
  uint32_t counter = 0;
  // scale * magnitude * U(0.5, 1) with a random sign.
  auto deviation = [&](double magnitude) {
    const float u = HashToUnit(HashU32(seed, 0x9e7u, counter++));
    const float sign = HashToUnit(HashU32(seed, 0x51e, counter++)) < 0.5f;
    return (sign ? -1.0 : 1.0) * scale * magnitude * (0.5 + 0.5 * u);
  };
  RigConfig rig = nominal;
  RigGeometry& g = rig.geometry;
  g.tilt_zero_offset_deg += deviation(p.angle_offset_deg);
  g.pan_zero_offset_deg += deviation(p.angle_offset_deg);
  for (int k = 0; k < 2; ++k)
    g.pan_axis_tilt_deg[k] += deviation(p.pan_axis_tilt_deg);
  for (int k = 0; k < 3; ++k)
    g.pan_axis_offset_mm[k] += deviation(p.axis_offset_mm);
  for (int k = 0; k < 3; ++k) {
    g.camera_rotation_deg[k] += deviation(p.camera_rotation_deg);
  }
  for (int k = 0; k < 2; ++k)
    g.camera_offset_mm[k] += deviation(p.camera_offset_mm);
  g.distance_mm *= 1.0 + deviation(p.distance_fraction);
  rig.camera.focal_length_mm *= 1.0 + deviation(p.focal_fraction);
  std::string error;
  if (!rig.Check(&error)) {
    throw OptionError("perturb = " + std::to_string(scale) +
                      " gives an invalid rig: " + error);
  }
  return rig;
}

}  // namespace ento3d
