// A Hessian-determinant blob detector with box filters on an integral image
// (the SURF detector of Bay et al.): det(H) = Dxx Dyy - (0.9 Dxy)^2 at
// filter sizes 9, 15, 21, 27 per octave, doubling the step each octave;
// maxima over 3x3x3 neighbourhoods above a threshold are kept, refined to
// sub-pixel position by a quadratic fit.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

struct HessianDetectorOptions {
  // Threshold on the determinant of the box-filter responses normalised by
  // the filter area (images scaled to [0, 1]).
  double threshold = 1e-4;
  // Number of octaves (each doubles the filter size step and the sampling).
  int octaves = 4;
  bool Check(std::string* error) const;
};

// Keypoints with `size` = 2 * 1.2 * filter size / 9 (twice the blob's
// scale, as SIFT sizes its keypoints) and `response` = the determinant.
// `gray` is 8-bit single channel.
std::vector<cv::KeyPoint> DetectHessianKeypoints(
    const cv::Mat& gray, const HessianDetectorOptions& options);

}  // namespace ento3d
