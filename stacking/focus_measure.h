// Per-pixel sharpness of a slice: the local energy of its Laplacian, and the
// level that pure sensor noise gives it (so that "sharp" means "above noise"
// whatever the camera).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

struct FocusMeasureOptions {
  // Gaussian pre-smoothing before the Laplacian, in pixels; damps the noise
  // that would otherwise dominate the finest scale.
  double presmooth_sigma = 0.8;
  // Gaussian window over which the squared Laplacian is summed, in pixels.
  // Larger is steadier on weak texture; smaller keeps thin legs apart.
  double window_sigma = 2.0;
  // When > 0: the measure is the geometric mean of the windowed energy and
  // the energy over this narrower window, so that a sharp edge of another
  // part a few pixels away (a nearer body beside a far leg) no longer
  // outweighs the pixel's own detail, while the wide window still steadies
  // weak texture. 0: the wide window alone.
  double local_sigma = 0.0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// stack`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<FocusMeasureOptions>* set);

// `gray`: CV_32F grey levels (0..255). Returns CV_32F, same size.
cv::Mat FocusMeasure(const cv::Mat& gray, const FocusMeasureOptions& options);
// The same into `energy`, reusing its buffer (and per-thread scratch).
void FocusMeasureInto(const cv::Mat& gray, const FocusMeasureOptions& options,
                      cv::Mat* energy);

// Standard deviation of additive noise in `gray` (CV_32F), by Immerkaer's
// (1996) Laplacian-difference estimator: robust to image structure.
double EstimateNoiseSigma(const cv::Mat& gray);

// The mean FocusMeasure of white noise of standard deviation `noise_sigma`.
double FocusNoiseFloor(double noise_sigma, const FocusMeasureOptions& options);

}  // namespace ento3d
