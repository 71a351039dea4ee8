// SIFT from VLFeat (Debian's libvlfeat), the implementation COLMAP's CPU
// extractor uses, set up as COLMAP 3.8 sets it up: the image upsampled 2x
// (first octave -1), 4 octaves of 3 levels, edge threshold 10, at most two
// orientations per point. Given the grey image COLMAP makes (Rec. 709
// weights), its points are COLMAP's to 1e-4 pixels. It lets the SfM run on
// the features COLMAP runs on; it is not the default, as OpenCV's SIFT did
// better on most synthetic sequences (docs/tuning.md:
// FeatureOptions::detector).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

struct VlfeatSiftOptions {
  // Threshold on the difference of Gaussians (image in [0, 1]); COLMAP's
  // 0.02 / 3.
  double peak_threshold = 0.02 / 3;
  // Principal curvature ratio above which a point is an edge, not a blob.
  double edge_threshold = 10;
  // Octaves from the first (COLMAP's 4): coarser ones hold few points,
  // placed no better than their scale of 16 pixels and more.
  int octaves = 4;
  // Orientations kept per point (VLFeat finds up to 4).
  int max_orientations = 2;
  // Images whose larger side exceeds this are not upsampled (first octave
  // 0): the first octave of a 2x-upsampled 3200 px image alone holds about
  // 2 GB of float levels.
  int max_upsampled_side = 2000;
  bool Check(std::string* error) const;
};

// Keypoints in OpenCV's conventions (pixel centres at integers, `size` the
// diameter 2 sigma, `angle` in degrees counter-clockwise as OpenCV's SIFT
// reports it, `response` the absolute difference of Gaussians, `octave`
// VLFeat's octave index, not OpenCV's packed octave and layer: OpenCV's
// SIFT cannot describe these points again) and one CV_32F row of 128 per
// keypoint (unit length, VLFeat's layout). `gray` is 8-bit, one channel. Throws
// OptionError for bad options.
void DetectVlfeatSift(const cv::Mat& gray, const VlfeatSiftOptions& options,
                      std::vector<cv::KeyPoint>* keypoints,
                      cv::Mat* descriptors);

}  // namespace ento3d
