// Small synthetic focus stacks for the stacking tests and the benchmark's
// fallback: a textured scene (a tilted plane with a raised disc, so that it
// has a depth edge), blurred per pixel by a Gaussian that grows with the
// distance to the slice in focus, and magnified per slice as the rail moves
// the camera closer. Deterministic for a seed.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

struct SyntheticStackOptions {
  int width = 240;
  int height = 160;
  int slices = 7;
  // Magnification of slice k relative to slice 0 is magnification^k.
  double magnification = 1.01;
  // Extra rotation (degrees) and shift (pixels) per slice: lens breathing
  // and rail play.
  double rotation_deg = 0.05;
  cv::Point2d shift_px = {0.3, -0.2};
  // Blur per slice of distance from focus (Gaussian sigma, pixels).
  double blur_per_slice = 0.7;
  // Sensor noise (grey levels) and per-slice exposure change (fraction).
  double noise_sigma = 1.5;
  double exposure_step = 0.0;
  // Fraction of the width and height on each side that shows a plain grey
  // background instead of texture (a specimen on its stage; 0.25: the
  // texture fills the middle quarter of the frame).
  double background_margin = 0.0;
  uint32_t seed = 7;
};

struct SyntheticStack {
  std::vector<cv::Mat> slices;  // CV_8UC3, each in its own frame
  cv::Mat truth;                // CV_8UC3 sharp scene in slice 0's frame
  cv::Mat focus_slice;          // CV_32F slice in focus per pixel (frame 0)
  // True slice_from_ref (ref = slice 0) per slice.
  std::vector<cv::Matx23d> slice_from_ref;
};

SyntheticStack MakeSyntheticStack(const SyntheticStackOptions& options);

}  // namespace ento3d
