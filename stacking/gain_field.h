// Photometric gain between an aligned slice and the reference: exposure
// flicker, and the vignetting that moves with the magnification. Modelled
// per channel as a smooth quadratic field over the frame, fitted robustly to
// the ratio of heavily down-sampled images (where defocus hardly matters;
// the specimen's remaining differences are rejected as outliers).
#pragma once

#include <array>

#include <opencv2/core.hpp>

namespace ento3d {

enum class GainModel {
  kNone,    // slices used as they are
  kGlobal,  // one gain per channel
  kSmooth,  // a quadratic field per channel
};

struct GainField {
  // Per channel (B, G, R) coefficients of 1, u, v, u^2, uv, v^2, with u, v
  // the pixel position relative to the centre, divided by the width.
  std::array<cv::Vec6d, 3> coefficients = {cv::Vec6d(1, 0, 0, 0, 0, 0),
                                           cv::Vec6d(1, 0, 0, 0, 0, 0),
                                           cv::Vec6d(1, 0, 0, 0, 0, 0)};
  // The gain at the frame's centre, per channel (for summaries).
  cv::Vec3d CentreGain() const;
  // True for the field of gain 1 everywhere (nothing to apply).
  bool IsIdentity() const;
  // Multiplies a CV_32FC3 image of the full frame in place.
  void Apply(cv::Mat* image) const;
};

// `reference`, `slice`: small CV_32FC3 images of one frame (the slice already
// warped to the reference), `valid` CV_8U or empty. `full_size` is the
// frame's full resolution (the field is expressed in its coordinates).
GainField EstimateGainField(const cv::Mat& reference, const cv::Mat& slice,
                            const cv::Mat& valid, cv::Size full_size,
                            GainModel model);

}  // namespace ento3d
