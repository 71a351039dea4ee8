// Matches between two nearby images of a sequence by tracking instead of
// descriptors (the mobile-phone SfM paper tracks its points with KLT):
// each keypoint of the first image is tracked into the second by pyramidal
// Lucas-Kanade, kept when tracking it back lands within
// forward_backward_px of where it started and when the patches around both
// ends correlate (random texture lets LK settle consistently anywhere), and
// matched to the second
// image's keypoint nearest to where it landed (one-to-one, within
// max_snap_px). For small motion (video, dense hand-held sequences) it keeps
// points whose descriptors the ratio test rejects; for wide baselines it
// finds little, and descriptors do better.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

struct KltMatchOptions {
  // Side of the Lucas-Kanade window, pixels (odd).
  int window_px = 21;
  // Pyramid levels above the full image (motion up to ~window * 2^levels).
  int pyramid_levels = 3;
  // Largest distance between a point and its track there and back, pixels.
  double forward_backward_px = 1.0;
  // Least normalised cross-correlation of the patches (side patch_px)
  // around a point and where it was tracked to.
  double min_patch_correlation = 0.8;
  int patch_px = 11;
  // Largest distance from the tracked position to the matched keypoint.
  double max_snap_px = 2.0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<KltMatchOptions>* set);

// `gray_a`, `gray_b`: 8-bit grey images of one size; `a`, `b`: their
// keypoints (OpenCV's pixel convention). Returns (index in a, index in b).
// Throws OptionError for bad options, Error for images that differ.
std::vector<std::pair<int, int>> MatchByTracking(
    const cv::Mat& gray_a, const std::vector<cv::KeyPoint>& a,
    const cv::Mat& gray_b, const std::vector<cv::KeyPoint>& b,
    const KltMatchOptions& options);

}  // namespace ento3d
