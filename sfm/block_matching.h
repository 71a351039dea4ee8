// Matches between two nearby images by block matching, the mobile-phone
// SfM paper's matcher for short baselines: each keypoint's block of pixels
// is compared by the sum of absolute differences (SAD, after removing each
// block's mean, so a change of exposure does not matter) with the blocks
// of the other image's keypoints within max_shift_px; the best is kept when
// it is clearly better than the second best and the choice is mutual. No
// descriptor is needed, and it is fast for small motion; it is not rotation
// or scale invariant, so wide baselines need descriptors.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

struct BlockMatchOptions {
  // Side of the compared blocks, pixels (odd).
  int block_px = 11;
  // Largest displacement of a point between the two images, pixels.
  double max_shift_px = 48.0;
  // The best SAD must be below this fraction of the second best.
  double ratio = 0.8;
  // Keep a match only when each point is the other's best block.
  bool mutual = true;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<BlockMatchOptions>* set);

// `gray_a`, `gray_b`: 8-bit grey images of one size; `a`, `b`: their
// keypoints (OpenCV's pixel convention). Points whose block leaves the
// image are not matched. Returns (index in a, index in b). Throws
// OptionError for bad options, Error for images that differ.
std::vector<std::pair<int, int>> MatchByBlocks(
    const cv::Mat& gray_a, const std::vector<cv::KeyPoint>& a,
    const cv::Mat& gray_b, const std::vector<cv::KeyPoint>& b,
    const BlockMatchOptions& options);

}  // namespace ento3d
