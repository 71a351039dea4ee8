// The smoothed gradient-orientation layers DAISY samples from (the
// efficient way of Tola et al.): H half-rectified directional derivatives
// of the image, each convolved with one Gaussian per ring. A descriptor is
// then only a gather of (Q*T+1) histograms of H values.
//
// Border rule, shared with the reference implementation: the image is
// extended by reflection (OpenCV's BORDER_REFLECT_101) once, and every stage
// is computed on that extended image.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "daisy_mvs/daisy_options.h"

namespace ento3d {

class DaisyLayers {
 public:
  // Computes the layers for every pixel of `region` (image coordinates; it
  // may extend past the image). `gray` is CV_8UC1 or CV_32FC1.
  DaisyLayers(const cv::Mat& gray, const cv::Rect& region,
              const DaisyOptions& options);

  const cv::Rect& region() const { return region_; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  // The H values of level `level` (0 = ring 1's sigma, also used by the
  // centre) at image pixel (x, y), which must lie in region().
  const float* Histogram(int level, int x, int y) const {
    return levels_[level].ptr<float>(y - region_.y) +
           (x - region_.x) * orientations_;
  }

 private:
  cv::Rect region_;
  int orientations_;
  std::vector<cv::Mat> levels_;  // CV_32FC(H), region-sized
};

// The image over `rect` (which may extend past it) with reflected borders,
// as CV_32F.
cv::Mat ExtractReflected(const cv::Mat& gray, const cv::Rect& rect);

}  // namespace ento3d
