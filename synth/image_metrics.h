// Image quality against a reference: PSNR and SSIM (Wang, Bovik, Sheikh and
// Simoncelli 2004: Gaussian window, K1 = 0.01, K2 = 0.03), on every channel
// or on luminance, over the whole image or only inside a mask.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace ento3d {

struct ImageMetricsOptions {
  // Score the luminance (0.299 R + 0.587 G + 0.114 B) instead of averaging
  // over the channels.
  bool luminance = false;
  // SSIM's Gaussian window: size in pixels (odd) and standard deviation.
  int ssim_window = 11;
  double ssim_sigma = 1.5;
  // SSIM's stabilising constants, relative to the dynamic range.
  double ssim_k1 = 0.01;
  double ssim_k2 = 0.03;

  bool Check(std::string* error) const;
};

struct ImageScores {
  double mse = 0.0;      // mean squared error, grey levels^2
  double psnr_db = 0.0;  // 10 log10(peak^2 / mse); infinity when identical
  double ssim = 0.0;     // mean SSIM (1: identical)
  size_t pixels = 0;     // pixels scored (inside the mask, if any)
};

// `estimate` and `truth`: the same size, channel count and depth (8 or
// 16-bit unsigned, or 32-bit float with peak 1). `mask`: empty, or 8-bit
// single channel of the same size, scoring only where it is non-zero.
// Throws Error on mismatched inputs or an empty mask.
ImageScores CompareImages(const cv::Mat& estimate, const cv::Mat& truth,
                          const cv::Mat& mask,
                          const ImageMetricsOptions& options);

}  // namespace ento3d
