// Fusion of aligned focus slices into one all-in-focus image, in two streamed
// passes so that memory does not grow with the number of slices:
//   1. focus measure of every slice -> running best slice per pixel, then a
//      consistent slice map: median filtered, and filled from confident
//      (textured) pixels into flat ones by push-pull interpolation, so the
//      background next to a leg takes the leg's slice (no halos) and no
//      slice is picked for its noise;
//   2. Laplacian-pyramid blend of the slices with weights that are narrow
//      Gaussians in slice index around that map (colours come from the input
//      slices; no sharpening, so the flat background gains no noise); where
//      the background shows through, the slices that show it cleanest (no
//      dark halo of defocused parts around the specimen).
#pragma once

#include <functional>
#include <string>

#include <opencv2/core.hpp>

#include "core/option_set.h"
#include "stacking/focus_measure.h"

namespace ento3d {

struct FusionOptions {
  // Less pre-smoothing than the measure's own default (0.8, which the
  // alignment's texture masks keep): tells apart slices one rail step apart,
  // whose blur differs by about a pixel. The local window keeps a far leg
  // beside a nearer body from taking the body's slice (docs/tuning.md:
  // FusionOptions::focus).
  FocusMeasureOptions focus = {/*presmooth_sigma=*/0.5, /*window_sigma=*/2.0,
                               /*local_sigma=*/0.7};
  // Side of the median filter applied to the best-slice index (odd; 1 off).
  int median_size = 3;
  // Refine the sharpest slice to a fraction of a rail step: the peak of a
  // parabola through the log focus of it and its two neighbours (a Gaussian
  // focus curve), so that the map, and the blend around it, follows the
  // depth between the steps instead of in steps.
  bool sub_slice_peak = true;
  // Focus below this multiple of the noise floor is no evidence of a sharp
  // slice; such pixels take the slice of confident pixels around them.
  double confidence_ratio = 4.0;
  // Width of the blend around the chosen slice, in slices: ~0.5 picks one
  // slice, larger mixes neighbours (smoother transitions between slices).
  double slice_sigma = 0.7;
  // In flat areas far from any texture (beyond flat_guard_px), slices are
  // averaged over this width in slices to reduce noise; 0 disables it.
  double flat_slice_sigma = 2.0;
  double flat_guard_px = 32.0;
  // Most pyramid levels of the blend. Few: a coarse level mixes the slices'
  // low frequencies over 2^levels pixels, and next to the specimen those
  // differ (a defocused part darkens the background around it), which
  // leaves haloes; 3 hides the seams between slices all the same.
  int max_levels = 3;
  // Halo suppression: a pixel without focus evidence where some slice shows
  // the plain background (within background_distance grey levels of the
  // background model, fitted on slice 0) takes the slices that show it
  // cleanest, instead of the slice of the specimen next to it, in which
  // the specimen's other, defocused parts darken it. Weights fall off as
  // exp(-((d_k - d_min) / background_tolerance)^2 / 2) in the distance d_k
  // of slice k. Off: background_distance = 0.
  double background_distance = 8.0;
  double background_tolerance = 2.0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// stack`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<FusionOptions>* set);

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

// Colour distances to the background are kept as 8 bits in steps of a
// quarter grey level (up to 63.75: farther is "not background" all the
// same): each slice's between the fusion's passes, and the cleanest one in
// `ento3d stack`'s focus/NAME_clean.png.
constexpr float kBackgroundDistanceSteps = 4.0f;

struct FusionResult {
  cv::Mat image;        // CV_8UC3 fused image
  cv::Mat slice_map;    // CV_32F slice index each pixel was taken around
  cv::Mat index;        // CV_16U the same, rounded (coarse depth)
  cv::Mat focus_ratio;  // CV_32F best focus / noise floor (>1: above noise)
  // CV_32F RMS colour distance (grey levels) to the background model of the
  // slice that shows each pixel closest to it: small where some slice sees
  // the plain background (the masks' test for defocus haze). Empty when
  // halo suppression is off or the view has no plain background.
  cv::Mat cleanest_distance;
  double noise_sigma = 0;          // estimated in the slices, grey levels
  double confident_fraction = 0;   // pixels with focus evidence
  double background_fraction = 0;  // pixels blended by halo suppression
  int levels = 0;                  // pyramid levels used
  double select_seconds = 0;       // pass 1
  double blend_seconds = 0;        // pass 2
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
