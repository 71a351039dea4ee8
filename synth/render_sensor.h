// What the lens and sensor add to a rendered (linear, noise-free) image:
// an optical low-pass filter, vignetting and mild noise, then 8-bit
// quantisation. Applied after defocus
// (both are effects of the lens and sensor, not of the scene).
#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace ento3d {

struct SensorOptions {
  // Brightness lost in the image corners (0 none, 0.2 = 20 % darker).
  double vignetting = 0.15;
  // Standard deviation of the Gaussian pixel noise, in 8-bit levels.
  double noise_sigma = 1.5;
  // Gaussian sigma, in pixels, of the sensor's optical low-pass filter (the
  // reference camera has one): images are band-limited as real ones are,
  // so that they can be resampled (slice registration) without aliasing
  // errors. 0 disables it.
  double low_pass_sigma_px = 0.6;

  bool Check(std::string* error) const;
};

// CV_32FC3 linear RGB in [0, 1] -> CV_8UC3 BGR (OpenCV's order, for
// WriteImage). `seed` makes the noise reproducible (vary it per image).
cv::Mat FinishImage(const cv::Mat& linear_rgb, const SensorOptions& options,
                    uint32_t seed);

}  // namespace ento3d
