// Fusion of aligned focus slices into one all-in-focus image, in two streamed
// passes so that memory does not grow with the number of slices:
//   1. focus measure of every slice -> running best slice per pixel, then a
//      consistent slice map: median filtered, and filled from confident
//      (textured) pixels into flat ones by push-pull interpolation, so the
//      background next to a leg takes the leg's slice (no halos) and no
//      slice is picked for its noise;
//   2. Laplacian-pyramid blend of the slices with weights that are narrow
//      Gaussians in slice index around that map (colours come from the input
//      slices; no sharpening, so the flat background gains no noise).
#pragma once

#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "stacking/focus_measure.h"

namespace ento3d {

struct FusionOptions {
  FocusMeasureOptions focus;
  // Side of the median filter applied to the best-slice index (odd; 1 off).
  int median_size = 5;
  // Focus below this multiple of the noise floor is no evidence of a sharp
  // slice; such pixels take the slice of confident pixels around them.
  double confidence_ratio = 4.0;
  // Width of the blend around the chosen slice, in slices: ~0.5 picks one
  // slice, larger mixes neighbours (smoother transitions between slices).
  double slice_sigma = 0.6;
  // In flat areas far from any texture (beyond flat_guard_px), slices are
  // averaged over this width in slices to reduce noise; 0 disables it.
  double flat_slice_sigma = 2.0;
  double flat_guard_px = 32.0;
  // Most pyramid levels of the blend.
  int max_levels = 8;

  bool Check(std::string* error) const;
};

// Supplies the slices, already aligned to the reference slice: `image`
// CV_32FC3 (grey levels 0..255, gain corrected), `valid` CV_8U (255 where the
// slice saw the reference frame's pixel) or empty when all are valid. Called
// at most twice per slice (once per pass; pass 2 skips slices no pixel
// selects), in slice order.
struct SliceSource {
  int count = 0;
  cv::Size size;
  // The slice taken where no slice is sharp anywhere (a blank frame).
  int reference = 0;
  std::function<void(int slice, cv::Mat* image, cv::Mat* valid)> get;
};

struct FusionResult {
  cv::Mat image;           // CV_8UC3 fused image
  cv::Mat slice_map;       // CV_32F slice index each pixel was taken around
  cv::Mat index;           // CV_16U the same, rounded (coarse depth)
  cv::Mat focus_ratio;     // CV_32F best focus / noise floor (>1: above noise)
  double noise_sigma = 0;  // estimated in the slices, grey levels
  double confident_fraction = 0;  // pixels with focus evidence
  int levels = 0;                 // pyramid levels used
  double select_seconds = 0;      // pass 1
  double blend_seconds = 0;       // pass 2
};

// Throws OptionError for bad options, Error for a source without slices or
// a slice of the wrong size or type.
FusionResult FuseStack(const SliceSource& source, const FusionOptions& options);

// Push-pull interpolation: values where weights (>= 0, 1 = fully trusted)
// are high, smoothly filled in elsewhere; `fallback` where no weight exists
// at all. Both CV_32F of one size.
cv::Mat FillByConfidence(const cv::Mat& values, const cv::Mat& weights,
                         float fallback);

}  // namespace ento3d
