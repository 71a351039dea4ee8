#include "daisy_mvs/daisy_options.h"

#include <cmath>

#include "core/error.h"

namespace ento3d {

int DaisyOptions::KernelRadius(double sigma) const {
  if (sigma <= 0) return 0;
  return std::max(1, static_cast<int>(std::ceil(kernel_truncation * sigma)));
}

int DaisyOptions::SupportRadius() const {
  // Ring offset + smoothing kernel + the central-difference gradient +
  // pre-smoothing.
  return radius + KernelRadius(RingSigma(rings)) + 1 +
         KernelRadius(pre_smoothing_sigma);
}

bool DaisyOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    *error = "DaisyOptions::" + what;
    return false;
  };
  if (radius < 1)
    return fail(
        StrCat("radius = ", radius, ". Violated constraint: radius >= 1"));
  if (rings < 1)
    return fail(StrCat("rings = ", rings, ". Violated constraint: rings >= 1"));
  if (ring_samples < 1) {
    return fail(StrCat("ring_samples = ", ring_samples,
                       ". Violated constraint: ring_samples >= 1"));
  }
  if (orientations < 2 || orientations > 32) {
    return fail(StrCat("orientations = ", orientations,
                       ". Violated constraint: 2 <= orientations <= 32"));
  }
  if (pre_smoothing_sigma < 0) {
    return fail(StrCat("pre_smoothing_sigma = ", pre_smoothing_sigma,
                       ". Violated constraint: pre_smoothing_sigma >= 0"));
  }
  if (!(kernel_truncation >= 1.0)) {
    return fail(StrCat("kernel_truncation = ", kernel_truncation,
                       ". Violated constraint: kernel_truncation >= 1"));
  }
  if (tile_size < 16) {
    return fail(StrCat("tile_size = ", tile_size,
                       ". Violated constraint: tile_size >= 16"));
  }
  return true;
}

}  // namespace ento3d
