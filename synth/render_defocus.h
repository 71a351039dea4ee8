// Thin-lens defocus of a rendered view: every specimen pixel is spread over
// its own circle of confusion, computed from its depth (depth-dependent
// blur, not a global one), by scatter-as-gather with occlusion handling: a
// pixel behind another spreads over it only as far as the nearer pixel is
// itself blurred, so a sharp foreground edge stays sharp over a blurred
// background. The background (depth 0) is uniform and behind everything: it
// fills whatever share of a pixel the specimen's light does not cover.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace ento3d {

struct DefocusOptions {
  // Lens aperture as an f-number (the reference rig's macro lens at f/8).
  double f_number = 8.0;
  // Lens focal length in mm; the aperture diameter is focal / f-number.
  double lens_focal_length_mm = 65.0;
  // Distance from the camera centre to the plane in focus, along the axis.
  double focus_distance_mm = 100.0;
  // Largest circle of confusion radius, in pixels (bounds the cost).
  double max_radius_px = 40.0;

  bool Check(std::string* error) const;
};

// Diameter in pixels of the circle of confusion of a point at `depth_mm`,
// for a camera whose focal length is `focal_length_px` pixels:
// focal_px * aperture * |1/focus - 1/depth| (thin lens).
double CircleOfConfusionPx(double depth_mm, double focal_length_px,
                           const DefocusOptions& options);

// Depth range around options.focus_distance_mm whose circle of confusion is
// at most `max_coc_px` pixels wide (infinite beyond the hyperfocal case).
double DepthOfFieldMm(double focal_length_px, const DefocusOptions& options,
                      double max_coc_px);

// Blurs `sharp` (CV_32FC3) by the circle of confusion of each pixel's depth
// in `depth_mm` (CV_32F, 0 = background of colour `background`). Returns a
// new CV_32FC3 image. Throws OptionError for bad options or mismatched
// sizes.
cv::Mat ApplyDefocus(const cv::Mat& sharp, const cv::Mat& depth_mm,
                     double focal_length_px, const DefocusOptions& options,
                     const cv::Vec3f& background);

}  // namespace ento3d
