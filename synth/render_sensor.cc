#include "synth/render_sensor.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "synth/scene_noise.h"

namespace ento3d {

bool SensorOptions::Check(std::string* error) const {
  if (!(vignetting >= 0 && vignetting < 1)) {
    if (error) {
      *error =
          StrCat("sensor.vignetting = ", vignetting, ": must lie in [0, 1)");
    }
    return false;
  }
  if (!(noise_sigma >= 0 && noise_sigma <= 50)) {
    if (error) {
      *error = StrCat("sensor.noise_sigma = ", noise_sigma,
                      ": must lie in [0, 50] (8-bit levels)");
    }
    return false;
  }
  if (!(low_pass_sigma_px >= 0 && low_pass_sigma_px <= 5)) {
    if (error) {
      *error = StrCat("sensor.low_pass_sigma_px = ", low_pass_sigma_px,
                      ": must lie in [0, 5]");
    }
    return false;
  }
  return true;
}

cv::Mat FinishImage(const cv::Mat& linear_rgb, const SensorOptions& options,
                    uint32_t seed) {
  Require<OptionError>(linear_rgb.type() == CV_32FC3,
                       "FinishImage: expects a CV_32FC3 image");
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  // A new buffer: blurring into linear_rgb's would change the caller's image.
  cv::Mat filtered;
  if (options.low_pass_sigma_px <= 0) {
    filtered = linear_rgb;
  } else {
    cv::GaussianBlur(linear_rgb, filtered, cv::Size(),
                     options.low_pass_sigma_px, options.low_pass_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  const int width = linear_rgb.cols, height = linear_rgb.rows;
  cv::Mat out(height, width, CV_8UC3);
  const double cx = 0.5 * width, cy = 0.5 * height;
  const double corner2 = cx * cx + cy * cy;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      const double gain =
          1.0 - options.vignetting * (dx * dx + dy * dy) / corner2;
      const cv::Vec3f& c = filtered.at<cv::Vec3f>(y, x);
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) {
        // Sum of four uniform bytes of one hash (Irwin-Hall): close to a
        // Gaussian and far cheaper than Box-Muller.
        double noise = 0;
        if (options.noise_sigma > 0) {
          const uint32_t h = HashU32(x, y, k, seed);
          const int sum = static_cast<int>(h & 255) + ((h >> 8) & 255) +
                          ((h >> 16) & 255) + (h >> 24);
          // Mean 4 * 127.5, standard deviation 2 * 73.9.
          noise = options.noise_sigma * (sum - 510.0) / 147.8;
        }
        const double v = 255.0 * gain * c[2 - k] + noise;  // RGB -> BGR
        o[k] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }
  return out;
}

}  // namespace ento3d
